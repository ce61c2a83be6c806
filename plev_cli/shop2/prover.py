"""The state and the theorem prover, with SHOP3's answer order.

State: facts per predicate in insertion order (newest last), a second index on
(predicate, first argument), and a change trail that is rolled back on backtracking.  The
trail also holds variable bindings, so one ``undo(mark)`` restores both.

Answer order (SEMANTICS.md 1–2, 5, read off SHOP3's theorem prover): a query asked for one
answer takes the newest matching fact first; asked for all answers, SHOP3 collects each
choice point's answers by prepending (``shop-union new old``), so every choice point comes out
reversed — oldest fact first — and duplicate answers (same values of the query's variables)
count once.  ``and``/``or`` sub-queries are solved completely and then iterated (reversed
again when all answers are wanted); axioms commit to their first branch whose body holds.
"""

from __future__ import annotations

from plev_cli.shop2 import lisp
from plev_cli.shop2.compiler import Ctx, EvalError, FuncRef, Goal, Pre, goal_list, to_form
from plev_cli.shop2.terms import (UNB, Compound, Dotted, Slot, Var, bind, deref, has_var, instantiate, new_env,  # noqa: F401
                                 resolve, unify)
from plev_cli.errors import PlanningError


# ---------------------------------------------------------------------------------------
# the state


class State:
    """Facts by predicate, insertion-ordered (newest last), with per-argument indexes.

    ``by_arg[(pred, position, key)]`` holds the facts whose argument at ``position`` (1–3) has
    that key: the argument itself, or for a list argument ``("#", head)`` and
    ``("#", head, second)``.  Every index dict sees the same inserts and removals as
    ``by_pred``, so any of them lists its facts in state order."""

    __slots__ = ("by_pred", "by_arg", "trail")

    def __init__(self, facts=()):
        self.by_pred: dict[str, dict] = {}
        self.by_arg: dict[tuple, dict] = {}
        self.trail: list = []
        for f in facts:
            self._insert(f)

    def _insert(self, atom: tuple) -> None:
        d = self.by_pred.get(atom[0])
        if d is None:
            d = self.by_pred[atom[0]] = {}
        d[atom] = None
        by_arg = self.by_arg
        for k in _arg_keys(atom):
            d2 = by_arg.get(k)
            if d2 is None:
                d2 = by_arg[k] = {}
            d2[atom] = None

    def _remove(self, atom: tuple) -> None:
        del self.by_pred[atom[0]][atom]
        by_arg = self.by_arg
        for k in _arg_keys(atom):
            del by_arg[k][atom]

    def contains(self, atom: tuple) -> bool:
        d = self.by_pred.get(atom[0])
        return d is not None and atom in d

    def add(self, atom: tuple) -> None:
        if not self.contains(atom):
            self._insert(atom)
            self.trail.append(("+", atom))

    def delete(self, atom: tuple) -> None:
        if self.contains(atom):
            self._remove(atom)
            self.trail.append(("-", atom))

    def undo(self, mark: int) -> None:
        trail = self.trail
        while len(trail) > mark:
            e = trail.pop()
            if type(e) is Var:
                e.val = UNB
            elif e[0] == "+":
                self._remove(e[1])
            else:
                self._insert(e[1])   # SHOP3 pushes a restored fact to the front: newest

    def atoms(self) -> list[tuple]:
        return [a for d in self.by_pred.values() for a in d]

    def candidates(self, pred: str, keys):
        """Facts of ``pred``, newest first, from the smallest index among ``keys``."""
        best = None
        if keys:
            by_arg = self.by_arg
            for k in keys:
                d = by_arg.get(k)
                if not d:
                    return ()
                if best is None or len(d) < len(best):
                    best = d
        if best is None:
            best = self.by_pred.get(pred)
        return reversed(best) if best else ()


