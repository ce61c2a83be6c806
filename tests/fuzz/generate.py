"""A grammar-based generator of well-formed, semantically odd SHOP2 domains (beside the mutations of
mutate.py, which mostly exercise the reader).

``generated_domain(seed, index)`` is always the same text for the same ``(seed, index)``
(``random.Random("plev-gen:seed:index")``, no clock).  Each file holds ``defun``s, a domain and a
problem; it reads, and what it asks of the planner is odd on purpose:

- ``defun``s with ``loop`` (``for … in/below``, ``sum``, ``collect``, ``maximize``, ``repeat``),
  ``dolist``, ``dotimes``, ``let``, ``cond``/``if``, ``setq``, recursion with and without a base case,
  values that double (``append``, ``concatenate``, ``(list l l)``), deep values, big numbers, ``sort``
  and ``remove-duplicates`` with comparators, ``prin1-to-string``, ``eval`` of quoted forms;
- axioms with several labelled branches, ``!`` cuts, recursion (left and right), ``call``/``eval``,
  ``not``, ``or``, ``imply``, ``forall``, ``assign``, ``setof``/``bagof``;
- operators whose preconditions assign and call, whose effects use ``forall``, and whose costs are
  odd: zero, negative, huge, floats near single-precision overflow, ratios, strings, NIL, lists,
  ``call``/``eval`` of the ``defun``s;
- methods with branches, ``:sort-by`` (``#'<``, ``#'>``, a ``defun`` comparator), ``:first``,
  ``:unordered``, ``:immediate``, and recursion between tasks, bounded and not;
- facts holding large and deeply nested values (up to 150 levels in the text: the reader's documented
  limit is 200; deeper values are built at run time by the ``defun``s), and a problem of one to four tasks."""

from __future__ import annotations

import random

PREDS = {"p": 0, "q": 1, "r": 2, "edge": 2, "val": 1, "box": 1, "at": 1}   # fixed arities: facts match
CONSTS = ("a", "b", "c", "hall", "nil", "t", ":kw", "|odd sym|")
VARS = ("?x", "?y", "?z", "?w")


