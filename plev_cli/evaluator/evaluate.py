"""The Plan Evaluator (thesis Algorithm 2): plans → durations → schedules → metrics → choice.

1. all plans from the interpreter; *distinct* plans (identical step sequences merged, the first
   occurrence kept in planner order, with the number of decompositions that produced it);
2. every action's expected duration from the duration table (TXX store or CSV);
3. per plan the dependency graph, the thesis's nested schedule and the earliest-start schedule;
4. the metrics ``steps`` (M1, SHOP2's choice), ``sequential`` (M2, eq. 5.1), ``parallel`` (M3, eq. 5.4);
5. per metric the plan with the smallest value, ties to the earlier plan in planner order.

Unknown actions: ``zero`` costs them 0 (the thesis's rule, so they get explored); ``skip`` compares only
plans whose actions all have durations.  Either way every plan with an unknown action is flagged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from types import MappingProxyType
from typing import Iterable, Iterator, Mapping, Sequence

from plev_cli.evaluator import durations as durations_mod
from plev_cli import paths
from plev_cli.errors import DataError, Loc, PlanningError
from plev_cli.evaluator.parallel import (Comparison, DependencyGraph, EarliestSchedule, ResourceModel, build_graph, check_structure,
                       compare,
                       deviation_algorithm3, deviation_sound, earliest_schedule, load_resources, nested_structure,
                       path_deviation, project, sequential_duration, structure_duration)
from plev_cli.evaluator.schedule import Node

METRICS = ("steps", "sequential", "parallel")
METRIC_NAMES = {"steps": "M1", "sequential": "M2", "parallel": "M3"}
UNKNOWN_POLICIES = ("zero", "skip")
SCHEDULE_MODES = ("nested", "earliest")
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
    index: int  # position among the distinct plans, in planner order (0-based)
    actions: tuple[Action, ...]
    decompositions: int  # how many of the planner's plans had exactly these steps
    graph: DependencyGraph
    schedule: Node  # the thesis's nested sequential/parallel lists
    sequential: float  # M2, eq. 5.1
    parallel_nested: float  # eq. 5.3 over ``schedule`` (the thesis's M3)
    earliest: EarliestSchedule  # critical path of the graph
    comparison: Comparison
    deviations: Deviations

    @property
    def steps(self) -> tuple[tuple, ...]:
        return tuple((a.op,) + a.args for a in self.actions)

    @property
    def n_steps(self) -> int:
        return len(self.actions)

    @property
    def known(self) -> bool:
        return all(a.known for a in self.actions)

    @property
    def unknown_actions(self) -> tuple[int, ...]:
        return tuple(i for i, a in enumerate(self.actions) if not a.known)

    def parallel(self, mode: str = "nested") -> float:
        return self.earliest.makespan if mode == "earliest" else self.parallel_nested

    def value(self, metric: str, mode: str = "nested") -> float:
        if metric == "steps":
            return float(self.n_steps)
        if metric == "sequential":
            return self.sequential
        return self.parallel(mode)


@dataclass(frozen=True, slots=True)
class Settings:
    unknown: str = "zero"  # zero | skip
    schedule: str = "nested"  # which schedule the parallel metric uses: nested (thesis) | earliest
    prune: tuple[str, ...] = ()  # branch and bound for these metrics (empty: every plan, exhaustively)

    def __post_init__(self):
        if self.unknown not in UNKNOWN_POLICIES:
            raise ValueError(f"unknown policy {self.unknown!r}")
        if self.schedule not in SCHEDULE_MODES:
            raise ValueError(f"schedule mode {self.schedule!r}")
        if not set(self.prune) <= set(METRICS):
            raise ValueError(f"prune metrics {self.prune!r}")

    def computed(self, metric: str) -> bool:
        """Whether the metric's choice is known: always when exhaustive, else only the pruned-for metrics."""
        return not self.prune or metric in self.prune


@dataclass(frozen=True, slots=True)
class Saving:
    """What a metric's choice saves against M1's choice (positive = faster than M1's plan)."""

    sequential: float
    parallel: float