class PlainState(State):
    """The second state encoding: one insertion-ordered list per predicate, no argument index
    (like SHOP3's list state).  Tests demand the same plans from both encodings."""

    __slots__ = ()

    def _insert(self, atom: tuple) -> None:
        d = self.by_pred.get(atom[0])
        if d is None:
            d = self.by_pred[atom[0]] = {}
        d[atom] = None

    def _remove(self, atom: tuple) -> None:
        del self.by_pred[atom[0]][atom]

    def candidates(self, pred: str, keys):
        d = self.by_pred.get(pred)
        return reversed(d) if d else ()


STATE_ENCODINGS = {"indexed": State, "plain": PlainState}

INDEXED_POSITIONS = 3


def _arg_keys(atom: tuple):
    pred = atom[0]
    for pos in range(1, min(len(atom), INDEXED_POSITIONS + 1)):
        a = atom[pos]
        if type(a) is not tuple:
            yield (pred, pos, a)
        elif a and type(a[0]) is str:
            yield (pred, pos, "#", a[0])
            for j in (1, 2):
                if j < len(a) and type(a[j]) is not tuple:
                    yield (pred, pos, "#", a[0], j, a[j])


def _goal_keys(pred: str, vals: list, env) -> list:
    """Index keys that every fact matching the (partially bound) goal arguments must have."""
    keys = []
    for pos in range(1, min(len(vals), INDEXED_POSITIONS) + 1):
        f = vals[pos - 1]
        tf = type(f)
        if tf is Compound or tf is tuple:
            items = f.items if tf is Compound else f
            if not items or type(items[0]) is not str:
                continue
            head = items[0]
            sub = None
            for j in (1, 2):
                if j < len(items):
                    x = items[j]
                    if type(x) is Slot:
                        x = deref(env[x.i])
                    if type(x) not in (tuple, Var, Compound, Dotted):
                        sub = (pred, pos, "#", head, j, x)
                        break
            keys.append(sub or (pred, pos, "#", head))
        elif tf is not Var and tf is not Dotted:
            keys.append((pred, pos, f))
    return keys


def match_pattern(args: tuple, fact: tuple, env: list, trail: list) -> bool:
    """Match compiled argument patterns against a ground fact's arguments."""
    if len(args) != len(fact) - 1:
        return False
    i = 1
    for p in args:
        if not match_term(p, fact[i], env, trail):
            return False
        i += 1
    return True


def match_term(p, v, env: list, trail: list) -> bool:
    """Match one compiled pattern against a ground value, binding the pattern's variables."""
    tp = type(p)
    if tp is Slot:
        x = deref(env[p.i])
        if type(x) is Var:
            x.val = v
            trail.append(x)
            return True
        if x == v:
            return True
        return type(x) in (tuple, Dotted) and unify(x, v, trail)
    if tp is Compound:
        if type(v) is not tuple:
            return False
        items = p.items
        n = len(items)
        if p.tail is None:
            if len(v) != n:
                return False
        elif len(v) < n:
            return False
        for j in range(n):
            if not match_term(items[j], v[j], env, trail):
                return False
        return p.tail is None or match_term(p.tail, v[n:], env, trail)
    return p == v


# ---------------------------------------------------------------------------------------
# the prover


class Proj:
    """End of a query: snapshot the values of its variables."""

    __slots__ = ("cells",)

    def __init__(self, cells):
        self.cells = cells

    def snap(self) -> tuple:
        return tuple(resolve(c) for c in self.cells)


class Cont:
    """Resume a caller's goal list after an axiom's body."""

    __slots__ = ("goals", "i", "env", "k")

    def __init__(self, goals, i, env, k):
        self.goals, self.i, self.env, self.k = goals, i, env, k


def dedup_rev(chunks: list[list]) -> list:
    """SHOP3's repeated ``shop-union new old``: last chunk first, duplicates dropped."""
    if len(chunks) == 1:
        return chunks[0]
    out, seen = [], set()
    for chunk in reversed(chunks):
        for a in chunk:
            k = _key(a)
            if k not in seen:
                seen.add(k)
                out.append(a)
    return out


