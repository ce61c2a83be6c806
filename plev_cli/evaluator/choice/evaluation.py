"""The Plan Evaluator (thesis Algorithm 2): plans → durations → schedules → metrics → choice.

1. all plans from the interpreter; *distinct* plans (identical step sequences merged, the first
   occurrence kept in planner order, with the number of decompositions that produced it);
2. every action's expected duration from the duration table (TXX store or CSV);
3. per plan the dependency graph, the thesis's nested schedule and the earliest-start schedule;
4. the metrics ``steps`` (M1, SHOP2's choice: ``n_steps``), ``sequential`` (M2, eq. 5.1), ``parallel`` (M3,
   eq. 5.4);
5. per metric the plan with the smallest value, ties to the earlier plan in planner order.

A plan's *number* is its position in the planner's order of distinct plans, from 1 (the identity every
output shows); ``PlanResult.index`` is only its position in ``Evaluation.plans``, which ``choices`` use.
An exhaustive evaluation lists every plan, so there ``number == index + 1``; an optimised one
(``optimise.py``) lists only the chosen plans, with the numbers they have in the exhaustive order.

The pipeline (problem → plans → this module) is ``pipeline.py``; the searches that avoid
enumerating every plan are ``optimise.py``.

Unknown actions: ``zero`` costs them 0 (the thesis's rule, so they get explored); ``skip`` compares only
plans whose actions all have durations.  Either way every plan with an unknown action is flagged.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Literal

from plev_cli.evaluator.choice.metrics import (
    METRICS,
    SCHEDULE_MODES,
    UNKNOWN_POLICIES,
    ScheduleMode,
    ThesisLike,
    ThesisMetric,
    UnknownPolicy,
)
from plev_cli.evaluator.durations.table import DurationTable, Lookup
from plev_cli.evaluator.parallel.graph import Effects
from plev_cli.evaluator.parallel.parallelize import (
    Comparison,
    DependencyGraph,
    EarliestSchedule,
    ResourceModel,
    build_graph,
    check_structure,
    compare,
    deviation_algorithm3,
    deviation_sound,
    earliest_schedule,
    nested_structure,
    path_deviation,
    project,
    sequential_duration,
    structure_duration,
)
from plev_cli.evaluator.parallel.schedule import Node

Step = tuple[object, ...]  # a plan step as the planner returns it: (operator, argument, ...)
SearchMethod = Literal["exhaustive", "optimise", "branch-and-bound"]
LARGE_SPACE = 10_000  # decompositions above which evaluate_problem optimises instead of enumerating
TIE = 1e-9  # relative tolerance under which two durations count as equal (float sums in another order)


@dataclass(frozen=True, slots=True)
class Action:
    """One plan step with its expected duration."""

    op: str
    args: tuple[str, ...]
    duration: float
    std: float | None
    known: bool
    source: str

    @property
    def std0(self) -> float:
        return self.std if self.std is not None else 0.0


@dataclass(frozen=True, slots=True)
class Deviations:
    """Standard deviations of a plan's durations: Algorithm 3 as printed, and the sound rule."""

    sequential_alg3: float  # sum of std
    sequential_sound: float  # sqrt of the sum of variances
    parallel_alg3: float  # sum along sequences, max of std in a parallel block
    parallel_sound: float  # variances add; a parallel block takes its longest-mean member
    earliest_sound: float  # variances along the critical path


@dataclass(frozen=True, slots=True)
class PlanResult:
    index: int  # position in Evaluation.plans (0-based); what Evaluation.choices hold
    actions: tuple[Action, ...]
    decompositions: int  # how many of the planner's plans had exactly these steps
    graph: DependencyGraph
    schedule: Node  # the thesis's nested sequential/parallel lists
    sequential: float  # M2, eq. 5.1
    parallel: float  # M3: eq. 5.3 over ``schedule``, the thesis's nested schedule (``parallel_in`` for a mode)
    earliest: EarliestSchedule  # critical path of the graph
    comparison: Comparison
    deviations: Deviations
    number: int | None = None  # position in the planner's order of distinct plans, from 1 (None: unknown)

    @property
    def steps(self) -> tuple[tuple[str, ...], ...]:
        """The plan's actions as (operator, argument, ...) in upper case (internal operators dropped)."""
        return tuple((a.op,) + a.args for a in self.actions)

    @property
    def n_steps(self) -> int:
        """How many actions the plan has (``len(steps)``; M1's value)."""
        return len(self.actions)

    @property
    def parallel_earliest(self) -> float:
        """The earliest-start schedule's makespan (the graph's critical path)."""
        return self.earliest.makespan

    @property
    def known(self) -> bool:
        return all(a.known for a in self.actions)

    @property
    def unknown_actions(self) -> tuple[int, ...]:
        return tuple(i for i, a in enumerate(self.actions) if not a.known)

    def parallel_in(self, mode: ScheduleMode) -> float:
        """The parallel duration under a schedule mode: ``parallel`` (nested) or ``parallel_earliest``."""
        return self.parallel_earliest if mode == "earliest" else self.parallel

    def value(self, metric: ThesisLike, mode: ScheduleMode = "nested") -> float:
        if metric == "steps":
            return float(self.n_steps)
        if metric == "sequential":
            return self.sequential
        return self.parallel_in(mode)