@dataclass(frozen=True, slots=True)
class Evaluation:
    problem: str
    domain: str
    plans: tuple[PlanResult, ...]
    decompositions: int  # plans the planner returned before merging identical ones
    settings: Settings
    choices: Mapping[str, int | None]  # metric → index into plans (None: no plan eligible, or not computed)
    search: "Search | None" = None  # how the plans were found (None: plans given by the caller)
    durations: object = None  # the duration table used, estimates included (None: given by the caller)
    estimated: tuple = ()  # (op, args) of the actions whose durations were estimated, sorted

    def chosen(self, metric: str) -> PlanResult | None:
        i = self.choices[metric]
        return None if i is None else self.plans[i]

    def eligible(self, plan: PlanResult) -> bool:
        return plan.known or self.settings.unknown == "zero"

    def saving(self, metric: str) -> Saving | None:
        base, mine = self.chosen("steps"), self.chosen(metric)
        if base is None or mine is None:
            return None
        mode = self.settings.schedule
        return Saving(base.sequential - mine.sequential, base.parallel(mode) - mine.parallel(mode))

    def ranking(self) -> list[PlanResult]:
        """Plans sorted by parallel duration (the thesis's order), ties in planner order."""
        mode = self.settings.schedule
        return sorted(self.plans, key=lambda p: (_bucket(p.parallel(mode)), p.index))


def _bucket(x: float) -> float:
    return round(x, 9)


# --------------------------------------------------------------------------- distinct plans


@dataclass(frozen=True, slots=True)
class DistinctPlan:
    steps: tuple[tuple, ...]  # as the planner returned them (internal operators included)
    count: int


def is_internal(step: tuple) -> bool:
    """SHOP2 internal operators (``!!op``) are planner bookkeeping, not robot actions."""
    return str(step[0]).startswith("!!")


def visible(steps: Iterable[tuple]) -> tuple[tuple, ...]:
    return tuple(tuple(s) for s in steps if not is_internal(s))


class _Merger:
    """Distinct plans as they arrive: identical (visible) step sequences merged, first occurrence kept."""

    __slots__ = ("first", "kept", "counts")

    def __init__(self):
        self.first: dict[tuple, int] = {}
        self.kept: list[tuple[tuple, ...]] = []
        self.counts: list[int] = []

    def add(self, steps: Sequence[tuple]) -> tuple[tuple, ...] | None:
        """The plan's steps when it is new, None when it repeats an earlier plan (counted)."""
        steps = tuple(tuple(s) for s in steps)
        key = visible(steps)
        if key in self.first:
            self.counts[self.first[key]] += 1
            return None
        self.first[key] = len(self.kept)
        self.kept.append(steps)
        self.counts.append(1)
        return steps


def distinct_plans(plans: Iterable[Sequence[tuple]]) -> list[DistinctPlan]:
    """Merge plans with identical (visible) step sequences; first occurrence, planner order."""
    merger = _Merger()
    for steps in plans:
        merger.add(steps)
    return [DistinctPlan(s, c) for s, c in zip(merger.kept, merger.counts)]


# --------------------------------------------------------------------------- one plan


def cost_actions(steps: Sequence[tuple], table) -> tuple[Action, ...]:
    out = []
    for step in steps:
        op, args = str(step[0]).upper(), tuple(str(a).upper() for a in step[1:])
        est = table.get(op, args)
        out.append(Action(op, args, float(est.mean), est.std, est.known, est.source))
    return tuple(out)


def evaluate_plan(index: int, plan: DistinctPlan, effects: Sequence, table, model: ResourceModel) -> PlanResult:
    """Durations, graph, both schedules and deviations of one plan."""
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
                      structure_duration(schedule, d), earliest, compare(schedule, earliest, d), devs)


# --------------------------------------------------------------------------- choice


def choose(plans: Sequence[PlanResult], metric: str, settings: Settings) -> int | None:
    """The plan with the smallest metric value; ties (within TIE) to the earlier plan in planner order.
    None when no plan is eligible, or when the search was pruned for other metrics only."""
    pool = [p for p in plans if p.known or settings.unknown == "zero"]
    if not pool or not settings.computed(metric):
        return None
    values = [p.value(metric, settings.schedule) for p in pool]
    best = min(values)
    limit = best + TIE * max(1.0, abs(best))
    return min(p.index for p, v in zip(pool, values) if v <= limit)