def _key(a):
    try:
        hash(a)
        return a
    except TypeError:
        return repr(a)


def union(first: list, second: list) -> list:
    if not second:
        return first
    if not first:
        return second
    seen = {_key(a) for a in first}
    return first + [a for a in second if _key(a) not in seen]


class Prover:
    """Proves compiled goals against a State with a program's axioms."""

    def __init__(self, state: State, axioms: dict):
        self.state = state
        self.axioms = axioms
        self.trail = state.trail

    # -- queries -------------------------------------------------------------------------
    def find(self, pre: Pre, env: list, just1: bool) -> list[tuple]:
        """SHOP3's find-satisfiers: the answers (values of ``pre.qv``) in SHOP3's order."""
        proj = Proj([env[i] for i in pre.qv])
        if pre.mode == "first":
            just1 = True
        answers = self.seek(pre.goals, 0, env, proj, just1)
        if pre.mode == "sort" and answers:
            answers = self._sort(pre, env, answers)
        return answers

    def _sort(self, pre: Pre, env, answers):
        keyed = []
        for a in answers:
            mark = len(self.trail)
            self.bind_answer(pre.qv, env, a)
            try:
                keyed.append((pre.key(env), a))
            except EvalError as e:
                raise PlanningError(f":sort-by key: {e}") from None
            finally:
                self.state.undo(mark)
        cmp = pre.cmp(env) if pre.cmp is not None else None
        name = cmp.name if isinstance(cmp, FuncRef) else "<"
        if name in ("<", "<="):
            keyed.sort(key=lambda p: p[0])
        elif name in (">", ">="):
            keyed.sort(key=lambda p: p[0], reverse=True)
        else:
            import functools
            fn = cmp.fn

            def c(p, q):
                if lisp.truthy(fn(p[0], q[0])):
                    return -1
                if lisp.truthy(fn(q[0], p[0])):
                    return 1
                return 0
            keyed.sort(key=functools.cmp_to_key(c))
        return [a for _, a in keyed]

    def bind_answer(self, qv, env, answer) -> None:
        trail = self.trail
        for i, v in zip(qv, answer):
            cell = deref(env[i])
            if type(cell) is Var and v is not cell:
                if type(v) is Var and deref(v) is cell:
                    continue
                bind(cell, v, trail)

    def sub(self, goals, env, qv, just1: bool) -> list[tuple]:
        return self.seek(goals, 0, env, Proj([env[i] for i in qv]), just1)

    def holds(self, goals, env) -> bool:
        mark = len(self.trail)
        r = self.seek(goals, 0, env, Proj(()), True)
        self.state.undo(mark)
        return bool(r)

    # -- the workhorse -------------------------------------------------------------------
    def seek(self, goals, i, env, k, just1):
        while i == len(goals):
            if type(k) is Proj:
                return [k.snap()]
            goals, i, env, k = k.goals, k.i, k.env, k.k
        g = goals[i]
        return SOLVERS[g.kind](self, g, goals, i, env, k, just1)

    def _incorporate(self, pairs, goals, i, env, k, just1):
        """SHOP3's incorporate-unifiers: for each (variables, answer) bind and prove the rest;
        the first success when one answer is wanted, else every chunk, reversed."""
        chunks = []
        undo = self.state.undo
        for qv, a in pairs:
            mark = len(self.trail)
            self.bind_answer(qv, env, a)
            new = self.seek(goals, i + 1, env, k, just1)
            undo(mark)
            if new:
                if just1:
                    return new
                chunks.append(new)
        return dedup_rev(chunks) if chunks else []


