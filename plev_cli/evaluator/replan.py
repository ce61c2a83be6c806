"""Replanning from the observed state: execute the chosen plan under a monitor, and when an action fails or
stalls, plan what is left of the task network from what happened, choose again, continue
(docs/replanning.md).

The state a replan starts from is

1. the problem's initial facts,
2. changed by the planner's own effects (``StepEffects``: the SHOP2 operators' adds and deletes) of every
   action that *succeeded*, in plan order,
3. corrected by what the executor observed (``Done.facts``), mapped to the domain's facts by
   :func:`apply_observations` — the robot's area, torso and arm postures, where the objects are, a door's
   state.

What is left of the task network: the problem's top-level tasks from the first one whose actions have not
all succeeded (a top-level task of the RACE domain is a goal — ``drive_to``, ``serve_object`` — its
methods reach from any state, so a task half done is planned again from where the robot is).  The plans of
that (state, tasks) problem are evaluated with the durations measured so far in the run overlaid on the
table, and the same metric chooses.  Every decision, every plan considered and the state of each replan go
into the :class:`Mission` (the run's record).

The executor is any :class:`~plev_cli.evaluator.protocol.StepExecutor`: the simulator with faults, or a
robot behind ``--executor CMD``.  Where no plan from the observed state exists the mission stops there,
with nothing running (every running action has finished or was cancelled) and every Done recorded.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, cast

from plev_cli.errors import PlanningError
from plev_cli.evaluator.choice.evaluation import Evaluation, PlanResult, Settings
from plev_cli.evaluator.choice.metrics import ThesisLike, ThesisMetric
from plev_cli.evaluator.dispatch import Dispatched, run_steps
from plev_cli.evaluator.durations.table import DurationTable, Estimate, make_key
from plev_cli.evaluator.loop import choose_plan
from plev_cli.evaluator.monitor import Decision, Monitor, Prediction
from plev_cli.evaluator.parallel.schedule import predecessors
from plev_cli.evaluator.pipeline import Loaded, Sources, evaluate_problem, prepare_loaded
from plev_cli.evaluator.protocol import Answer, Cancel, Done, Fact, Log, Outcome, StepExecutor
from plev_cli.records import replace as replace_record
from plev_cli.shop2 import search
from plev_cli.shop2.plans import Step, plan_tree
from plev_cli.shop2.reader import SList

Atom = tuple[str, ...]
MAX_REPLANS = 8
REPLAN_LARGE = 200  # decompositions above which a replan optimises (the choices only) instead of costing every plan
ARM_CLASS = {"ARMTUCKEDPOSTURE": "TUCKED", "ARMUNTUCKEDPOSTURE": "SIDE", "ARMTOSIDEPOSTURE": "SIDE",
             "ARMCARRYPOSTURE": "CARRY"}  # the domain's arm postures, by what the robot can observe
ARM_CANONICAL = {"TUCKED": "ARMTUCKEDPOSTURE", "SIDE": "ARMTOSIDEPOSTURE", "CARRY": "ARMCARRYPOSTURE"}


# --------------------------------------------------------------------------- the record


@dataclass(frozen=True, slots=True)
class Executed:
    """One attempted action: which segment (0: the first plan) and step, times on the executor's clock."""

    segment: int
    step: int
    action: str
    start: float
    end: float
    outcome: str
    predicted: float
    std: float | None
    message: str = ""


@dataclass(frozen=True, slots=True)
class Segment:
    """One plan chosen and executed: from which tasks and state, the plans considered, the latency."""

    start: float  # executor clock when the plan was chosen
    tasks: tuple[Atom, ...]
    state: tuple[Atom, ...]  # the facts planned from
    plan: PlanResult
    considered: tuple[tuple[int | None, float], ...]  # (plan number, predicted value) of every plan evaluated
    latency: float | None  # seconds from the detection that caused it to this plan (None: the first plan)
    trigger: Decision | None = None
    evaluation: Evaluation | None = None  # the plans evaluated (for the explanation of the choice)
    cpu: float | None = None  # the latency's CPU seconds of this process (a loaded machine inflates them less)


