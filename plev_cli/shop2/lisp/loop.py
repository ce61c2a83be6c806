"""The simple ``loop`` of the safe Lisp evaluator, a handler of the compiler's ``FORMS`` table
(:mod:`plev_cli.shop2.lisp.compiling`).

Clauses read: ``for/as var in list``, ``for var on list``, ``for var [from a] [to|upto|below|downto|above b]
[by c]`` (without from: up from 0), ``for var = a [then b]``, ``with var = a``, ``repeat n``, ``while``/``until test``,
``do form...``, ``collect/append/nconc/sum/count/maximize/minimize x`` (also the -ing forms),
``when/if/unless test clause``, ``always/never/thereis test``, ``return x``, ``initially form...``,
``finally form...``.  An accumulation ``into var`` (CLHS 6.1.3) builds var instead of the loop's
value: var is a variable of the loop from its start (NIL for collect/append, 0 for the others, as
SBCL starts maximize/minimize), seen by the body and ``finally``, and not returned.  ``initially``
forms run once, after the ``with`` variables are set and before the first iteration (CLHS 6.1.7.2).
Drivers step in the order written, at the top of each iteration; one step of the budget per
iteration.  Other clauses (``and``, destructuring ``for``) are refused at load time.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeAlias

from plev_cli.errors import DomainError, Loc
from plev_cli.records import Record
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.arith import add
from plev_cli.shop2.lisp.compiling import Compiler, FormHandler
from plev_cli.shop2.lisp.lambdalist import Scope
from plev_cli.shop2.lisp.nodes import ReturnFrom, budget, constant, is_symbol, new_frame
from plev_cli.shop2.lisp.runtime import SIZE_LIMIT, Env, EvalError, Frame, Node, Run, Value
from plev_cli.shop2.lisp.values import Number
from plev_cli.shop2.reader import NIL, LispString, SList

ACCUMULATIONS = {"COLLECT": "COLLECT", "COLLECTING": "COLLECT", "APPEND": "APPEND", "APPENDING": "APPEND",
                 "NCONC": "APPEND", "NCONCING": "APPEND", "SUM": "SUM", "SUMMING": "SUM", "COUNT": "COUNT",
                 "COUNTING": "COUNT", "MAXIMIZE": "MAXIMIZE", "MAXIMIZING": "MAXIMIZE", "MINIMIZE": "MINIMIZE",
                 "MINIMIZING": "MINIMIZE"}
KEYWORDS = set(ACCUMULATIONS) | {"FOR", "AS", "WITH", "REPEAT", "WHILE", "UNTIL", "DO", "DOING", "WHEN", "IF",
                                 "UNLESS", "ALWAYS", "NEVER", "THEREIS", "RETURN", "FINALLY", "INITIALLY", "AND",
                                 "INTO"}
Driver: TypeAlias = Callable[[Env, Frame, Run, bool], bool]   # (env, frame, run, first) -> still going
Action: TypeAlias = Callable[[Env, Frame, Run, "Accumulator"], None]


class LoopEnd(Exception):
    """A ``while``/``until``/``always``/``never``/``thereis`` clause ends the loop."""

    def __init__(self, result: Value = None):
        super().__init__("loop end")
        self.result = result


class Accumulator(Record):
    """The value a loop's accumulation clauses build."""

    __slots__ = ("kind", "items", "total", "named")
    kind: str
    items: list[Value]
    total: Number | None
    named: dict[int, Accumulator]   # ``into`` variables' (by slot)

    def __init__(self, kind: str = "", items: list[Value] | None = None, total: Number | None = None,
                 named: dict[int, Accumulator] | None = None) -> None:
        self.kind = kind
        self.items = list() if items is None else items
        self.total = total
        self.named = dict() if named is None else named

    def result(self) -> Value:
        """The loop's value when it ends normally."""
        if self.kind in ("COLLECT", "APPEND"):
            return tuple(self.items)
        if self.kind in ("SUM", "COUNT"):
            return 0 if self.total is None else self.total
        if self.kind in ("ALWAYS", "NEVER"):
            return "T"
        return () if self.total is None else self.total


