"""The solvers of the theorem prover: one function per kind of goal.

A solver takes (prover, goal, goals, i, env, then, just1) — the goal ``goals[i]``, the clause
environment, the continuation ``then`` (a ``Cont``, or the query's ``Proj``) and whether one
answer is enough — proves the goal and the rest through ``prover.seek``, and returns the
answers (values of the query's variables) in SHOP3's order.  Every solver undoes the bindings
it made before it returns.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import Protocol, Union, final

from plev_cli.errors import Loc, PlanningError
from plev_cli.shop2.compiler import CAxiom, EvalError, Goal
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.state import State, match_pattern
from plev_cli.shop2.terms import (
    UNB,
    Compound,
    Env,
    Slot,
    Trail,
    Var,
    bind,
    deref,
    has_var,
    instantiate,
    new_env,
    resolve,
    unify,
)

Answer = tuple[object, ...]      # the values of a query's variables
Answers = list[Answer]
Goals = tuple[Goal, ...]         # a compiled goal list
Qv = tuple[int, ...]             # a query's variables: slots of the clause environment
Axioms = dict[str, tuple[CAxiom, ...]]   # a program's axioms by predicate
# a memo's key: (condition id, what its answer depends on ...): a ``not``'s (id, state digest, bindings),
# a precondition's (id, just1, facts, "args" | "env", values)
MemoKey = tuple[int, object, object] | tuple[int, bool, tuple[int, ...], str, object]


class Proving(Protocol):
    """What a solver uses of the prover."""

    state: State
    cut_flags: list[object]   # the cut flags of the axiom proofs running, innermost last
    trail: Trail
    axioms: Axioms
    ticks: int
    unmemoised: set[int]

    def seek(self, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers: ...
    def sub(self, goals: Goals, env: Env, qv: Qv, just1: bool) -> Answers: ...
    def holds(self, goals: Goals, env: Env) -> bool: ...
    def incorporate(self, pairs: Iterable[tuple[Qv, Answer]], goals: Goals, i: int, env: Env, then: Then,
                    just1: bool) -> Answers: ...
    def tick(self) -> None: ...
    def bind_answer(self, qv: Qv, env: Env, answer: Answer) -> None: ...
    def memo_key(self, condition: object, env: Env) -> MemoKey | None: ...
    def recall(self, key: MemoKey) -> object: ...
    def remember(self, key: MemoKey, answer: object, steps: int, ordered: bool = True) -> None: ...
    def steps(self) -> int: ...
    def compiled_condition(self, value: object, loc: Loc | None) -> tuple[Goals, int]: ...


@final
class Proj:
    """End of a query: snapshot the values of its variables."""

    __slots__ = ("cells",)

    def __init__(self, cells: Env) -> None:
        self.cells = cells

    def snap(self) -> Answer:
        return tuple([resolve(c) for c in self.cells])


Then = Union["Cont", Proj]   # what a proof goes on with: the caller's rest, or the query's end


@final
class Cont:
    """Resume a caller's goal list after an axiom's body."""

    __slots__ = ("goals", "i", "env", "then")

    def __init__(self, goals: Goals, i: int, env: Env, then: Cont | Proj) -> None:
        self.goals, self.i, self.env, self.then = goals, i, env, then


def dedup_rev(chunks: list[Answers]) -> Answers:
    """SHOP3's repeated ``shop-union new old``: last chunk first, duplicates dropped."""
    if len(chunks) == 1:
        return chunks[0]
    out, seen = [], set()
    for chunk in reversed(chunks):
        for answer in chunk:
            if answer not in seen:
                seen.add(answer)
                out.append(answer)
    return out


def union(first: Answers, second: Answers) -> Answers:
    """``first`` then the answers of ``second`` not in it."""
    if not second:
        return first
    if not first:
        return second
    seen = set(first)
    return first + [a for a in second if a not in seen]