@dataclass(slots=True)
class Mission:
    problem: str
    metric: str
    segments: list[Segment] = field(default_factory=list)
    executed: list[Executed] = field(default_factory=list)
    decisions: list[Decision] = field(default_factory=list)
    log: list[tuple[float, str]] = field(default_factory=list)
    succeeded: bool = False
    reason: str = ""
    end: float = 0.0

    @property
    def replans(self) -> int:
        return max(0, len(self.segments) - 1)

    @property
    def latencies(self) -> list[float]:
        return [s.latency for s in self.segments if s.latency is not None]

    @property
    def cpu_latencies(self) -> list[float]:
        return [s.cpu for s in self.segments if s.cpu is not None]


# --------------------------------------------------------------------------- observations → domain facts


def apply_observations(facts: Sequence[Atom], observed: Iterable[Fact], initial: Sequence[Atom]) -> list[Atom]:
    """The facts with the executor's observations applied (the vocabulary of docs/replanning.md):
    ``(ROBOT-AT area|NONE)`` with, between places, ``(ROBOT-LEFT area)`` (taken as the robot's area: the
    next drive goes on from where the base is), ``(TORSO posture|UNKNOWN)``, ``(ARM arm SIDE|TUCKED|CARRY|UNKNOWN)``,
    ``(OBJECT obj TRAY area|GRIPPER arm|LOST)``, ``(DOOR door OPEN|CLOSED)``; an unknown observation is
    ignored."""
    state = list(facts)
    seen = [(obs[0].upper(), tuple(a.upper() for a in obs[1:])) for obs in observed]
    left = {args[0] for kind, args in seen if kind == "ROBOT-LEFT" and len(args) == 1}
    for kind, args in seen:
        if kind == "ROBOT-AT" and len(args) == 1:
            state = _robot_at(state, args[0] if args[0] != "NONE" or len(left) != 1 else next(iter(left)))
        elif kind == "TORSO" and len(args) == 1:
            state = [f for f in state if f[0] != "HASTORSOPOSTURE"] + \
                [("HASTORSOPOSTURE", t, args[0]) for t in _torsos(facts) if args[0] != "UNKNOWN"]
        elif kind == "ARM" and len(args) == 2:
            state = _arm(state, *args)
        elif kind == "DOOR" and len(args) == 2:
            state = _door(state, args[0], args[1], initial)
        elif kind == "OBJECT" and len(args) >= 2 and args[1] == "LOST":
            state = _lost(state, args[0])
    return state


def _robot_at(state: list[Atom], area: str) -> list[Atom]:
    holders = {f[2] for f in state if f[:2] == ("INSTANCE", "ROBOTAT") and len(f) == 3}
    kept = [f for f in state if not (f[0] == "HASAREA" and len(f) == 3 and f[1] in holders)]
    return kept + ([("HASAREA", h, area) for h in sorted(holders)] if area != "NONE" else [])


def _torsos(facts: Sequence[Atom]) -> list[str]:
    return sorted({f[1] for f in facts if f[0] == "HASTORSOPOSTURE" and len(f) == 3}) or ["TORSO1"]


def _arm(state: list[Atom], arm: str, seen: str) -> list[Atom]:
    now = [f for f in state if f[0] == "HASARMPOSTURE" and len(f) == 3 and f[1] == arm]
    if seen != "UNKNOWN" and now and all(ARM_CLASS.get(f[2]) == seen for f in now):
        return state  # the domain's posture is the one observed
    kept = [f for f in state if f not in now]
    return kept + ([("HASARMPOSTURE", arm, ARM_CANONICAL[seen])] if seen in ARM_CANONICAL else [])