@dataclass(frozen=True, slots=True)
class Settings:
    """How the evaluator costs and chooses (the types say the words; a caller's text is checked too)."""

    unknown: UnknownPolicy = "zero"
    schedule: ScheduleMode = "nested"  # which schedule the parallel metric uses: nested (thesis) | earliest
    prune: tuple[ThesisLike, ...] = ()  # optimise these metrics exactly (empty: every plan); held as members
    large: int | None = LARGE_SPACE  # more decompositions than this: optimise every metric (None: never)
    plan_limit: int | None = None  # evaluate at most this many of the planner's plans (None: every one)

    def __post_init__(self) -> None:
        if self.unknown not in UNKNOWN_POLICIES:
            raise ValueError(f"unknown policy {self.unknown!r}")
        if self.schedule not in SCHEDULE_MODES:
            raise ValueError(f"schedule mode {self.schedule!r}")
        if not set(self.prune) <= set(METRICS):
            raise ValueError(f"prune metrics {self.prune!r}")
        object.__setattr__(self, "prune", tuple(map(ThesisMetric, self.prune)))  # "parallel" → the member

    @property
    def pruned(self) -> tuple[ThesisMetric, ...]:
        """``prune`` as ThesisMetric members."""
        return tuple(map(ThesisMetric, self.prune))

    def computed(self, metric: ThesisLike) -> bool:
        """Whether the metric's choice is known: always when exhaustive, else only the pruned-for metrics."""
        return not self.prune or metric in self.prune


@dataclass(frozen=True, slots=True)
class Saving:
    """What a metric's choice saves against M1's choice (positive = faster than M1's plan)."""

    sequential: float
    parallel: float  # under the evaluation's schedule mode (PlanResult.parallel_in(settings.schedule))


@dataclass(frozen=True, slots=True)
class Search:
    """How the plans were found: by enumeration, or by an optimiser (``optimise.py``)."""

    plans: int  # plans the planner returned (before merging identical ones); optimised: leaves reached
    pruned: int  # partial plans a bound cut
    expansions: int  # search nodes the planner expanded
    prune: tuple[ThesisMetric, ...]  # metrics the search optimised (empty: exhaustive)
    method: SearchMethod = "exhaustive"  # branch-and-bound: the fallback, numbers unknown
    merged: int = 0  # search nodes merged into an equivalent one (optimise)
    automatic: bool = False  # the optimiser ran because the plan space is large, not because of --prune
    distinct: int | None = None  # distinct plans in the space (optimise; None: not counted)

    def to_json(self) -> dict[str, object]:
        return {"plans": self.plans, "pruned": self.pruned, "expansions": self.expansions,
                "prune": list(self.prune), "method": self.method, "merged": self.merged,
                "automatic": self.automatic, "distinct": self.distinct}


@dataclass(frozen=True, slots=True)
class Evaluation:
    problem: str
    domain: str
    plans: tuple[PlanResult, ...]
    decompositions: int  # plans the planner returned before merging identical ones
    settings: Settings
    choices: Mapping[ThesisMetric, int | None]  # metric → index into plans (None: no plan eligible, or not computed)
    search: Search | None = None  # how the plans were found (None: plans given by the caller)
    durations: DurationTable | None = None  # the table used, estimates included (None: given by the caller)
    estimated: tuple[tuple[str, tuple[str, ...]], ...] = ()  # (op, args) whose durations were estimated, sorted

    def chosen(self, metric: ThesisLike) -> PlanResult | None:
        i = self.choices[ThesisMetric(metric)]
        return None if i is None else self.plans[i]

    def eligible(self, plan: PlanResult) -> bool:
        return plan.known or self.settings.unknown == "zero"

    def saving(self, metric: ThesisLike) -> Saving | None:
        """What the metric's choice saves against M1's (None when either is missing)."""
        return self.saving_of(self.chosen(metric))

    def saving_of(self, plan: PlanResult | None) -> Saving | None:
        """What ``plan`` (any metric's choice) saves against M1's choice (None when either is missing)."""
        base = self.chosen(ThesisMetric.STEPS)
        if base is None or plan is None:
            return None
        mode = self.settings.schedule
        return Saving(base.sequential - plan.sequential, base.parallel_in(mode) - plan.parallel_in(mode))

    def ranking(self) -> list[PlanResult]:
        """Plans sorted by parallel duration (the thesis's order), ties in planner order."""
        mode = self.settings.schedule
        return sorted(self.plans, key=lambda p: (_bucket(p.parallel_in(mode)), p.index))

    def by_number(self, number: int) -> PlanResult | None:
        """The listed plan with this number (None: not listed, e.g. cut by an optimised search)."""
        return next((p for p in self.plans if p.number == number), None)


def _bucket(x: float) -> float:
    return round(x, 9)


# --------------------------------------------------------------------------- distinct plans


