"""Applying an operator to the state (SHOP3's apply-operator), and what a step read and changed.

An operator's precondition takes its first answer; its delete list is applied before its add
list; protections are counted, and a step that breaks one is not applicable.  ``StepEffects``
tells the parallelizer which atoms a step read, required absent, added and deleted.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from typing import Union

from plev_cli.errors import PlanningError
from plev_cli.records import Frozen, setfield
from plev_cli.shop2.compiler import COperator, Effects, EvalError, Goal, Program, compile_domain, value
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.model import Domain, Problem
from plev_cli.shop2.plans import Cost, Step
from plev_cli.shop2.prover import BUILD_STEPS, Prover
from plev_cli.shop2.solvers import Goals, MemoKey
from plev_cli.shop2.state import STATE_ENCODINGS, Atom, State
from plev_cli.shop2.tasks import Task
from plev_cli.shop2.terms import Compound, Env, Trail, Var, has_var, instantiate, new_env, resolve, unify

PROTECTION = ":PROTECTION"
Protections = tuple[tuple[Atom, int], ...]   # ((atom, count), ...)
# What an operator does to a task in a state: (step, cost, deletions, additions), or NOT_APPLICABLE.
Outcome = Union[tuple[Step, Cost, list[Atom], list[Atom]], tuple[()]]


class Applied(Frozen):
    """An operator applied: the plan step, its cost, the protections after it, its bindings."""

    __slots__ = ("step", "cost", "protections", "env")
    step: Step
    cost: Cost
    protections: Protections
    env: Env

    def __init__(self, step: Step, cost: Cost, protections: Protections, env: Env) -> None:
        setfield(self, "step", step)
        setfield(self, "cost", cost)
        setfield(self, "protections", protections)
        setfield(self, "env", env)


class StepEffects(Frozen):
    """What one plan step read and changed, for the parallelizer.

    ``reads``: ground atoms its precondition matched; ``absent``: atoms or patterns (variables as
    ``"?"``) its precondition required to be absent, and patterns it read under a quantifier;
    ``adds``/``dels``: the ground atoms the step actually added/deleted in the replayed state."""

    __slots__ = ("step", "reads", "absent", "adds", "dels")
    step: Step
    reads: frozenset[Atom]
    absent: frozenset[Atom]
    adds: frozenset[Atom]
    dels: frozenset[Atom]

    def __init__(self, step: Step, reads: frozenset[Atom], absent: frozenset[Atom], adds: frozenset[Atom],
                 dels: frozenset[Atom]) -> None:
        setfield(self, "step", step)
        setfield(self, "reads", reads)
        setfield(self, "absent", absent)
        setfield(self, "adds", adds)
        setfield(self, "dels", dels)


def mutable_predicates(program: Program) -> frozenset[str] | None:
    """The predicates some operator adds or deletes (the others keep their facts, in their
    order, for the whole search); None when an effect's predicate is not known in advance."""
    preds: set[str] = set()
    for op in program.operators.values():
        for effects in (op.dels, op.adds):
            if effects.var is not None:
                return None
            for item in effects.items:
                if item[0] == "PROT":
                    continue
                for term in ((item[1],) if item[0] == "ATOM" else item[3]):
                    items = term.items if isinstance(term, Compound) else term
                    if not isinstance(items, tuple) or not items or not isinstance(items[0], str):
                        return None
                    preds.add(items[0])
    return frozenset(preds)


def initial_state(problem: Problem, encoding: str = "indexed") -> State:
    """The problem's initial facts in the chosen state encoding."""
    return STATE_ENCODINGS[encoding](_atom(value(f)) for f in problem.state)


def _atom(fact: object) -> Atom:
    if not isinstance(fact, tuple):
        raise TypeError(f"a fact of the initial state is not a list: {fact!r}")
    return fact