def _door(state: list[Atom], door: str, seen: str, initial: Sequence[Atom]) -> list[Atom]:
    """A closed door is no passage: its (INSTANCE DOOR d) and (HASDOORPROPERTY d p) go (no method can pick it
    or traverse it); an open one gets back the ones the problem had."""
    facts = {f for f in initial if f == ("INSTANCE", "DOOR", door) or f[:2] == ("HASDOORPROPERTY", door)}
    if seen == "CLOSED":
        return [f for f in state if f not in facts]
    if seen == "OPEN":
        return state + sorted(facts - set(state))
    return state


def _lost(state: list[Atom], obj: str) -> list[Atom]:
    """An object the robot no longer has: the tray placement or grasp that named it goes."""
    holders = {f[1] for f in state if len(f) == 3 and f[0] in ("HASPHYSICALENTITY", "HASPASSIVEOBJECT")
               and f[2] == obj}
    return [f for f in state if not (len(f) >= 2 and f[1] in holders)
            and not (len(f) == 3 and f[0] == "INSTANCE" and f[2] in holders)]


def replay(facts: Sequence[Atom], effects: Sequence[search.StepEffects], done: Iterable[int]) -> list[Atom]:
    """The facts after the steps ``done`` (plan positions), their effects applied in plan order."""
    state = list(facts)
    for i in sorted(done):
        e = effects[i]
        dels = {_atom(a) for a in e.dels}
        state = [f for f in state if f not in dels] + [a for a in map(_atom, e.adds) if a not in state]
    return state


def _atom(a: Iterable[object]) -> Atom:
    return tuple(str(x).upper() for x in a)


# --------------------------------------------------------------------------- planning from a state


def problem_at(loaded: Loaded, state: Sequence[Atom], tasks: Sequence[Atom]) -> Loaded:
    """The loaded problem with its initial state and task list replaced."""
    problem = replace_record(loaded.problem, state=tuple(SList(f) for f in state), tasks=SList(SList(t) for t in tasks))
    return replace(loaded, problem=problem)


def choose_from(loaded: Loaded, table: DurationTable, settings: Settings, metric: ThesisLike
                ) -> tuple[Evaluation, PlanResult]:
    """Plans of the loaded problem, evaluated with ``table``; the metric's choice (PlanningError: none).  A
    space of more than ``REPLAN_LARGE`` decompositions is optimised (``evaluate``'s rule, with a lower
    threshold: the exact optimiser makes the same choice without costing every plan)."""
    if settings.large is not None and settings.large > REPLAN_LARGE:
        settings = replace(settings, large=REPLAN_LARGE)
    prepared = prepare_loaded(loaded, settings)
    ev = evaluate_problem(Sources(str(loaded.problem_path)), settings, table=table, planned=prepared)
    return ev, choose_plan(ev, metric)


def task_spans(loaded: Loaded, tasks: Sequence[Atom], steps: Sequence[tuple[str, ...]]) -> list[range]:
    """For each top-level task, the positions of ``steps`` that are its actions: task by task, the plan of it
    alone (from the state the earlier ones left) that ``steps`` continues with.  In a total-order SHOP2
    domain a task's actions are contiguous and follow the earlier tasks'."""
    spans: list[range] = []
    at = 0
    state = [tuple(str(x).upper() for x in f) for f in loaded.problem.state]
    for k, task in enumerate(tasks):
        one = problem_at(loaded, state, [task])
        best: tuple[int, list[search.StepEffects]] | None = None
        rest = [tasks[j] for j in range(k + 1, len(tasks))]
        options = search.SearchOptions(which="all", effects=True, plan_limit=5000)
        for plan in search.find_plans(one.program, one.problem, options):
            got = tuple(tuple(str(x).upper() for x in s) for s in plan.steps if not str(s[0]).startswith("!!"))
            if tuple(steps[at:at + len(got)]) == got and (best is None or (len(got) > best[0] and not rest)):
                best = (len(got), [e for e in plan.effects if isinstance(e, search.StepEffects)])
                if rest:
                    break
        if best is None:
            spans.extend(range(at, at) for _ in range(len(tasks) - k))
            return spans
        spans.append(range(at, at + best[0]))
        state = replay(state, best[1], range(best[0]))
        at += best[0]
    return spans