def evaluate_plans(problem: str, domain: str, plans: Sequence[DistinctPlan], effects_of, table,
                   model: ResourceModel, settings: Settings = Settings(), decompositions: int | None = None
                   ) -> Evaluation:
    """Algorithm 2 over distinct plans; ``effects_of(steps)`` replays a plan into its StepEffects."""
    results = tuple(evaluate_plan(i, p, effects_of(p.steps), table, model) for i, p in enumerate(plans))
    total = decompositions if decompositions is not None else sum(p.count for p in plans)
    return Evaluation(problem, domain, results, total, settings, _choices(results, settings))


def _choices(results: Sequence[PlanResult], settings: Settings) -> Mapping[str, int | None]:
    return MappingProxyType({m: choose(results, m, settings) for m in METRICS})


# --------------------------------------------------------------------------- branch and bound

SLACK = 1e-12  # the parallel bound is lowered by this relative amount (see Partial)


@dataclass(frozen=True, slots=True)
class Partial:
    """A partial plan's accumulator (the interpreter's ``extend``/``acc0``): what every completion of it
    has at least.  Everything only grows as steps are added, because durations are ≥ 0.

    Lower bounds, for every completion of the partial plan:

    - M1 (steps): the non-internal steps so far;
    - M2 (sequential): the sum of their durations;
    - M3 (parallel): the largest *resource load* — per resource, the summed durations of the steps that
      hold it — or the longest single duration, if larger.  Why it never exceeds the parallel duration of
      a completion, under either schedule mode: two steps holding the same resource are ordered in the
      dependency graph (the resource rule orders each user after the previous one; resources are
      exclusive and a base motion holds them all), and projecting internal operators away keeps
      orderings.  So the steps holding a resource form a chain of the graph, and in the earliest-start
      schedule each starts after the previous one has finished: its makespan is at least the chain's
      summed durations.  The nested schedule respects every edge of the graph (``check_structure``), so
      it is a feasible schedule too and can only be longer.  Steps added later only add to the loads, and
      the edges among the earlier steps do not change (they depend on the earlier steps alone).

    Floats: M1 is an integer.  M2 is ``math.fsum`` of the same durations in the same order as the
    evaluator's (eq. 5.1), and a correctly rounded sum of a prefix of non-negative terms is never larger
    than that of the whole, so the bound is exact and equal for a complete plan (ties are pruned).  M3's
    loads are running sums and the evaluator's schedules fsum/max/critical-path sums: each is within
    n·2⁻⁵³ (relative) of the exact value for n steps, so the bound is lowered by SLACK, which covers plans
    of up to 4000 steps; ties within that rounding are then not pruned (kept, never wrongly cut).
    """

    durations: tuple[float, ...] = ()  # of the non-internal steps, in plan order
    loads: tuple[float, ...] = ()  # per resource of the model, in its order
    longest: float = 0.0

    @property
    def steps(self) -> int:
        return len(self.durations)

    def add(self, duration: float, held: frozenset[int]) -> "Partial":
        loads = tuple(x + duration if k in held else x for k, x in enumerate(self.loads))
        return Partial(self.durations + (duration,), loads, max(self.longest, duration))

    def bound(self, metric: str) -> float:
        if metric == "steps":
            return float(len(self.durations))
        if metric == "sequential":
            return sequential_duration(self.durations)
        return max(max(self.loads, default=0.0), self.longest) * (1 - SLACK)


class Incumbent:
    """Per pruned metric the best value of an eligible plan found so far (None: none yet).

    Mutable on purpose — the bound tightens between the plans the planner yields; one per evaluation.
    A partial plan is pruned when for every pruned metric its lower bound is ≥ the best value: ties go to
    the earlier plan in planner order, and every completion of the partial plan comes later than the plan
    that set the best value.  A plan that is not eligible (``--unknown skip`` and an unknown action) never
    sets a best value."""

    __slots__ = ("best", "mode", "unknown")

    def __init__(self, settings: Settings):
        self.best: dict[str, float | None] = dict.fromkeys(settings.prune)
        self.mode = settings.schedule
        self.unknown = settings.unknown

    def offer(self, plan: PlanResult) -> None:
        if not (plan.known or self.unknown == "zero"):
            return
        for m, b in self.best.items():
            v = plan.value(m, self.mode)
            if b is None or v < b:
                self.best[m] = v

    def beaten(self, partial: Partial) -> bool:
        return all(b is not None and partial.bound(m) >= b for m, b in self.best.items())