def unify_head(head: tuple[object, ...], args: tuple[object, ...], env: Env, trail: Trail) -> bool:
    """Unify a clause head's compiled arguments with a task's arguments."""
    for pattern, arg in zip(head, args):
        if not unify(instantiate(pattern, env), arg, trail):
            return False
    return True


def apply_operator(prover: Prover, op: COperator, task: Task, protections: Protections,
                   keep_bindings: bool = True) -> Applied | None:
    """Apply ``op`` to ``task`` in the prover's state; None when it is not applicable (the
    state is then as before).  Without ``keep_bindings`` (no StepEffects wanted), what the
    operator would do — step, cost, deletions, additions — is kept per (operator, ground task,
    facts its precondition and effects read), and ``Applied.env`` is empty."""
    args = task.args
    if len(args) != len(op.head):
        raise PlanningError(f"task ({op.name.lower()} ...) has {len(args)} argument(s) but the operator "
                            f"takes {len(op.head)}", op.loc)
    state = prover.state
    mark = len(state.trail)
    key: MemoKey | None = None
    if not keep_bindings and not has_var(args) and prover.worth_keeping(id(op)):
        facts = prover.facts_key(op, lambda: _goals_read(op))
        if facts is not None:
            key = (id(op), args, facts)
    outcome: Outcome | None = _recalled(prover.recall(key)) if key is not None else None
    env: Env = []
    if outcome is None:
        env = new_env(op.nvars)
        start, reads = prover.steps(), state.order_reads
        outcome = _outcome(prover, op, task, env)
        if key is not None:
            prover.remember(key, outcome, prover.steps() - start + BUILD_STEPS, state.order_reads != reads)
            env = []
    if not outcome:
        state.undo(mark)
        return None
    step, cost, deletions, additions = outcome
    protections = _apply(state, op, deletions, additions, protections)
    for atom, _count in protections:
        if not state.contains(atom) and not _holds(prover, atom):
            state.undo(mark)
            return None
    for atom in additions:
        if atom[0] == PROTECTION:
            if not _holds(prover, _protected(atom)):
                raise PlanningError(f"operator {op.name.lower()} adds a protection of {lisp.fmt(atom[1])}, "
                                    f"which does not hold", op.loc)
            protections = _add_protection(protections, _protected(atom))
    return Applied(step, cost, protections, env)


NOT_APPLICABLE: tuple[()] = ()   # the outcome of an operator whose precondition fails


def _recalled(known: object) -> Outcome | None:
    """An outcome the prover kept (``remember``), or None."""
    if known is None or not isinstance(known, tuple):
        return None
    return known   # what _outcome returned under this key


def _outcome(prover: Prover, op: COperator, task: Task, env: Env) -> Outcome:
    """(step, cost, deletions, additions) of the operator on the task in this state, with
    ``env`` bound to its precondition's first answer; NOT_APPLICABLE when it has none."""
    args = task.args
    if not unify_head(op.head, args, env, prover.trail):
        return NOT_APPLICABLE
    if op.pre is not None:
        answers = prover.find(op.pre, env, True, None if has_var(args) else args)
        if not answers:
            return NOT_APPLICABLE
        prover.bind_answer(op.pre.qv, env, answers[0])
    deletions = _effects(prover, op.dels, env, op)
    additions = _effects(prover, op.adds, env, op)
    step = (op.name,) + tuple([resolve(instantiate(a, env)) for a in op.head])
    return step, _cost(op, env), deletions, additions


def _goals_read(op: COperator) -> list[Goals]:
    """The goal lists an operator proves: its precondition and its effects' forall conditions."""
    goals = [op.pre.goals] if op.pre is not None else []
    for effects in (op.dels, op.adds):
        goals.extend(item[2] for item in effects.items if item[0] == "FORALL")
    return goals