def remaining_tasks(tasks: Sequence[Atom], spans: Sequence[range], succeeded: set[int]) -> list[Atom]:
    """The top-level tasks from the first one whose actions have not all succeeded."""
    for k, span in enumerate(spans):
        if not set(span) <= succeeded:
            return list(tasks[k:])
    return []


def measured_table(table: DurationTable, executed: Sequence[Executed]) -> DurationTable:
    """``table`` with the durations measured in this run averaged in (succeeded actions only)."""
    seen: dict[tuple[str, tuple[str, ...]], list[float]] = {}
    for e in executed:
        if e.outcome == "succeeded":
            parts = e.action.split()
            seen.setdefault(make_key(parts[0], parts[1:]), []).append(e.end - e.start)
    top = {}
    for key, xs in seen.items():
        prior = table.get(*key)
        n0 = prior.n if prior.known else 0
        mean = (prior.mean * n0 + sum(xs)) / (n0 + len(xs))
        top[key] = Estimate(mean, prior.std, n0 + len(xs), "store")
    return table.overlay(DurationTable(top)) if top else table


# --------------------------------------------------------------------------- what is left of the task network


Tree = list[dict[str, Any]]  # a plan's decomposition (``plans.plan_tree``)


def decomposition(loaded: Loaded, steps: Sequence[tuple[str, ...]], limit: int = 5000
                  ) -> tuple[Tree | None, list[search.StepEffects] | None]:
    """The decomposition tree (``plans.plan_tree``) of the first plan of the loaded problem with exactly
    these steps, and each step's StepEffects as the search applied them ((None, None): not among the first
    ``limit`` plans); the search is cut wherever a partial plan leaves the steps (the branch-and-bound
    hook), so only the decompositions of this plan are explored — one search for both, no replay."""
    wanted = tuple(steps)

    def along(read: object, step: Step) -> object:  # prune every partial plan that leaves these steps
        if str(step[0]).startswith("!!"):
            return read
        k = int(read)  # type: ignore[call-overload]
        return k + 1 if k < len(wanted) and tuple(str(x).upper() for x in step) == wanted[k] else None

    options = search.SearchOptions(which="all", tree=True, effects=True, plan_limit=limit, extend=along, acc0=0)
    for plan in search.find_plans(loaded.program, loaded.problem, options):
        got = tuple(tuple(str(x).upper() for x in s) for s in plan.steps if not str(s[0]).startswith("!!"))
        if got == tuple(steps):
            effects = [e for e in plan.effects if isinstance(e, search.StepEffects)]
            return plan_tree(plan), effects if len(effects) == len(wanted) else None
    return None, None


def plan_tree_of(loaded: Loaded, steps: Sequence[tuple[str, ...]], limit: int = 5000) -> Tree | None:
    """The decomposition tree of :func:`decomposition` alone."""
    return decomposition(loaded, steps, limit)[0]


def remainders(tree: Sequence[dict[str, Any]], succeeded: set[Any]) -> list[list[Atom]]:
    """What is left of a decomposition tree, finest first: at depth limit L a task none of whose actions
    succeeded is kept whole (planned again freely), a partly done one is opened (its done children dropped)
    down to depth L, a done one dropped.  The list runs from the deepest L that changes anything to L = 0
    (the top-level tasks from the first not done)."""
    return [[_atom(n["task"]) for n in nodes] for nodes in remainder_nodes(tree, succeeded)]


def remainder_nodes(tree: Sequence[dict[str, Any]], succeeded: set[Any]) -> list[list[dict[str, Any]]]:
    """:func:`remainders` as the tree's nodes themselves (so a replan's plan can be grafted in their place)."""
    out: list[list[dict[str, Any]]] = []
    seen: list[list[Atom]] = []
    for limit in range(_depth(tree), -1, -1):
        left = [kept for node in tree for kept in _left(node, succeeded, limit)]
        atoms = [_atom(n["task"]) for n in left]
        if atoms not in seen:
            seen.append(atoms)
            out.append(left)
    return out