def bound_extender(lookup, model: ResourceModel, incumbent: Incumbent):
    """The interpreter's ``extend(acc, step)``: the child's Partial, or None to prune.  Internal operators
    add nothing; under ``--unknown skip`` a step without a duration prunes at once (no completion is
    eligible)."""
    index = {r: k for k, r in enumerate(model.resources)}
    costs: dict[tuple, tuple[float, frozenset[int]] | None] = {}  # per ground step, for this run only

    def cost(step: tuple):
        est = lookup.get(str(step[0]).upper(), tuple(str(a).upper() for a in step[1:]))
        if not est.known and incumbent.unknown == "skip":
            return None
        return float(est.mean), frozenset(index[r] for r in model.holds(step) if r in index)

    def extend(acc: Partial, step: tuple) -> Partial | None:
        if is_internal(step):
            return acc
        if step not in costs:
            costs[step] = cost(step)
        c = costs[step]
        if c is None:
            return None
        child = acc.add(*c)
        return None if incumbent.beaten(child) else child
    return extend


# --------------------------------------------------------------------------- the whole pipeline


@dataclass(frozen=True, slots=True)
class Sources:
    """Where the inputs come from (None = the shipped default)."""

    problem: str | None = None
    domain: str | None = None
    durations: str | None = None
    store: str | None = None
    resources: str | None = None


@dataclass(frozen=True, slots=True)
class Search:
    """How the plans were found."""

    plans: int  # plans the planner returned (before merging identical ones)
    pruned: int  # partial plans the bound cut (interpreter stats ``pruned``)
    expansions: int  # search nodes the planner expanded
    prune: tuple[str, ...]  # metrics the bound was kept for (empty: exhaustive)

    def to_json(self) -> dict:
        return {"plans": self.plans, "pruned": self.pruned, "expansions": self.expansions,
                "prune": list(self.prune)}


@dataclass(frozen=True, slots=True)
class Loaded:
    """A domain and a problem, read and compiled."""

    domain_path: Path
    problem_path: Path
    domain: object  # model.Domain
    problem: object  # model.Problem
    program: object  # compiler.Program

    @property
    def problem_name(self) -> str:
        return _name(self.problem, self.problem_path)

    @property
    def domain_name(self) -> str:
        return _name(self.domain, self.domain_path)

    def effects(self, steps) -> list:
        from plev_cli.shop2 import search as interpreter
        return interpreter.step_effects(self.program, self.problem, steps)


def load_problem(sources: Sources) -> Loaded:
    """Read the domain and problem files (names resolved as in ``--problem door``)."""
    from plev_cli.shop2 import loader as planner  # the lead's module; imported here so the rest works without it

    domain_path = Path(sources.domain) if sources.domain else paths.DEFAULT_DOMAIN
    problem_path = paths.resolve_problem(sources.problem or paths.DEFAULT_PROBLEM)
    for what, p in (("domain", domain_path), ("problem", problem_path)):
        if not Path(p).is_file():
            hint = f"; known problems: {', '.join(paths.available_problems())}" if what == "problem" else ""
            raise DataError(f"no such {what} file{hint}", Loc(str(p)))
    domain, problem = planner.load(domain_path, problem_path)
    return Loaded(domain_path, problem_path, domain, problem, planner.compile_program(domain))


@dataclass(frozen=True, slots=True)
class Planned:
    """A problem's plans, found once and exhaustively, to be costed again with other durations."""

    loaded: Loaded
    raw: tuple[tuple[tuple, ...], ...]  # the planner's plans in its order
    effects: Mapping[tuple, Sequence]  # steps of each distinct plan → its StepEffects
    search: Search


def plan_problem(sources: Sources) -> Planned:
    from plev_cli.shop2 import search as interpreter

    loaded = load_problem(sources)
    stats = interpreter.SearchStats()
    found: dict = {}
    raw = tuple(_plans(loaded, stats, effects=found))
    merger = _Merger()
    effects_of = _effects_from(found, loaded)
    effects = {steps: effects_of(steps) for steps in map(merger.add, raw) if steps is not None}
    return Planned(loaded, raw, MappingProxyType(effects), _search(stats, ()))