def keyword(item: object) -> str | None:
    """A loop keyword's name (``for`` and ``:for`` alike), or None."""
    if isinstance(item, str) and not isinstance(item, LispString):
        name = item[1:] if item.startswith(":") else item
        return name if name in KEYWORDS or name in _DRIVER_WORDS else None
    return None


_DRIVER_WORDS = {"IN", "ON", "FROM", "UPFROM", "DOWNFROM", "TO", "UPTO", "BELOW", "DOWNTO", "ABOVE", "BY", "=",
                 "THEN"}


class _Clauses:
    """A cursor over the loop's items."""

    def __init__(self, form: SList):
        self.form, self.pos = form, 1

    def more(self) -> bool:
        return self.pos < len(self.form)

    def peek_word(self) -> str | None:
        return keyword(self.form[self.pos]) if self.more() else None

    def take(self, what: str) -> tuple[object, Loc | None]:
        if not self.more():
            raise DomainError(f"loop: {what} expected", self.form.loc)
        item, loc = self.form[self.pos], self.form.item_loc(self.pos)
        self.pos += 1
        return item, loc


def form_loop(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """Compile the clauses into drivers and actions run over one frame."""
    inner = Scope(scope)
    cursor = _Clauses(form)
    drivers: list[Driver] = []
    actions: list[Action] = []
    inits: list[tuple[int, Node]] = []
    epilogue: list[Node] = []
    prologue: list[Node] = []
    into: dict[str, tuple[int, str]] = {}   # into variables: name → (slot, accumulation)
    while cursor.more():
        word = cursor.peek_word()
        item, item_loc = cursor.take("a clause")
        if word in ("FOR", "AS"):
            drivers.append(loop_for(c, cursor, scope, inner, item_loc))
        elif word == "WITH":
            name, name_loc = cursor.take("a variable")
            if not is_symbol(name):
                raise DomainError("loop: with needs a variable", name_loc)
            expect(cursor, "=")
            init_form, init_loc = cursor.take("a value")
            inits.append((inner.add_variable(name), c.compile(init_form, inner, init_loc)))
        elif word == "REPEAT":
            drivers.append(loop_repeat(c, cursor, scope, inner))
        elif word == "FINALLY":
            epilogue.extend(compound_forms(c, cursor, inner, "finally", item_loc))
        elif word == "INITIALLY":
            prologue.extend(compound_forms(c, cursor, inner, "initially", item_loc))
        else:
            actions.append(loop_action(c, word, item, item_loc, cursor, inner, into))
    return loop_runner(c, inner, inits, drivers, actions, epilogue, prologue, sorted(into.values()))


def compound_forms(c: Compiler, cursor: _Clauses, inner: Scope, what: str, loc: Loc | None) -> list[Node]:
    """The compound forms after ``do`` or ``finally`` (up to the next loop keyword), at least one."""
    nodes = []
    while cursor.more() and isinstance(cursor.form[cursor.pos], SList):
        form, form_loc = cursor.take("a form")
        nodes.append(c.compile(form, inner, form_loc))
    if not nodes:
        raise DomainError(f"loop: {what} needs at least one form", loc)
    return nodes


def expect(cursor: _Clauses, word: str) -> None:
    item, loc = cursor.take(word.lower())
    if keyword(item) != word:
        raise DomainError(f"loop: expected {word.lower()} here", loc)


def loop_for(c: Compiler, cursor: _Clauses, scope: Scope | None, inner: Scope, loc: Loc | None) -> Driver:
    """One ``for`` clause."""
    name, name_loc = cursor.take("a variable")
    if not isinstance(name, str) or isinstance(name, LispString):
        raise DomainError("loop: destructuring in for is not supported; use destructuring-bind in the body",
                          name_loc)
    slot = inner.add_variable(name)
    how, how_loc = cursor.take("in, on, from or =")
    how = keyword(how)
    if how in ("IN", "ON"):
        source_form, source_loc = cursor.take("a list")
        return list_driver(slot, inner.add_variable(f"{name}%rest"),
                                c.compile(source_form, inner, source_loc), how == "ON")
    if how in ("FROM", "UPFROM", "DOWNFROM"):
        return number_driver(c, cursor, slot, inner, how)
    if how in ("TO", "UPTO", "BELOW", "BY"):   # no from: counting up from 0 (CLHS 6.1.2.1.1)
        cursor.pos -= 1
        return number_driver(c, cursor, slot, inner, "FROM", constant(0))
    if how == "=":
        first_form, first_loc = cursor.take("a value")
        first = c.compile(first_form, inner, first_loc)
        then = first
        if cursor.peek_word() == "THEN":
            cursor.take("then")
            then_form, then_loc = cursor.take("a value")
            then = c.compile(then_form, inner, then_loc)

        def assign(env: Env, frame: Frame, run: Run, start: bool) -> bool:
            frame[slot] = (first if start else then)(env, frame, run)
            return True
        return assign
    raise DomainError("loop: this for clause is not supported (use in, on, from or =)", how_loc)


def list_driver(slot: int, rest_slot: int, source: Node, tails: bool) -> Driver:
    """``for x in list`` / ``for x on list``."""
    def step(env: Env, frame: Frame, run: Run, start: bool) -> bool:
        rest = source(env, frame, run) if start else frame[rest_slot][1:]
        if rest != () and not isinstance(rest, tuple):
            raise EvalError(f"loop: {lisp.fmt(rest)} is not a list")
        frame[rest_slot] = rest
        if not rest:
            return False
        frame[slot] = rest if tails else rest[0]
        return True
    return step


def number_driver(c: Compiler, cursor: _Clauses, slot: int, inner: Scope, how: str,
                  start_node: Node | None = None) -> Driver:
    """``for i from a [to b] [by c]`` and its variants (``start_node``: the start when no from gives it)."""
    if start_node is None:
        start_form, start_loc = cursor.take("a number")
        start_node = c.compile(start_form, inner, start_loc)
    end_node, step_node, down, inclusive = None, constant(1), how == "DOWNFROM", True
    while cursor.peek_word() in ("TO", "UPTO", "BELOW", "DOWNTO", "ABOVE", "BY"):
        word = keyword(cursor.take("to or by")[0])
        bound_form, bound_loc = cursor.take("a number")
        node = c.compile(bound_form, inner, bound_loc)
        if word == "BY":
            step_node = node
        else:
            end_node, inclusive = node, word in ("TO", "UPTO", "DOWNTO")
            down = down or word in ("DOWNTO", "ABOVE")
    current = inner.add_variable("%current")
    limits = inner.add_variable("%limits")

    def step(env: Env, frame: Frame, run: Run, start: bool) -> bool:
        if start:
            frame[current] = start_node(env, frame, run)
            frame[limits] = (end_node(env, frame, run) if end_node else None, step_node(env, frame, run))
        end, by = frame[limits]
        value = frame[current]
        if not all(isinstance(x, (int, float)) for x in (value, by) + ((end,) if end is not None else ())):
            raise EvalError("loop: for ... from needs numbers")
        if end is not None and (value > end or (not inclusive and value == end)) and not down:
            return False
        if end is not None and (value < end or (not inclusive and value == end)) and down:
            return False
        frame[slot] = value
        frame[current] = value - by if down else value + by
        return True
    return step


def loop_repeat(c: Compiler, cursor: _Clauses, scope: Scope | None, inner: Scope) -> Driver:
    """``repeat n``."""
    count_form, count_loc = cursor.take("a count")
    count = c.compile(count_form, inner, count_loc)
    left = inner.add_variable("%repeat")

    def step(env: Env, frame: Frame, run: Run, start: bool) -> bool:
        if start:
            frame[left] = count(env, frame, run)
            if not isinstance(frame[left], (int, float)):
                raise EvalError(f"loop: repeat {lisp.fmt(frame[left])} is not a number")
        remaining: float = frame[left] - 1
        frame[left] = remaining
        return remaining >= 0
    return step


def loop_action(c: Compiler, word: str | None, item: object, loc: Loc | None, cursor: _Clauses,
                inner: Scope, into: dict[str, tuple[int, str]]) -> Action:
    """A clause of the loop's body: do, an accumulation, a test, a conditional, return."""
    if word in ("DO", "DOING"):
        nodes = compound_forms(c, cursor, inner, "do", loc)

        def run_forms(env: Env, frame: Frame, run: Run, acc: Accumulator) -> None:
            for node in nodes:
                node(env, frame, run)
        return run_forms
    if word in ACCUMULATIONS or word in ("WHILE", "UNTIL", "ALWAYS", "NEVER", "THEREIS", "RETURN"):
        argument_form, argument_loc = cursor.take("a form")
        argument = c.compile(argument_form, inner, argument_loc)
        if cursor.peek_word() == "INTO":
            if word not in ACCUMULATIONS:
                raise DomainError(f"loop: {word.lower()} takes no into", cursor.form.item_loc(cursor.pos))
            cursor.take("into")
            name, name_loc = cursor.take("a variable")
            if not is_symbol(name):
                raise DomainError("loop: into needs a variable", name_loc)
            return _into_action(ACCUMULATIONS[word], argument, _into_slot(inner, into, name, ACCUMULATIONS[word], name_loc))
        return _valued_action(ACCUMULATIONS.get(word, word), argument)
    if word in ("WHEN", "IF", "UNLESS"):
        test_form, test_loc = cursor.take("a test")
        test = c.compile(test_form, inner, test_loc)
        sub_item, sub_loc = cursor.take("a clause")
        sub = loop_action(c, keyword(sub_item), sub_item, sub_loc, cursor, inner, into)
        wanted = word != "UNLESS"

        def conditional(env: Env, frame: Frame, run: Run, acc: Accumulator) -> None:
            if lisp.truthy(test(env, frame, run)) == wanted:
                sub(env, frame, run, acc)
        return conditional
    shown = lisp.fmt(item) if not isinstance(item, SList) else "a form"
    raise DomainError(f"loop: the clause {shown} is not supported in plev's simple loop", loc)


def loop_runner(c: Compiler, inner: Scope, inits: list[tuple[int, Node]], drivers: list[Driver],
                actions: list[Action], epilogue: list[Node], prologue: list[Node],
                into: list[tuple[int, str]]) -> Node:
    """The loop: inits, then iterations until a driver runs out or a clause ends it.  When it
    ends normally (a driver runs out, ``while``/``until``) the ``finally`` forms run, then the
    accumulated value is returned; ``return``, ``always``/``never``/``thereis`` and ``(return x)``
    leave without them (CLHS 6.1.4, 6.1.7.2)."""
    where = f"a loop of {c.where}"

    def run_loop(env: Env, frame: Frame, run: Run | None) -> Value:
        run = budget(run, c.library)
        new = new_frame(frame, inner)
        acc = Accumulator()
        for slot, kind in into:
            acc.named[slot] = Accumulator(kind)
            new[slot] = () if kind in ("COLLECT", "APPEND") else 0
        for slot, init in inits:
            new[slot] = init(env, new, run)
        start = True
        try:
            for node in prologue:
                node(env, new, run)
            try:
                while True:
                    run.step(where)
                    for driver in drivers:       # in order; the first that runs out ends the loop
                        if not driver(env, new, run, start):
                            break
                    else:
                        start = False
                        for action in actions:
                            action(env, new, run, acc)
                        continue
                    break
            except LoopEnd as end:
                if end.result is not None:
                    return end.result
            for node in epilogue:
                node(env, new, run)
            return acc.result()
        except ReturnFrom as leave:
            if leave.block != NIL:
                raise
            return leave.result
    return run_loop


def _valued_action(kind: str, argument: Node) -> Action:
    """An accumulation (collect, sum, ...), a test that may end the loop, or return."""
    if kind in ("WHILE", "UNTIL"):
        going = kind == "WHILE"

        def test(env: Env, frame: Frame, run: Run, acc: Accumulator) -> None:
            if lisp.truthy(argument(env, frame, run)) != going:
                raise LoopEnd()
        return test

    def act(env: Env, frame: Frame, run: Run, acc: Accumulator) -> None:
        value = argument(env, frame, run)
        if kind in ("WHILE", "UNTIL"):
            if lisp.truthy(value) != (kind == "WHILE"):
                raise LoopEnd()
            return
        if kind == "RETURN":
            raise LoopEnd(value)
        if kind in ("ALWAYS", "NEVER", "THEREIS"):
            acc.kind = acc.kind or kind
            if kind == "THEREIS" and lisp.truthy(value):
                raise LoopEnd(value)
            if (kind == "ALWAYS") != lisp.truthy(value) and kind != "THEREIS":
                raise LoopEnd(())
            return
        _accumulate(acc, kind, value)
    return act


def _into_slot(inner: Scope, known: dict[str, tuple[int, str]], name: str, kind: str, loc: Loc | None) -> int:
    """The slot of an ``into`` variable (the same for every clause naming it; one kind of value)."""
    if name in known:
        slot, was = known[name]
        if was != kind and {was, kind} != {"COLLECT", "APPEND"}:
            raise DomainError(f"loop: {name} is built by {was.lower()} and by {kind.lower()}", loc)
        return slot
    slot = inner.add_variable(name)
    known[name] = (slot, kind)
    return slot


def _into_action(kind: str, argument: Node, slot: int) -> Action:
    """An accumulation into a variable of the loop: its accumulator builds, the variable shows it."""
    def act(env: Env, frame: Frame, run: Run, acc: Accumulator) -> None:
        named = acc.named[slot]
        _accumulate(named, kind, argument(env, frame, run))
        frame[slot] = named.result()
    return act


def _accumulate(acc: Accumulator, kind: str, value: Value) -> None:
    if acc.kind and acc.kind != kind and {acc.kind, kind} != {"COLLECT", "APPEND"}:
        raise EvalError(f"loop: cannot {kind.lower()} into a loop that already does {acc.kind.lower()}")
    acc.kind = acc.kind or kind
    if kind == "COLLECT":
        acc.items.append(value)
    elif kind == "APPEND":
        if value != () and not isinstance(value, tuple):
            raise EvalError(f"loop: append of {lisp.fmt(value)}, which is not a list")
        acc.items.extend(value)
        if len(acc.items) > SIZE_LIMIT:
            raise EvalError(f"loop: append made a list of more than {SIZE_LIMIT:,} elements, plev's limit")
    elif kind == "COUNT":
        acc.total = (acc.total or 0) + (1 if lisp.truthy(value) else 0)
    else:
        if not lisp.is_number(value):
            raise EvalError(f"loop: {kind.lower()} of {lisp.fmt(value)}, which is not a number")
        if acc.total is None:
            acc.total = value if kind != "SUM" else _sum(value)
        elif kind == "SUM":
            acc.total = _sum(acc.total, value)
        elif kind == "MAXIMIZE":
            acc.total = max(acc.total, value)
        else:
            acc.total = min(acc.total, value)


def _sum(*values: Number) -> Number:
    """``sum``'s addition; a float beyond single-float range (an integer beyond the digits) is an error."""
    try:
        return add(*values)
    except ArithmeticError as e:
        raise EvalError(f"loop: sum of {' and '.join(lisp.fmt(v) for v in values)}: {e}") from None


FORMS: dict[str, FormHandler] = {"LOOP": form_loop}