def graft(nodes: Sequence[dict[str, Any]], tree: Sequence[dict[str, Any]], segment: int) -> bool:
    """Put a replan's decomposition ``tree`` (one top-level node per task of the remainder ``nodes``) in
    place of those nodes, its steps named (segment, step); False when the two do not line up."""
    if len(nodes) != len(tree) or any(_atom(n["task"]) != _atom(t["task"]) for n, t in zip(nodes, tree)):
        return False
    for node, new in zip(nodes, tree):
        node.clear()
        node.update(relabel(new, segment))
    return True


def relabel(node: dict[str, Any], segment: int) -> dict[str, Any]:
    """A copy of a plan_tree node with each step index i as (segment, i)."""
    out = {k: v for k, v in node.items() if k not in ("children", "step")}
    if "children" in node:
        out["children"] = [relabel(kid, segment) for kid in node["children"]]
    if node.get("step") is not None:
        out["step"] = (segment, node["step"])
    return out


def _steps_of(node: dict[str, Any]) -> list[Any]:
    if "children" in node:
        return [i for kid in node["children"] for i in _steps_of(kid)]
    return [node["step"]] if node.get("step") is not None else []


def _depth(tree: Sequence[dict[str, Any]]) -> int:
    return max((1 + _depth(n["children"]) for n in tree if "children" in n), default=0)


def _left(node: dict[str, Any], succeeded: set[Any], limit: int) -> list[dict[str, Any]]:
    steps = _steps_of(node)
    if set(steps) <= succeeded:
        return []
    if limit == 0 or "children" not in node or not set(steps) & succeeded:
        return [node]
    return [kept for kid in node["children"] for kept in _left(kid, succeeded, limit - 1)]


# --------------------------------------------------------------------------- executing with a monitor


def execute(steps: Sequence[tuple[str, ...]], preds: Sequence[frozenset[int]], predicted: Sequence[float],
            executor: StepExecutor, monitor: Monitor, log: list[tuple[float, str]],
            meanwhile: Callable[[], object] | None = None) -> Dispatched:
    """One plan on ``executor`` by ``dispatch.run_steps`` with the monitor as its watch (woken when a
    threshold is crossed), each Done and log line into ``log``.  ``meanwhile`` runs once, as soon as the
    first actions have been started (the dispatcher's first wait): work the next replan needs that can
    be done while the robot moves."""
    pending = [meanwhile] if meanwhile is not None else []

    def watch(now: float, answer: Answer | None, running: Mapping[int, float]) -> list[Cancel]:
        if isinstance(answer, Done):
            log.append((answer.time, f"step {answer.step} {answer.outcome} after {answer.duration:.2f} s"
                        + (f": {answer.message}" if answer.message else "")))
        elif isinstance(answer, Log):
            log.append((answer.time, answer.text))
        return monitor.watch(now, answer, running)

    def wake(now: float, running: Mapping[int, float]) -> float | None:
        while pending:
            pending.pop()()
        return monitor.next_wake(now, running)

    return run_steps(steps, preds, executor, watch, predicted=predicted, wake=wake)


def _dones(run: Dispatched) -> list[Done]:
    """What was measured, as the executor's Dones (in arrival order)."""
    return [Done(m.index, m.end, cast(Outcome, m.outcome), m.duration, m.facts, m.message) for m in run.measured]


# --------------------------------------------------------------------------- the mission


@dataclass(slots=True)
class Known:
    """What a replan needs of the executed segment's plan beyond its steps: its decomposition tree and each
    step's StepEffects (one search, :func:`decomposition`), computed once, while its first actions run."""

    loaded: Loaded  # the segment's problem (its state and tasks)
    steps: Sequence[tuple[str, ...]]
    tree: Tree | None = None
    effects: list[search.StepEffects] | None = None
    done: bool = False

    def compute(self) -> Known:
        if not self.done:
            self.tree, self.effects = decomposition(self.loaded, self.steps)
            if self.effects is None:
                self.effects = self.loaded.effects(self.steps)
            self.done = True
        return self