def _apply(state: State, op: COperator, deletions: list[Atom], additions: list[Atom], protections: Protections
           ) -> Protections:
    """Deletions (a protection in the delete list lifts one count), then additions."""
    for atom in deletions:
        if atom[0] == PROTECTION:
            protections = _del_protection(protections, _protected(atom))
        else:
            state.delete(atom)
    for atom in additions:
        if atom[0] != PROTECTION:
            if has_var(atom):
                raise PlanningError(f"operator {op.name.lower()} would add the non-ground atom "
                                    f"{lisp.fmt(_show(atom))}: a variable in its effects is unbound", op.loc)
            state.add(atom)
    return protections


def _protected(item: Atom) -> Atom:
    """The atom of a (:PROTECTION atom) effect item."""
    atom = item[1]
    if not isinstance(atom, tuple):
        raise TypeError(f"a protection of a non-atom: {atom!r}")
    return atom


def _holds(prover: Prover, atom: Atom) -> bool:
    """Is the atom a fact, or provable through the axioms?"""
    if prover.state.contains(atom):
        return True
    goal = Goal("ATOM", None, pred=str(atom[0]), args=tuple(atom[1:]))
    return prover.holds((goal,), [])


def _effects(prover: Prover, effects: Effects, env: Env, op: COperator) -> list[Atom]:
    """SHOP3's process-add-list: each item is pushed to the front of the list (shop-union)."""
    items: list[object]
    if effects.var is not None:
        items = list(_effect_list(resolve(instantiate(effects.var, env)), op))
    else:
        items = []
        for item in effects.items:
            kind = item[0]
            if kind == "ATOM":
                items.append(resolve(instantiate(item[1], env)))
            elif kind == "PROT":
                items.append((PROTECTION, resolve(instantiate(item[1], env))))
            else:
                _, qv, goals, terms = item
                for answer in prover.sub(goals, env, qv, False):
                    mark = len(prover.trail)
                    prover.bind_answer(qv, env, answer)
                    items.extend(resolve(instantiate(t, env)) for t in terms)
                    prover.state.undo(mark)
    if effects.in_order:   # a PDDL action's: each atom pushed to the front below, so last first
        items.reverse()
    out: list[Atom] = []
    for atom in items:
        if not (type(atom) is tuple and atom):   # e.g. an effect ?x bound to NIL: SHOP3 has no atom to add
            raise PlanningError(f"operator {op.name.lower()}: an effect is {lisp.fmt(_show(atom))}, not an atom",
                                op.loc)
        if atom in out:
            out.remove(atom)
        out.insert(0, atom)
    return out


def _effect_list(effects: object, op: COperator) -> list[Atom]:
    """A whole effect list given by a variable: it must be bound to a list of atoms."""
    if type(effects) is Var:
        raise PlanningError(f"operator {op.name.lower()}: effect variable {effects.name} is unbound", op.loc)
    if effects == ():
        return []
    if not isinstance(effects, tuple):
        raise PlanningError(f"operator {op.name.lower()}: effect list {lisp.fmt(effects)} is not a list of atoms",
                            op.loc)
    atoms = [a for a in effects if isinstance(a, tuple) and a]
    if len(atoms) != len(effects):
        raise PlanningError(f"operator {op.name.lower()}: effect list {lisp.fmt(effects)} is not a list of atoms",
                            op.loc)
    return atoms


def add_cost(total: Cost, cost: Cost, op: COperator) -> Cost:
    """The plan's cost so far plus a step's: an error at the operator, not an OverflowError, when an
    integer cost too large for a float meets a float one."""
    try:
        return total + cost
    except OverflowError:
        raise PlanningError(f"the plan's total cost overflows the float range with the cost of "
                            f"{op.name.lower()}", op.loc) from None


def _cost(op: COperator, env: Env) -> Cost:
    """The step's cost: 1.0 without a cost expression; a non-number counts 1."""
    if not callable(op.cost):   # None: no cost expression
        return 1.0
    try:
        cost = op.cost(env)
    except EvalError as e:
        raise PlanningError(f"cost of {op.name.lower()}: {e}", op.loc) from None
    if isinstance(cost, (int, float, Fraction)) and not isinstance(cost, bool):
        return cost
    return 1