def _plans(loaded: Loaded, stats, extend=None, acc0=None, effects: dict | None = None
           ) -> Iterator[tuple[tuple, ...]]:
    """The planner's plans (step tuples) in its order, lazily: a bound may tighten between them.
    With ``effects`` (a dict), each plan's StepEffects, computed by the search as it applied the
    steps, are left there under its steps for ``effects_of`` to take (no replay)."""
    from plev_cli.shop2 import search as interpreter

    options = interpreter.SearchOptions(which="all", stats=stats, extend=extend, acc0=acc0, effects=effects is not None)
    for plan in interpreter.find_plans(loaded.program, loaded.problem, options):
        if effects is not None:
            effects.setdefault(plan.steps, plan.effects)
        yield plan.steps


def _effects_from(found: dict, loaded: Loaded):
    def effects_of(steps):
        eff = found.pop(steps, None)
        return eff if eff is not None else loaded.effects(steps)
    return effects_of


def _search(stats, prune: tuple[str, ...]) -> Search:
    return Search(stats.plans, stats.pruned, stats.expansions, prune)


def evaluate_problem(sources: Sources, settings: Settings = Settings(), *, table=None, world=None,
                     planned: Planned | None = None) -> Evaluation:
    """Plan, cost, parallelize and choose, for a problem name or path — the pipeline every command uses.

    ``table``: a prepared duration table (default: ``sources.durations`` / ``sources.store``);
    ``world``: an ``estimate.Geometry``; unknown drives get durations estimated from it
    (``--estimate-unknown``); ``planned``: plans ``plan_problem`` found earlier (no planning again);
    ``settings.prune``: branch and bound for those metrics (class Partial): every plan is evaluated as
    the planner yields it and tightens the bound for the rest of the search.  The choices for the pruned
    metrics equal the exhaustive ones; plans that cannot win them are not listed."""
    from plev_cli.evaluator import estimate as est_mod
    from plev_cli.shop2 import search as interpreter

    base = table if table is not None else durations_mod.load_table(sources.durations, sources.store)
    lookup = est_mod.Estimator.build(base, world) if world is not None else base
    model = load_resources(sources.resources)
    if planned is not None:
        if settings.prune:
            raise ValueError("plans found earlier cannot be pruned")
        loaded, search, incumbent = planned.loaded, planned.search, None
        plans, effects_of = iter(planned.raw), planned.effects.__getitem__
    else:
        loaded = load_problem(sources)
        stats = interpreter.SearchStats()
        incumbent = Incumbent(settings) if settings.prune else None
        extend = bound_extender(lookup, model, incumbent) if incumbent is not None else None
        acc0 = Partial(loads=(0.0,) * len(model.resources))
        found: dict = {}
        plans, effects_of = _plans(loaded, stats, extend, acc0, found), _effects_from(found, loaded)
    results, decompositions = _evaluate_stream(plans, effects_of, lookup, model, incumbent)
    if planned is None:
        search = _search(stats, settings.prune)
    if not results and not search.pruned:  # (pruned away, under skip: no plan is eligible, best is None)
        raise PlanningError("the planner found no plan for this problem", Loc(str(loaded.problem_path)))
    estimated = tuple(sorted({(a.op, a.args) for p in results for a in p.actions if a.source == "estimated"}))
    used = base.overlay(durations_mod.DurationTable({k: lookup.get(*k) for k in estimated})) if estimated else base
    return Evaluation(loaded.problem_name, loaded.domain_name, results, decompositions, settings,
                      _choices(results, settings), search, used, estimated)


def _evaluate_stream(plans: Iterable[Sequence[tuple]], effects_of, table, model: ResourceModel,
                     incumbent: Incumbent | None) -> tuple[tuple[PlanResult, ...], int]:
    """Evaluate each distinct plan as it arrives (so a bound can tighten before the next one)."""
    merger = _Merger()
    results: list[PlanResult] = []
    for steps in plans:
        new = merger.add(steps)
        if new is None:
            continue
        result = evaluate_plan(len(results), DistinctPlan(new, 1), effects_of(new), table, model)
        results.append(result)
        if incumbent is not None:
            incumbent.offer(result)
    return (tuple(replace(r, decompositions=c) for r, c in zip(results, merger.counts)), sum(merger.counts))


def _name(obj, path: Path) -> str:
    name = getattr(obj, "name", None)
    return str(name).lower() if name else Path(path).stem