@dataclass(frozen=True, slots=True)
class Left:
    """After a segment: the observed state, the segment's steps that count as done, the mission's steps
    done so far (segment, step), and what is left of the task network (finest first; ``pending``: the
    same as nodes of the mission's tree, None without a tree)."""

    state: list[Atom]
    done: set[int]
    succeeded: set[tuple[int, int]]
    candidates: list[list[Atom]]
    pending: list[list[dict[str, Any]]] | None


def what_is_left(initial: Sequence[Atom], tasks: Sequence[Atom], known: Known, dones: Sequence[Done],
                 tree: Tree | None, succeeded: set[tuple[int, int]], segment: int) -> Left:
    """A replan's input after segment ``segment`` (``known``: its plan) ended with ``dones``: the state
    with the succeeded steps' effects and the observations, and the remainders of the mission's tree."""
    known.compute()
    effects = known.effects or []
    ok = {d.step for d in dones if d.outcome == "succeeded"}
    start = [_atom(f) for f in known.loaded.problem.state]
    state = apply_observations(replay(start, effects, ok), [f for d in dones for f in d.facts], initial)
    ok |= achieved(effects, dones, state)
    now = succeeded | {(segment, i) for i in ok}
    if tree is not None:
        pending = remainder_nodes(tree, now)
        return Left(state, ok, now, [[_atom(n["task"]) for n in nodes] for nodes in pending], pending)
    seg_loaded = problem_at(known.loaded, state, tasks)  # no tree (a plan the tree search did not find again)
    return Left(state, ok, now, [remaining_tasks(tasks, task_spans(seg_loaded, tasks, known.steps), ok)], None)


def fly(loaded: Loaded, table: DurationTable, executor: StepExecutor, settings: Settings = Settings(),
        metric: ThesisLike = ThesisMetric.PARALLEL, max_replans: int = MAX_REPLANS) -> Mission:
    """Execute the problem's chosen plan on ``executor``, replanning from the observed state after each
    failure or stall, until the task network is done or no plan is left."""
    initial = [tuple(str(x).upper() for x in f) for f in loaded.problem.state]
    tasks = [_atom(t) for t in cast(Iterable[Iterable[object]], loaded.problem.tasks)]
    mission = Mission(loaded.problem_name, str(ThesisMetric(metric).value))
    state, trigger, detected, detected_cpu = initial, None, None, 0.0
    candidates: list[list[Atom]] = [tasks]
    pending: list[list[dict[str, Any]]] | None = None  # the candidates as nodes of ``tree``
    tree: Tree | None = None  # the mission's decomposition, steps as (segment, step)
    succeeded: set[tuple[int, int]] = set()
    while True:
        found = first_plan(loaded, state, candidates, measured_table(table, mission.executed), settings, metric)
        if isinstance(found, str):
            return _end(mission, executor, False, f"no plan from the observed state: {found}")
        tasks, ev, plan = found
        latency: float | None = None if detected is None else time.perf_counter() - detected
        cpu: float | None = None if detected is None else time.process_time() - detected_cpu
        seg = len(mission.segments)
        mission.segments.append(Segment(executor.now(), tuple(tasks), tuple(state), plan,
                                        tuple((p.number, p.value(metric, settings.schedule)
                                               if metric != "steps" else float(p.n_steps)) for p in ev.plans),
                                        latency, trigger, ev, cpu))
        mission.log.append((executor.now(), f"plan {plan.number} chosen for {len(tasks)} task(s): "
                            + "; ".join(" ".join(s) for s in plan.steps)))
        known = Known(problem_at(loaded, state, tasks), plan.steps)
        monitor = Monitor([Prediction(" ".join((a.op,) + a.args), a.duration, a.std, a.known) for a in plan.actions],
                          time.perf_counter)
        run = execute(plan.steps, _preds(plan, settings), [a.duration for a in plan.actions], executor, monitor,
                      mission.log, known.compute)
        tree = _mission_tree(tree, pending[candidates.index(tasks)] if pending else None, known.compute().tree, seg)
        for m in run.measured:
            a = plan.actions[m.index]
            mission.executed.append(Executed(seg, m.index, " ".join((a.op,) + a.args), m.start, m.end, m.outcome,
                                             a.duration, a.std, m.message))
        dones = _dones(run)
        mission.decisions.extend(monitor.decisions)
        for dec in monitor.decisions:
            mission.log.append((dec.time, f"decision: {dec.choice} ({dec.cause} {dec.action}: {dec.reason})"))
        if run.fault is not None:  # the executor broke: what it measured is kept, the mission ends
            return _end(mission, executor, False, f"the executor failed: {run.fault.message}")
        if len({d.step for d in dones if d.outcome == "succeeded"}) == len(plan.steps):
            return _end(mission, executor, True, "")
        detected = time.perf_counter()  # the executor has reported the segment over: replanning starts
        detected_cpu = time.process_time()
        left = what_is_left(initial, tasks, known, dones, tree, succeeded, seg)
        state, succeeded, candidates, pending = left.state, left.succeeded, left.candidates, left.pending
        trigger = next((d for d in monitor.decisions if d.choice in ("replan", "cancel")), None)
        if len(mission.segments) > max_replans:
            return _end(mission, executor, False, f"gave up after {max_replans} replans")
        mission.log.append((executor.now(), "replanning from the observed state; what is left: "
                            + " | ".join(" ".join(" ".join(t) for t in c) or "nothing" for c in candidates)))