def _solve_atom(P: Prover, g: Goal, goals, i, env, k, just1):
    state, trail, undo = P.state, P.trail, P.state.undo
    args = g.args
    pred = g.pred
    # a ground goal is a membership test; otherwise candidates come from the smallest index
    ground = True
    vals = []
    for a in args:
        ta = type(a)
        if ta is Slot:
            x = deref(env[a.i])
            if type(x) is Var or (type(x) is tuple and has_var(x)):
                ground = False
            vals.append(x)
        elif ta is Compound:
            ground = False
            vals.append(a)
        else:
            vals.append(a)
    if ground:
        atom = (pred, *vals)
        cands = (atom,) if state.contains(atom) else ()
    else:
        cands = state.candidates(pred, _goal_keys(pred, vals, env))
    chunks = []
    for fact in cands:
        mark = len(trail)
        if match_pattern(args, fact, env, trail):
            new = P.seek(goals, i + 1, env, k, just1)
            undo(mark)
            if new:
                if just1:
                    return new
                chunks.append(new)
        else:
            undo(mark)
    answers = dedup_rev(chunks) if chunks else []
    axioms = P.axioms.get(pred)
    if axioms:
        ax_chunks = []
        for ax in axioms:
            r = _solve_axiom(P, ax, g, goals, i, env, k, just1)
            if r:
                if just1:
                    return r
                ax_chunks.append(r)
        if ax_chunks:
            answers = union(answers, dedup_rev(ax_chunks))
    return answers


def _solve_axiom(P: Prover, ax, g: Goal, goals, i, env, k, just1):
    if len(ax.head) != len(g.args):
        return []
    trail, undo = P.trail, P.state.undo
    aenv = new_env(ax.nvars)
    mark = len(trail)
    for hp, gp in zip(ax.head, g.args):
        if not unify(instantiate(hp, aenv), instantiate(gp, env), trail):
            undo(mark)
            return []
    cont = Cont(goals, i + 1, env, k)
    cut = aenv[ax.cut_slot]
    for br in ax.branches:
        res = P.seek(br.goals, 0, aenv, cont, just1 or br.first)
        if res:
            undo(mark)
            return res
        if cut.val is not UNB:
            break
    undo(mark)
    return []


def _solve_cut(P, g, goals, i, env, k, just1):
    env[g.slot].val = True   # commit: not trailed, the flag belongs to this activation
    return P.seek(goals, i + 1, env, k, just1)


def _solve_and(P, g, goals, i, env, k, just1):
    qv = g.qv
    return P._incorporate(((qv, a) for a in P.sub(g.sub[0], env, qv, False)), goals, i, env, k, just1)


def _solve_enforce(P, g, goals, i, env, k, just1):
    qv = g.qv
    answers = P.sub(g.sub[0], env, qv, False)
    if not answers:   # enforce: a condition that fails is an error, with the domain's message
        raise PlanningError(str(g.extra), g.loc)
    return P._incorporate(((qv, a) for a in answers), goals, i, env, k, just1)


def _solve_or(P, g, goals, i, env, k, just1):
    pairs = ((qv, a) for sub, qv in zip(g.sub, g.qv) for a in P.sub(sub, env, qv, False))
    return P._incorporate(pairs, goals, i, env, k, just1)


def _solve_not(P, g, goals, i, env, k, just1):
    if P.holds(g.sub[0], env):
        return []
    return P.seek(goals, i + 1, env, k, just1)


def _solve_imply(P, g, goals, i, env, k, just1):
    for s in g.extra:
        if has_var(resolve(env[s])):
            raise PlanningError(f"imply: the condition has an unbound variable {deref(env[s]).name}", g.loc)
    return _solve_and(P, g, goals, i, env, k, just1)


def _each_holds(P, g, env):
    """For each answer of a quantifier's bounds (lazily): do its conditions hold?"""
    bounds, conds = g.sub
    for a in P.sub(bounds, env, g.qv, False):
        mark = len(P.trail)
        P.bind_answer(g.qv, env, a)
        ok = P.holds(conds, env)
        P.state.undo(mark)
        yield ok