@dataclass(frozen=True, slots=True)
class DistinctPlan:
    steps: tuple[Step, ...]  # as the planner returned them (internal operators included)
    count: int


def is_internal(step: Step) -> bool:
    """SHOP2 internal operators (``!!op``) are planner bookkeeping, not robot actions."""
    return str(step[0]).startswith("!!")


def visible(steps: Iterable[Step]) -> tuple[Step, ...]:
    return tuple(tuple(s) for s in steps if not is_internal(s))


class Merger:
    """Distinct plans as they arrive: identical (visible) step sequences merged, first occurrence kept."""

    __slots__ = ("first", "kept", "counts")

    def __init__(self) -> None:
        self.first: dict[tuple[Step, ...], int] = {}
        self.kept: list[tuple[Step, ...]] = []
        self.counts: list[int] = []

    def add(self, plan: Sequence[Step]) -> tuple[Step, ...] | None:
        """The plan's steps when it is new, None when it repeats an earlier plan (counted)."""
        steps = tuple(tuple(s) for s in plan)
        key = visible(steps)
        if key in self.first:
            self.counts[self.first[key]] += 1
            return None
        self.first[key] = len(self.kept)
        self.kept.append(steps)
        self.counts.append(1)
        return steps


def distinct_plans(plans: Iterable[Sequence[Step]]) -> list[DistinctPlan]:
    """Merge plans with identical (visible) step sequences; first occurrence, planner order."""
    merger = Merger()
    for steps in plans:
        merger.add(steps)
    return [DistinctPlan(s, c) for s, c in zip(merger.kept, merger.counts)]


# --------------------------------------------------------------------------- one plan


def cost_actions(steps: Sequence[Step], table: Lookup) -> tuple[Action, ...]:
    """Each step's expected duration from ``table`` (anything with ``get(op, args)``: a DurationTable or an
    estimator over one)."""
    out = []
    for step in steps:
        op, args = str(step[0]).upper(), tuple(str(a).upper() for a in step[1:])
        est = table.get(op, args)
        out.append(Action(op, args, float(est.mean), est.std, est.known, est.source))
    return tuple(out)


def evaluate_plan(index: int, plan: DistinctPlan, effects: Sequence[Effects], table: Lookup, model: ResourceModel
                  ) -> PlanResult:
    """Durations, graph, both schedules and deviations of one plan, numbered ``index + 1`` (its number when
    ``index`` is its position among every distinct plan; an optimised search replaces it)."""
    graph = build_graph(plan.steps, effects, model)
    keep = [i for i, s in enumerate(plan.steps) if not is_internal(s)]
    if len(keep) != len(plan.steps):
        graph = project(graph, keep)
    actions = cost_actions([plan.steps[i] for i in keep], table)
    d = [a.duration for a in actions]
    sd = [a.std0 for a in actions]
    schedule = nested_structure(graph)
    check_structure(schedule, graph)
    earliest = earliest_schedule(graph, d)
    devs = Deviations(math.fsum(sd), math.sqrt(math.fsum(s * s for s in sd)),
                      deviation_algorithm3(schedule, sd), deviation_sound(schedule, d, sd),
                      path_deviation(earliest.critical_path, sd))
    return PlanResult(index, actions, plan.count, graph, schedule, sequential_duration(d),
                      structure_duration(schedule, d), earliest, compare(schedule, earliest, d), devs,
                      index + 1)


# --------------------------------------------------------------------------- choice


def choose(plans: Sequence[PlanResult], metric: ThesisLike, settings: Settings) -> int | None:
    """The plan with the smallest metric value; ties (within TIE) to the earlier plan in planner order.
    None when no plan is eligible, or when the search was pruned for other metrics only."""
    pool = [p for p in plans if p.known or settings.unknown == "zero"]
    if not pool or not settings.computed(metric):
        return None
    values = [p.value(metric, settings.schedule) for p in pool]
    limit = tie_limit(min(values))
    return min(p.index for p, v in zip(pool, values) if v <= limit)


def tie_limit(best: float) -> float:
    """The largest value that still ties with ``best`` (what ``choose`` accepts)."""
    return best + TIE * max(1.0, abs(best))


def evaluate_plans(problem: str, domain: str, plans: Sequence[DistinctPlan],
                   effects_of: Callable[[tuple[Step, ...]], Sequence[Effects]], table: Lookup,
                   model: ResourceModel, settings: Settings = Settings(), decompositions: int | None = None
                   ) -> Evaluation:
    """Algorithm 2 over distinct plans; ``effects_of(steps)`` replays a plan into its StepEffects."""
    results = tuple(evaluate_plan(i, p, effects_of(p.steps), table, model) for i, p in enumerate(plans))
    total = decompositions if decompositions is not None else sum(p.count for p in plans)
    return Evaluation(problem, domain, results, total, settings, choices(results, settings))


def choices(results: Sequence[PlanResult], settings: Settings) -> Mapping[ThesisMetric, int | None]:
    """Every metric's choice among ``results`` (see ``choose``)."""
    return MappingProxyType({m: choose(results, m, settings) for m in METRICS})