def _mission_tree(tree: list[dict[str, Any]] | None, replaced: list[dict[str, Any]] | None,
                  new: list[dict[str, Any]] | None, segment: int) -> list[dict[str, Any]] | None:
    """The mission's decomposition after segment ``segment`` was planned: the first plan's tree, or the
    tree so far with the replanned nodes ``replaced`` by the new plan's subtrees (a tree that does not line
    up starts the mission's tree again from the new plan)."""
    if new is None:
        return None
    if tree is not None and replaced is not None and graft(replaced, new, segment):
        return tree
    return [relabel(node, segment) for node in new]


def achieved(effects: Sequence[search.StepEffects], dones: Sequence[Done], state: Sequence[Atom]) -> set[int]:
    """The steps that failed or were cancelled whose effects the observed state shows anyway (a drive
    cancelled as it arrived): every atom it adds is there, every atom it deletes is gone."""
    facts = set(state)
    return {d.step for d in dones if d.outcome != "succeeded" and effects[d.step].adds
            and {_atom(a) for a in effects[d.step].adds} <= facts
            and not {_atom(a) for a in effects[d.step].dels} & facts}


def first_plan(loaded: Loaded, state: list[Atom], candidates: Sequence[list[Atom]], table: DurationTable,
                settings: Settings, metric: ThesisLike) -> tuple[list[Atom], Evaluation, PlanResult] | str:
    """The first remainder (finest first) that has a plan from ``state``, its evaluation and choice; or why
    none has."""
    why = "nothing is left to plan"
    for tasks in candidates:
        try:
            ev, plan = choose_from(problem_at(loaded, state, tasks), table, settings, metric)
            return tasks, ev, plan
        except PlanningError as e:
            why = e.message
    return why


def _preds(plan: PlanResult, settings: Settings) -> list[frozenset[int]]:
    n = len(plan.actions)
    if settings.schedule == "earliest":
        return [frozenset(plan.graph.preds(j)) for j in range(n)]
    return predecessors(plan.schedule, n)


def _end(mission: Mission, executor: StepExecutor, ok: bool, reason: str) -> Mission:
    mission.succeeded, mission.reason, mission.end = ok, reason, executor.now()
    mission.log.append((executor.now(), "mission succeeded" if ok else f"mission failed: {reason}"))
    return mission