class Gen:
    """One domain's worth of drawing; ``text()`` prints it."""

    def __init__(self, rnd: random.Random):
        self.r = rnd
        self.funs: list[tuple[str, int]] = []     # (name, arity) of the defuns drawn so far
        self.axioms: list[tuple[str, int]] = []   # (predicate, arity)
        self.tasks: list[tuple[str, int]] = []    # compound tasks
        self.ops: list[tuple[str, int]] = []      # primitive tasks
        self.scope: tuple[str, ...] = VARS        # the variables a term may name (an operator's head)

    # -- values -------------------------------------------------------------------------------------
    def number(self) -> str:
        r = self.r
        return r.choice([
            str(r.randint(-5, 20)), str(r.randint(-10**6, 10**6)), "0", "-0.0", "0.5", "1/3", "-7/2",
            "3.4e38", "-3.4e38", "1.0e-38", "1e30", "12345678901234567890", str(10 ** r.choice((20, 40, 400))),
            "1.5d0", "2.0", "-1",
        ])

    def deep(self, depth: int) -> str:
        return "(" * depth + self.r.choice(("a", "1", "nil", '"s"')) + ")" * depth

    def ground(self) -> str:
        r = self.r
        k = r.random()
        if k < 0.6:
            return r.choice(CONSTS)
        if k < 0.85:
            return self.number()
        if k < 0.9:
            return '"' + r.choice(("", "text", "x" * r.randint(1, 3000), "a\\\"b")) + '"'
        return "'" + self.deep(r.choice((1, 3, 20, 150)))   # a fact argument is data (quoted in Lisp)

    def term(self) -> str:
        if self.scope and self.r.random() < 0.6:
            return self.r.choice(self.scope)
        return self.ground().lstrip("'")

    # -- Lisp ---------------------------------------------------------------------------------------
    def expr(self, depth: int = 0, args: tuple[str, ...] = ()) -> str:
        """A Lisp expression over the whitelist, reading ``args`` (defun parameters or ?variables)."""
        r = self.r
        leaves = [self.number(), *args] if args else [self.number()]
        if depth > 3 or r.random() < 0.3:
            return r.choice(leaves)
        k = r.randrange(15)
        sub = lambda: self.expr(depth + 1, args)  # noqa: E731
        if k == 0:
            return f"({r.choice(('+', '-', '*', 'max', 'min'))} {sub()} {sub()})"
        if k == 1:
            return f"(/ {sub()} {sub()})"
        if k == 2:
            return f"(expt {sub()} {r.choice(('2', '3', '0.5', '64', '700', '-1'))})"
        if k == 3:
            return f"(if (< {sub()} {sub()}) {sub()} {sub()})"
        if k == 4:
            return f"(length (list {sub()} {sub()}))"
        if k == 5:
            return f"(let ((v {sub()})) (* v v))"
        if k == 6:
            return f"(eval '(+ 1 {sub()}))"
        if k == 7:
            return f"(eval (list '+ {sub()} 2))"
        if k == 8 and self.funs:
            name, arity = r.choice(self.funs)
            return f"({name} {' '.join(sub() for _ in range(arity))})"
        if k == 9:
            return f"(reduce #'+ (list {sub()} {sub()} {sub()}))"
        if k == 10:
            return f"(apply #'max (list {sub()} {sub()}))"
        if k == 11:
            return f"(funcall #'{r.choice(('abs', '1+', '1-', 'floor', 'round'))} {sub()})"
        if k == 12:
            return f"(length (prin1-to-string {sub()}))"
        if k == 13:
            return f"(cond ((numberp {sub()}) {sub()}) (t 0))"
        return f"(car (list {sub()}))"

    def loop_body(self, params: tuple[str, ...]) -> str:
        r = self.r
        n = r.choice(("3", "10", "1000", "100000", "2000000", params[0] if params else "5"))
        e = self.expr(2, ("i", *params))
        k = r.randrange(14)
        if k == 0:
            return f"(loop for i below {n} sum {e})"
        if k == 1:
            return f"(loop for i in (list 1 2 3 {e}) collect (* i 2))"
        if k == 2:
            return f"(loop repeat {r.choice(('2', '40', n))} sum {r.choice(('3.4e38', '1', '1/3', '1e308'))})"
        if k == 3:
            return f"(loop for i from 1 to {n} maximize {e} into m finally (return m))"
        if k == 4:
            return f"(let ((s 0)) (dotimes (i {n}) (setq s (+ s i))) s)"
        if k == 5:
            return f"(let ((acc nil)) (dolist (x (list 3 1 2 {e})) (push x acc)) (length acc))"
        if k == 6:
            return f"(let ((l (list 1 2))) (dotimes (i {r.choice(('5', '25', '40'))}) (setq l (append l l))) (length l))"
        if k == 7:
            return (f"(let ((s \"ab\")) (dotimes (i {r.choice(('5', '25', '40'))}) "
                     f"(setq s (concatenate 'string s s))) (length s))")
        if k == 8:
            return (f"(let ((a nil)) (dotimes (i {r.choice(('10', '500', '3000'))}) (setq a (list a))) "
                    f"(length (prin1-to-string a)))")
        if k == 9:
            return f"(let ((l (list 1 2))) (dotimes (i {r.choice(('4', '20', '30'))}) (setq l (list l l))) " \
                   f"(if (equal l l) 1 0))"
        if k == 10:
            return f"(length (remove-duplicates (loop for i below {n} collect (mod i 7))))"
        if k == 11:
            cmp = "#'<" if r.random() < 0.6 or not self.funs else f"#'{self.funs[-1][0]}"
            return f"(car (sort (loop for i below {r.choice(('5', '300', '5000'))} collect (- 50 i)) {cmp}))"
        if k == 12:
            return f"(expt {r.choice(('2', '10', '1.5'))} {r.choice(('10', '300', '999', '1001', '5000'))})"
        return f"(let ((x 0)) (loop while (< x {n}) do (setq x (+ x 1))) x)"

    def defun(self, index: int) -> str:
        r = self.r
        name = f"fn{index}"
        arity = r.choice((0, 1, 1, 2))
        params = ("n", "m")[:arity]
        if arity == 2 and r.random() < 0.3:           # a comparator, perhaps a slow or odd one
            body = r.choice(("(< n m)", "(> n m)", "t", "nil", f"(progn {self.loop_body(params)} (< n m))"))
        elif arity >= 1 and r.random() < 0.3:         # recursion: with a base case, or a runaway one
            rec = f"({name} {' '.join(['(- n 1)', *params[1:]])})"
            body = r.choice((f"(if (<= n 0) 0 (+ 1 {rec}))", f"(+ 1 {rec})", f"(if (> n 10) n {rec})",
                             f"(if (<= n 0) nil (list {rec}))"))
        else:
            body = self.loop_body(params) if r.random() < 0.7 else self.expr(0, params)
        self.funs.append((name, arity))
        return f"(defun {name} ({' '.join(params)}) {body})"

    # -- logic --------------------------------------------------------------------------------------
    def atom(self, ground: bool = False) -> str:
        r = self.r
        if self.axioms and r.random() < 0.35:
            pred, arity = r.choice(self.axioms)
        else:
            pred = r.choice(sorted(PREDS))
            arity = PREDS[pred] if r.random() < 0.9 else r.randint(0, 3)
        args = [self.ground().lstrip("'") if ground else self.term() for _ in range(arity)]
        return f"({' '.join([pred, *args])})"

    def literal(self, depth: int = 0, cut: bool = False) -> str:
        """A precondition literal; ``!`` (a cut) only where ``cut`` (an axiom's branch)."""
        r = self.r
        k = r.randrange(16 if depth < 2 else 5)
        if k == 14 and not cut:
            k = 0
        v = r.choice(VARS)
        if k <= 2:
            return self.atom()
        if k == 3:
            return f"(not {self.atom()})"
        if k == 4:
            return f"(call {r.choice(('<', '>=', '=', 'equal', 'eql'))} {self.expr(1, self.some_vars())} {self.expr(2)})"
        if k == 5:
            return f"(assign {v} {self.expr(0, self.some_vars())})"
        if k == 6:
            return f"(eval (< {self.expr(1)} {self.expr(1)}))"
        if k == 7:
            return f"(or {self.literal(depth + 1)} {self.literal(depth + 1)})"
        if k == 8:
            return f"(imply {self.literal(depth + 1)} {self.literal(depth + 1)})"
        if k == 9:
            return f"(forall ({v}) ({self.atom()}) ({self.literal(depth + 1)}))"
        if k == 10:
            return f"({r.choice(('setof', 'bagof'))} {v} {self.atom()} ?l)"
        if k == 11:
            return f"(and {self.literal(depth + 1)} {self.literal(depth + 1)})"
        if k == 12 and self.funs:
            name, arity = r.choice(self.funs)
            return f"(assign {v} (call {name} {' '.join(self.expr(2) for _ in range(arity))}))"
        if k == 13:
            return f"(assign {v} (eval '(list {self.expr(2)} {self.expr(2)})))"
        if k == 14:
            return "!"
        return f"(call equal '{self.deep(r.choice((2, 40, 150)))} '{self.deep(r.choice((2, 40)))})"

    def some_vars(self) -> tuple[str, ...]:
        """Variables an expression may read: mostly none (SHOP3 refuses an unbound one in a call)."""
        return VARS[:2] if self.r.random() < 0.2 else ()

    def conds(self, most: int = 3, cut: bool = False) -> str:
        items = [self.literal(cut=cut) for _ in range(self.r.randint(0, most))]
        return "(" + " ".join(items) + ")"

    def axiom(self, index: int) -> str:
        r = self.r
        pred, arity = f"ax{index}", r.randint(0, 2)
        self.axioms.append((pred, arity))
        head_vars = list(VARS[:arity])
        head = f"({' '.join([pred, *head_vars])})"
        branches = []
        for b in range(r.randint(1, 3)):
            label = f"b{b} " if r.random() < 0.5 else ""
            k = r.random()
            if k < 0.15:       # recursion: left, or right through a base fact
                body = f"({head} {self.literal()})" if r.random() < 0.5 else f"({self.atom()} {head})"
            elif k < 0.35:     # a cut after a test
                body = f"({self.literal()} ! {self.literal()})"
            else:
                body = self.conds(cut=True)
            branches.append(label + body)
        return f"(:- {head} {' '.join(branches)})"

    def cost(self) -> str:
        r = self.r
        k = r.randrange(10)
        if k == 0:
            return ""
        if k == 1:
            return r.choice(("0", "-1", "-0.0", "1/3", "3.4e38", "1e300", "12345678901234567890123", "1.0e-45"))
        if k == 2:
            return r.choice(('"a string"', "nil", "'(1 2)", "t", "'a"))
        if k == 3 and self.funs:
            name, arity = r.choice(self.funs)
            return f"({name} {' '.join(self.expr(2) for _ in range(arity))})"
        if k == 4:
            return f"(eval '(* 2 {self.expr(2)}))"
        return self.expr(0, self.some_vars())

    def effects(self) -> str:
        r = self.r
        items = [self.atom() for _ in range(r.randint(0, 2))]
        if r.random() < 0.25:
            v = r.choice(VARS)
            items.append(f"(forall ({v}) ({self.atom()}) ({self.atom()}))")
        return "(" + " ".join(items) + ")"

    def operator(self, index: int) -> str:
        r = self.r
        arity = r.randint(0, 2)
        name = f"!{'!' if r.random() < 0.1 else ''}op{index}"
        self.ops.append((name, arity))
        params = " ".join(VARS[:arity])
        pre = self.conds()
        self.scope = VARS[:arity]     # effects and cost name the head's variables only (else a static error)
        text = f"(:operator ({name}{' ' + params if params else ''}) {pre} {self.effects()} " \
               f"{self.effects()} {self.cost()})".replace(" )", ")")
        self.scope = VARS
        return text

    def task_call(self, own: str | None = None) -> str:
        r = self.r
        pool = self.ops + self.tasks
        name, arity = r.choice(pool)
        args = " ".join(self.term() for _ in range(arity))
        call = f"({name}{' ' + args if args else ''})"
        if name.startswith("!") and r.random() < 0.1:
            call = f"(:immediate {call[1:-1]})"
        return call

    def method(self, name: str, arity: int) -> str:
        r = self.r
        head = f"({' '.join([name, *VARS[:arity]])})"
        branches = []
        for b in range(r.randint(1, 3)):
            label = f"m{b} " if r.random() < 0.5 else ""
            k = r.random()
            if k < 0.15:
                cmp = r.choice(("#'<", "#'>", *(f"#'{f}" for f, a in self.funs if a == 2)))
                pre = f"(:sort-by ?w {cmp} ({self.atom()} (assign ?w {self.expr(1, self.some_vars())})))"
            elif k < 0.25:
                pre = f"(:first {self.literal()} {self.literal()})"
            else:
                pre = self.conds()
            self.scope = VARS[:arity] if r.random() < 0.8 else VARS
            subtasks = [self.task_call() for _ in range(r.randint(0, 3))]
            self.scope = VARS
            if r.random() < 0.2:        # recursion into its own task (bounded or not)
                subtasks.append(f"({' '.join([name, *(self.term() for _ in range(arity))])})")
            order = r.choice(("", "", ":unordered ", ":ordered "))
            branches.append(f"{label}{pre} ({order}{' '.join(subtasks)})".replace("( ", "(").replace(" )", ")"))
        return f"(:method {head} {' '.join(branches)})"

    def text(self) -> str:
        r = self.r
        defuns = [self.defun(i) for i in range(r.randint(0, 3))]
        axioms = [self.axiom(i) for i in range(r.randint(0, 3))]
        ops = [self.operator(i) for i in range(r.randint(1, 3))]
        self.tasks = [(f"t{i}", r.randint(0, 2)) for i in range(r.randint(1, 3))]
        methods = [self.method(n, a) for n, a in self.tasks for _ in range(r.randint(1, 2))]
        facts = [self.atom(ground=True) for _ in range(r.randint(0, 10))]
        self.scope = ()
        goal = " ".join(f"({n}{''.join(' ' + self.ground().lstrip(chr(39)) for _ in range(a))})"
                        for n, a in (r.choice(self.tasks) for _ in range(r.randint(1, 4))))
        body = "\n  ".join(axioms + ops + methods)
        return ("\n".join(defuns) + "\n" if defuns else "") + \
            f"(defdomain gen (\n  {body}))\n(defproblem gen-problem gen\n  ({' '.join(facts)})\n  ({goal}))\n"


def generated_domain(seed: int, index: int) -> str:
    """Domain and problem of generated case ``index`` of ``seed``, as one file's text."""
    return Gen(random.Random(f"plev-gen:{seed}:{index}")).text()