def _solve_atom(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    """A fact or an axiom: each matching fact (a ground goal is a membership test, otherwise
    the candidates come from the smallest index), then each axiom (SHOP3: facts' answers
    first, the axioms' after)."""
    prover.ticks -= 1
    if not prover.ticks:
        prover.tick()
    state, trail, undo = prover.state, prover.trail, prover.state.undo
    args, pred = goal.args, goal.pred
    ground = True
    vals = []
    for arg in args:
        ta = type(arg)
        if ta is Slot:
            x = env[arg.i]
            while type(x) is Var:
                bound = x.val
                if bound is UNB:
                    ground = False
                    break
                x = bound
            else:
                if type(x) is tuple and ground and has_var(x):
                    ground = False
            vals.append(x)
        elif ta is Compound:
            ground = False
            vals.append(arg)
        else:
            vals.append(arg)
    if ground:
        atom = (pred, *vals)
        facts = state.by_pred.get(pred)
        candidates: Iterable[Answer] = (atom,) if facts is not None and atom in facts else ()
    else:
        candidates = state.candidates(pred, vals, env)
    chunks: list[Answers] = []
    mark = len(trail)
    for fact in candidates:
        if match_pattern(args, fact, env, trail):
            new = prover.seek(goals, i + 1, env, then, just1)
            undo(mark)
            if new:
                if just1:
                    return new
                chunks.append(new)
        elif len(trail) > mark:
            undo(mark)
    answers = dedup_rev(chunks) if chunks else []
    axioms = prover.axioms.get(pred)
    if axioms:
        axiom_chunks: list[Answers] = []
        for axiom in axioms:
            new = _solve_axiom(prover, axiom, goal, goals, i, env, then, just1)
            if new:
                if just1:
                    return new
                axiom_chunks.append(new)
        if axiom_chunks:
            answers = union(answers, dedup_rev(axiom_chunks))
    return answers


def _solve_axiom(prover: Proving, axiom: CAxiom, goal: Goal, goals: Goals, i: int, env: Env, then: Then,
                 just1: bool) -> Answers:
    """The first branch of the axiom whose body (and the caller's rest) holds, up to a cut."""
    if len(axiom.head) != len(goal.args):
        return []
    trail, undo = prover.trail, prover.state.undo
    axiom_env = new_env(axiom.nvars)
    mark = len(trail)
    for head_arg, goal_arg in zip(axiom.head, goal.args):
        if not unify(instantiate(head_arg, axiom_env), instantiate(goal_arg, env), trail):
            undo(mark)
            return []
    cont = Cont(goals, i + 1, env, then)
    cut = axiom_env[axiom.cut_slot]
    active = prover.cut_flags
    active.append(cut)
    try:
        for branch in axiom.branches:
            new = prover.seek(branch.goals, 0, axiom_env, cont, just1 or branch.first)
            if new:
                undo(mark)
                return new
            if type(cut) is Var and cut.val is not UNB:
                break
    finally:
        active.pop()
    undo(mark)
    return []


def _solve_cut(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    """Commit to an axiom branch: the flag belongs to an activation, so it is not trailed.  As in
    SHOP3 (whose commit is a signal, handled by the innermost axiom proof running), the flag set is
    the innermost running axiom's: a branch whose body ends in another axiom's proof commits that
    one, and its own axiom goes on to its next branch when the rest fails (SHOP3's
    axiom-else-bug.lisp example, recorded in tests/corpus)."""
    active = prover.cut_flags
    flag = active[-1] if active else env[goal.slot]
    if type(flag) is Var:
        flag.val = True
    return prover.seek(goals, i + 1, env, then, just1)


def _solve_and(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    """A sub-query: all its answers first, then each one with the rest."""
    qv = goal.qv
    return prover.incorporate(((qv, a) for a in prover.sub(goal.sub[0], env, qv, False)), goals, i, env, then, just1)


def _solve_enforce(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    """A condition that must hold: failing is an error, with the domain's message."""
    qv = goal.qv
    answers = prover.sub(goal.sub[0], env, qv, False)
    if not answers:
        raise PlanningError(str(goal.extra), goal.loc)
    return prover.incorporate(((qv, a) for a in answers), goals, i, env, then, just1)


def _solve_or(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    """Each disjunct's answers in turn, as one incorporation (a later disjunct is proved only
    when it is needed)."""
    pairs = ((qv, a) for sub, qv in zip(goal.sub, goal.qv) for a in prover.sub(sub, env, qv, False))
    return prover.incorporate(pairs, goals, i, env, then, just1)


def _solve_not(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    """Negation as failure, memoised per (condition, bindings, state content).  Whether it holds
    does not depend on the facts' order, so its proof does not count as reading it (reuse.py)."""
    state = prover.state
    reads = state.order_reads
    if id(goal) in prover.unmemoised:   # the memo was not worth it for this condition
        holds = prover.holds(goal.sub[0], env)
        state.order_reads = reads
        return [] if holds else prover.seek(goals, i + 1, env, then, just1)
    key = prover.memo_key(goal, env)
    held = prover.recall(key) if key is not None else None
    if held is None:
        if key is None:
            held = prover.holds(goal.sub[0], env)
        else:
            start = prover.steps()
            held = prover.holds(goal.sub[0], env)
            prover.remember(key, held, prover.steps() - start, False)
        state.order_reads = reads
    if held:
        return []
    return prover.seek(goals, i + 1, env, then, just1)


def _solve_imply(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    slots = goal.extra if isinstance(goal.extra, tuple) else ()   # the condition's variables
    for s in slots:
        if has_var(resolve(env[s])):
            cell = deref(env[s])
            shown = cell.name if type(cell) is Var else lisp.fmt(resolve(cell))
            raise PlanningError(f"imply: the condition has an unbound variable {shown}", goal.loc)
    return _solve_and(prover, goal, goals, i, env, then, just1)


def _each_holds(prover: Proving, goal: Goal, env: Env) -> Iterator[bool]:
    """For each answer of a quantifier's bounds (lazily): do its conditions hold?"""
    bounds, conditions = goal.sub
    for answer in prover.sub(bounds, env, goal.qv, False):
        mark = len(prover.trail)
        prover.bind_answer(goal.qv, env, answer)
        held = prover.holds(conditions, env)
        prover.state.undo(mark)
        yield held


def _solve_forall(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    if all(_each_holds(prover, goal, env)):
        return prover.seek(goals, i + 1, env, then, just1)
    return []


def _solve_exists(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    if any(_each_holds(prover, goal, env)):
        return prover.seek(goals, i + 1, env, then, just1)
    return []


def _evaluate(goal: Goal, env: Env) -> object:
    expr = goal.expr
    if not callable(expr):
        raise PlanningError("an eval goal without an expression", goal.loc)
    try:
        return expr(env)
    except EvalError as e:
        raise PlanningError(str(e), goal.loc) from None


def _solve_eval(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    prover.ticks -= 1   # a step, as an atom is: a loop over facts whose tests are evals looks at the clock
    if not prover.ticks:
        prover.tick()
    if lisp.truthy(_evaluate(goal, env)):
        return prover.seek(goals, i + 1, env, then, just1)
    return []


def _solve_assign(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    prover.ticks -= 1
    if not prover.ticks:
        prover.tick()
    val = _evaluate(goal, env)
    cell = deref(env[goal.slot])
    if type(cell) is Var:
        mark = len(prover.trail)
        bind(cell, val, prover.trail)
        answers = prover.seek(goals, i + 1, env, then, just1)
        prover.state.undo(mark)
        return answers
    if lisp.equalp(resolve(cell), val):
        return prover.seek(goals, i + 1, env, then, just1)
    return []


def _solve_assign_star(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then,
                       just1: bool) -> Answers:
    """assign*: each value of a list in turn."""
    vals = _evaluate(goal, env)
    if not isinstance(vals, tuple):
        raise PlanningError("assign*: the expression must give a list", goal.loc)
    chunks = []
    for val in vals:
        prover.ticks -= 1
        if not prover.ticks:
            prover.tick()
        cell = deref(env[goal.slot])
        mark = len(prover.trail)
        if type(cell) is Var:
            bind(cell, val, prover.trail)
        elif not lisp.equalp(resolve(cell), val):
            continue
        new = prover.seek(goals, i + 1, env, then, just1)
        prover.state.undo(mark)
        if new:
            if just1:
                return new
            chunks.append(new)
    return dedup_rev(chunks) if chunks else []


def _solve_collect(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    """setof/bagof: the list of a term's values over the answers (setof drops repeats)."""
    raw = prover.sub(goal.sub[0], env, goal.qv, False)
    if not raw:
        return []
    vals = []
    undo = prover.state.undo
    for answer in raw:
        mark = len(prover.trail)
        prover.bind_answer(goal.qv, env, answer)
        val = resolve(instantiate(goal.args[0], env))
        undo(mark)
        if goal.kind == "SETOF" and val in vals:
            continue
        vals.append(val)
    cell = deref(env[goal.slot])
    mark = len(prover.trail)
    if type(cell) is Var:
        bind(cell, tuple(vals), prover.trail)
    elif resolve(cell) != tuple(vals):
        return []
    answers = prover.seek(goals, i + 1, env, then, just1)
    undo(mark)
    return answers


def _solve_meta(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    """A condition held in a variable, compiled once per prover and value."""
    val = resolve(env[goal.slot])
    if type(val) is Var or has_var(val):
        raise PlanningError("a condition variable is unbound (or not ground) when it is proved", goal.loc)
    if val == ():
        return prover.seek(goals, i + 1, env, then, just1)
    body, nvars = prover.compiled_condition(val, goal.loc)
    return prover.seek(body, 0, new_env(nvars), Cont(goals, i + 1, env, then), just1)


def _solve_error(prover: Proving, goal: Goal, goals: Goals, i: int, env: Env, then: Then, just1: bool) -> Answers:
    """A condition SHOP3 loads but signals an error on when it proves it (see
    :func:`plev_cli.shop2.goals.reached_error`)."""
    raise PlanningError(str(goal.extra), goal.loc)


SOLVERS: dict[str, Callable[..., Answers]] = {
    "META": _solve_meta, "ATOM": _solve_atom, "AND": _solve_and, "ENFORCE": _solve_enforce, "OR": _solve_or,
    "NOT": _solve_not, "IMPLY": _solve_imply, "FORALL": _solve_forall, "EXISTS": _solve_exists,
    "EVAL": _solve_eval, "ASSIGN": _solve_assign, "ASSIGN*": _solve_assign_star, "SETOF": _solve_collect,
    "BAGOF": _solve_collect, "CUT": _solve_cut, "ERROR": _solve_error,
}