def _show(x: object) -> object:
    if type(x) is Var:
        return x.name
    if type(x) is tuple:
        return tuple(_show(e) for e in x)
    return x


def _add_protection(protections: Protections, atom: Atom) -> Protections:
    out = list(protections)
    for j, (protected, count) in enumerate(out):
        if protected == atom:
            out[j] = (protected, count + 1)
            return tuple(out)
    return tuple(out) + ((atom, 1),)


def _del_protection(protections: Protections, atom: Atom) -> Protections:
    out = list(protections)
    for j, (protected, count) in enumerate(out):
        if protected == atom:
            if count > 1:
                out[j] = (protected, count - 1)
            else:
                del out[j]
            return tuple(out)
    return protections


# ---------------------------------------------------------------------------------------
# what a step read and changed


def effects_of(op: COperator, applied: Applied, trail: Trail, mark: int) -> StepEffects:
    """A step's effects: its precondition's atoms under the bindings, the trail's changes since mark."""
    changes = [e for e in trail[mark:] if type(e) is tuple]
    reads: set[Atom] = set()
    absent: set[Atom] = set()
    if op.pre is not None:
        _collect_reads(op.pre.goals, applied.env, reads, absent, False)
    return StepEffects(applied.step, frozenset(reads), frozenset(absent),
                       frozenset(a for sign, a in changes if sign == "+"),
                       frozenset(a for sign, a in changes if sign == "-"))


def step_effects(program: Program | Domain, problem: Problem, steps: Sequence[Step]) -> list[StepEffects]:
    """Replay ``steps`` from the problem's initial state and report each step's effects."""
    if not isinstance(program, Program):
        program = compile_domain(program)
    state = initial_state(problem)
    prover = Prover(state, program.axioms)
    out: list[StepEffects] = []
    protections: Protections = ()
    for n, step in enumerate(steps):
        op = program.operators.get(step[0]) if isinstance(step[0], str) else None
        if op is None:
            raise PlanningError(f"step {n + 1} ({str(step[0]).lower()} ...) has no operator", problem.loc)
        before = len(state.trail)
        applied = apply_operator(prover, op, Task(False, str(step[0]), tuple(step[1:])), protections)
        if applied is None:
            raise PlanningError(f"step {n + 1} ({lisp.fmt(step)}) is not applicable when the plan is replayed",
                                problem.loc)
        protections = applied.protections
        out.append(effects_of(op, applied, state.trail, before))
    return out


def _pattern(x: object) -> object:
    x = resolve(x)
    if type(x) is Var:
        return "?"
    if type(x) is tuple:
        return tuple(_pattern(e) for e in x)
    return x


def _collect_reads(goals: tuple[Goal, ...], env: Env, reads: set[Atom], absent: set[Atom], negated: bool) -> None:
    for goal in goals:
        kind = goal.kind
        if kind == "ATOM":
            atom = (goal.pred,) + tuple(_pattern(instantiate(a, env)) for a in goal.args)
            ground = "?" not in _flat(atom)
            if negated or not ground:
                absent.add(atom)
            else:
                reads.add(atom)
        elif kind == "NOT":
            _collect_reads(goal.sub[0], env, reads, absent, not negated)
        elif kind in ("AND", "OR", "IMPLY", "FORALL", "EXISTS", "SETOF", "BAGOF"):
            for sub in goal.sub:
                _collect_reads(sub, env, reads, absent, negated)


def _flat(x: object) -> list[object]:
    """The atoms of a nested tuple, depth first."""
    out: list[object] = []
    todo = [x]
    while todo:
        item = todo.pop()
        if type(item) is tuple:
            todo.extend(reversed(item))
        else:
            out.append(item)
    return out