def _solve_forall(P, g, goals, i, env, k, just1):
    if all(_each_holds(P, g, env)):
        return P.seek(goals, i + 1, env, k, just1)
    return []


def _solve_exists(P, g, goals, i, env, k, just1):
    if any(_each_holds(P, g, env)):
        return P.seek(goals, i + 1, env, k, just1)
    return []


def _evaluate(g: Goal, env):
    try:
        return g.expr(env)
    except EvalError as e:
        raise PlanningError(str(e), g.loc) from None


def _solve_eval(P, g, goals, i, env, k, just1):
    if lisp.truthy(_evaluate(g, env)):
        return P.seek(goals, i + 1, env, k, just1)
    return []


def _solve_assign(P, g, goals, i, env, k, just1):
    val = _evaluate(g, env)
    cell = deref(env[g.slot])
    if type(cell) is Var:
        mark = len(P.trail)
        bind(cell, val, P.trail)
        r = P.seek(goals, i + 1, env, k, just1)
        P.state.undo(mark)
        return r
    if lisp.equalp(resolve(cell), val):
        return P.seek(goals, i + 1, env, k, just1)
    return []


def _solve_assign_star(P, g, goals, i, env, k, just1):
    vals = _evaluate(g, env)
    if not isinstance(vals, tuple):
        raise PlanningError("assign*: the expression must give a list", g.loc)
    chunks = []
    for val in vals:
        cell = deref(env[g.slot])
        mark = len(P.trail)
        if type(cell) is Var:
            bind(cell, val, P.trail)
        elif not lisp.equalp(resolve(cell), val):
            continue
        new = P.seek(goals, i + 1, env, k, just1)
        P.state.undo(mark)
        if new:
            if just1:
                return new
            chunks.append(new)
    return dedup_rev(chunks) if chunks else []


def _solve_collect(P, g, goals, i, env, k, just1):
    raw = P.sub(g.sub[0], env, g.qv, False)
    if not raw:
        return []
    vals = []
    undo = P.state.undo
    for a in raw:
        mark = len(P.trail)
        P.bind_answer(g.qv, env, a)
        v = resolve(instantiate(g.args[0], env))
        undo(mark)
        if g.kind == "SETOF" and v in vals:
            continue
        vals.append(v)
    cell = deref(env[g.slot])
    mark = len(P.trail)
    if type(cell) is Var:
        bind(cell, tuple(vals), P.trail)
    elif resolve(cell) != tuple(vals):
        return []
    r = P.seek(goals, i + 1, env, k, just1)
    undo(mark)
    return r


_META_CACHE: dict = {}


def _solve_meta(P, g, goals, i, env, k, just1):
    v = resolve(env[g.slot])
    if type(v) is Var or has_var(v):
        raise PlanningError("a condition variable is unbound (or not ground) when it is proved", g.loc)
    if v == ():
        return P.seek(goals, i + 1, env, k, just1)
    compiled = _META_CACHE.get(v)
    if compiled is None:
        ctx = Ctx("condition")
        gl = goal_list(to_form(v, g.loc), ctx, g.loc)
        compiled = _META_CACHE[v] = (gl, ctx.nvars)
    gl, n = compiled
    return P.seek(gl, 0, new_env(n), Cont(goals, i + 1, env, k), just1)


SOLVERS = {
    "META": _solve_meta,
    "ATOM": _solve_atom, "AND": _solve_and, "ENFORCE": _solve_enforce, "OR": _solve_or, "NOT": _solve_not, "IMPLY": _solve_imply,
    "FORALL": _solve_forall, "EXISTS": _solve_exists, "EVAL": _solve_eval, "ASSIGN": _solve_assign,
    "ASSIGN*": _solve_assign_star, "SETOF": _solve_collect, "BAGOF": _solve_collect, "CUT": _solve_cut,
}
