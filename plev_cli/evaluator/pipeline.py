"""The pipeline every command uses: a problem → its plans → their evaluation (thesis Algorithm 2).

``load_problem`` reads and compiles a domain and a problem; ``plan_problem`` finds every plan once (to be
costed again with other durations); ``prepare`` makes a problem ready to be evaluated again and again (the
closed loop: every plan found once, or, where evaluating optimises, the search graph kept);
``evaluate_problem`` plans, costs, parallelizes and chooses.  The planner searches once per call: its
search graph (``shop2.space.explore``) is what the plans come from —

- exhaustively (the default for a plan space of at most ``Settings.large`` decompositions): every plan
  read off the graph in the planner's order, each evaluated as it arrives (``evaluation.py``);
- optimised (``Settings.prune``, or automatically above ``Settings.large``): the exact optimiser of
  ``optimise.py`` over the graph — the same choices, the chosen plans listed with the numbers they have
  in the exhaustive order, without enumerating the plans.

Where the graph cannot be built (too large, a loop the planner cuts, internal operators), or the
optimiser is not wanted at all (``Settings.large`` None without ``prune``), the planner's ``find_plans``
enumerates instead (``_plans``, the one call of it here), with ``--prune``'s branch and bound.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from itertools import islice
from pathlib import Path
from types import MappingProxyType

from plev_cli import paths
from plev_cli.errors import DataError, Loc, PlanningError
from plev_cli.evaluator.choice.evaluation import (
    DistinctPlan,
    Evaluation,
    Merger,
    PlanResult,
    Search,
    SearchMethod,
    Settings,
    choices,
    evaluate_plan,
)
from plev_cli.evaluator.choice.metrics import METRICS, ThesisMetric
from plev_cli.evaluator.choice.optimise import Incumbent, Partial, bound_extender, optimise
from plev_cli.evaluator.domain_lookup import did_you_mean, domain_for
from plev_cli.evaluator.durations import estimate as est_mod
from plev_cli.evaluator.durations import sources as durations_mod
from plev_cli.evaluator.durations.estimate import Geometry
from plev_cli.evaluator.durations.table import Lookup
from plev_cli.evaluator.parallel.parallelize import ResourceModel, load_resources
from plev_cli.shop2 import loader, search
from plev_cli.shop2.compiler import Program
from plev_cli.shop2.model import Domain, Problem, load_source
from plev_cli.shop2.plans import Step
from plev_cli.shop2.space import SpaceError, SpaceGraph, explore

Steps = tuple[Step, ...]                       # a plan's steps
PlanEffects = Sequence[search.StepEffects]     # a plan's StepEffects, step by step


@dataclass(frozen=True, slots=True)
class Sources:
    """Where the inputs come from (None = the shipped default)."""

    problem: str | None = None
    domain: str | None = None
    durations: str | None = None
    store: str | None = None
    resources: str | None = None


@dataclass(frozen=True, slots=True)
class Loaded:
    """A domain and a problem, read and compiled."""

    domain_path: Path
    problem_path: Path
    domain: Domain
    problem: Problem
    program: Program

    @property
    def problem_name(self) -> str:
        return _name(self.problem, self.problem_path)

    @property
    def domain_name(self) -> str:
        return _name(self.domain, self.domain_path)

    def effects(self, steps: Sequence[Step]) -> list[search.StepEffects]:
        """Replay ``steps`` from the initial state: each step's StepEffects."""
        return search.step_effects(self.program, self.problem, list(steps))


def load_problem(sources: Sources) -> Loaded:
    """Read the domain and problem files (names resolved as in ``--problem door``)."""
    if sources.domain and not Path(sources.domain).is_file():
        raise DataError(f"no such domain file {sources.domain}{did_you_mean(sources.domain, paths.DOMAINS)}",
                        Loc("--domain"))
    if sources.problem is None and sources.domain:  # a domain of its own: its own problem, or say which
        if not load_source(sources.domain).problems:
            raise DataError(f"--domain {sources.domain} without --problem: the default problem "
                            f"({paths.DEFAULT_PROBLEM}) is for race_restaurant; give --problem", Loc("--problem"))
        problem_path = Path(sources.domain)
    else:
        problem_path = paths.resolve_problem(sources.problem or paths.DEFAULT_PROBLEM)
    if not problem_path.is_file():
        raise DataError(f"no such problem or file {sources.problem}{did_you_mean(str(sources.problem), paths.PROBLEMS)}"
                        f" (plev problems lists the shipped ones)", Loc("--problem"))
    domain_path = Path(sources.domain) if sources.domain else domain_for(problem_path)
    domain, problem = loader.load(domain_path, problem_path)
    return Loaded(domain_path, problem_path, domain, problem, loader.compile_program(domain))


@dataclass(frozen=True, slots=True)
class Planned:
    """A problem's plans, found once and exhaustively, to be costed again with other durations."""

    loaded: Loaded
    raw: tuple[Steps, ...]  # the planner's plans in its order
    effects: Mapping[Steps, PlanEffects]  # steps of each distinct plan → its StepEffects
    search: Search


@dataclass(frozen=True, slots=True)
class Explored:
    """A problem's search graph, explored once: its plans read off (a small space), or optimised, again
    with other durations (what ``evaluate_problem`` optimises: a space above ``Settings.large``, or
    ``Settings.prune``)."""

    loaded: Loaded
    space: SpaceGraph
    decompositions: int  # root-to-leaf paths: the plans an exhaustive search would return
    distinct: int | None  # distinct plans when optimised (None: not counted, or too many sets of nodes)


def plan_problem(sources: Sources) -> Planned:
    """Every plan of the problem, in the planner's order, with its StepEffects (no durations yet)."""
    return _plan_loaded(load_problem(sources))


def prepare(sources: Sources, settings: Settings = Settings()) -> Planned | Explored:
    """The problem ready to be evaluated again with other durations, by the rule ``evaluate_problem``
    follows: the search graph kept when it would be optimised (a space of more than ``settings.large``
    decompositions, or ``settings.prune``), else every plan read off it once.  A domain the graph cannot
    hold is enumerated (without ``--prune``'s branch and bound: the choices are the same)."""
    return prepare_loaded(load_problem(sources), settings)


def prepare_loaded(loaded: Loaded, settings: Settings = Settings()) -> Planned | Explored:
    """``prepare`` for a problem already read (say, one whose state and tasks a replan replaced)."""
    explored = _explore(loaded, settings)
    if explored is None:
        return _plan_loaded(loaded)
    if _optimises(explored.decompositions, settings):
        return explored
    return _planned_from(explored)


def _planned_from(explored: Explored) -> Planned:
    """Every plan of an explored graph, in the planner's order, with its StepEffects."""
    found: dict[Steps, PlanEffects] = {}
    raw = tuple(_graph_plans(explored.space, found))
    merger = Merger()
    effects = {steps: found[steps] for steps in map(merger.add, raw) if steps is not None}
    return Planned(explored.loaded, raw, MappingProxyType(effects), _graph_search(explored))


def _graph_plans(space: SpaceGraph, effects: dict[Steps, PlanEffects]) -> Iterator[Steps]:
    """The plans read off the search graph, in the planner's order (what ``_plans`` yields), each
    plan's StepEffects left in ``effects`` under its steps."""
    for plan in space.plans():
        effects.setdefault(plan.steps, plan.effects)
        yield plan.steps


def _graph_search(explored: Explored) -> Search:
    """How the plans read off a graph were found: every decomposition, the graph's expansions."""
    return Search(explored.decompositions, 0, explored.space.expanded, ())


def _plan_loaded(loaded: Loaded) -> Planned:
    stats = search.SearchStats()
    found: dict[Steps, PlanEffects] = {}
    raw = tuple(_plans(loaded, stats, effects=found))
    merger = Merger()
    effects_of = _effects_from(found, loaded)
    effects = {steps: effects_of(steps) for steps in map(merger.add, raw) if steps is not None}
    return Planned(loaded, raw, MappingProxyType(effects), _search(stats, ()))


def _plans(loaded: Loaded, stats: search.SearchStats, extend: Callable[[object, Step], object] | None = None,
           acc0: object = None, effects: dict[Steps, PlanEffects] | None = None,
           plan_limit: int | None = None) -> Iterator[Steps]:
    """The planner's plans (step tuples) in its order, lazily: a bound may tighten between them.
    With ``effects`` (a dict), each plan's StepEffects, computed by the search as it applied the
    steps, are left there under its steps for ``effects_of`` to take (no replay).
    The one call of ``find_plans`` in the evaluator."""
    options = search.SearchOptions(which="all", stats=stats, extend=extend, acc0=acc0, effects=effects is not None,
                                   plan_limit=plan_limit)
    for plan in search.find_plans(loaded.program, loaded.problem, options):
        if effects is not None:
            effects.setdefault(plan.steps, _step_effects(plan.effects))
        yield plan.steps


def _step_effects(effects: Sequence[object]) -> PlanEffects:
    """A plan's StepEffects as the search attached them (``SearchOptions.effects``)."""
    return [e for e in effects if isinstance(e, search.StepEffects)]


def _effects_from(found: dict[Steps, PlanEffects], loaded: Loaded) -> Callable[[Steps], PlanEffects]:
    def effects_of(steps: Steps) -> PlanEffects:
        eff = found.pop(steps, None)
        return eff if eff is not None else loaded.effects(steps)
    return effects_of


def _search(stats: search.SearchStats, prune: tuple[ThesisMetric, ...]) -> Search:
    return Search(stats.plans, stats.pruned, stats.expansions, prune)


def evaluate_problem(sources: Sources, settings: Settings = Settings(), *,
                     table: durations_mod.DurationTable | None = None, world: Geometry | None = None,
                     planned: Planned | Explored | None = None) -> Evaluation:
    """Plan, cost, parallelize and choose, for a problem name or path — the pipeline every command uses.

    ``table``: a prepared duration table (default: ``sources.durations`` / ``sources.store``);
    ``world``: an ``estimate.Geometry``; unknown drives get durations estimated from it
    (``--estimate-unknown``); ``planned``: what ``plan_problem`` or ``prepare`` found earlier (no planning
    again: plans are costed again, an explored space is optimised again).
    ``settings.prune``: optimise those metrics exactly (``optimise.py``): the choices equal the exhaustive
    ones, only the chosen plans are listed, with their numbers.  Without it, a plan space of more than
    ``settings.large`` decompositions is optimised for every metric (``Search.automatic``)."""
    base = table if table is not None else durations_mod.load_table(sources.durations, sources.store)
    lookup: Lookup = est_mod.Estimator.build(base, world) if world is not None else base
    model = load_resources(sources.resources)
    if isinstance(planned, Explored):
        return _optimised(planned, lookup, model, settings, base)
    if planned is not None:
        if settings.prune:
            raise ValueError("plans found earlier cannot be pruned")
        results, decompositions = _evaluate_stream(iter(planned.raw), planned.effects.__getitem__, lookup, model,
                                                   None)
        return _finish(planned.loaded, results, decompositions, settings, planned.search, base, lookup)
    loaded = load_problem(sources)
    explored = _explore(loaded, settings)
    if explored is not None and _optimises(explored.decompositions, settings):
        return _optimised(explored, lookup, model, settings, base)
    if explored is not None:
        found: dict[Steps, PlanEffects] = {}
        results, decompositions = _evaluate_stream(islice(_graph_plans(explored.space, found), settings.plan_limit),
                                                   found.pop, lookup, model, None)
        return _finish(loaded, results, decompositions, settings, _graph_search(explored), base, lookup)
    stats = search.SearchStats()
    incumbent = Incumbent(settings) if settings.prune else None
    extend = bound_extender(lookup, model, incumbent) if incumbent is not None else None
    acc0 = Partial(loads=(0.0,) * len(model.resources))
    found_effects: dict[Steps, PlanEffects] = {}
    plans = _plans(loaded, stats, extend, acc0, found_effects, settings.plan_limit)
    results, decompositions = _evaluate_stream(plans, _effects_from(found_effects, loaded), lookup, model,
                                               incumbent)
    method: SearchMethod = "branch-and-bound" if settings.prune else "exhaustive"
    if settings.prune:  # the fallback search renumbers: the plans it cut are unknown
        results = tuple(replace(r, number=None) for r in results)
    return _finish(loaded, results, decompositions, settings, replace(_search(stats, settings.pruned), method=method),
                   base, lookup)


def _explore(loaded: Loaded, settings: Settings) -> Explored | None:
    """The search graph, or None when the planner is to enumerate: the optimiser is never wanted
    (``settings.large`` None without ``--prune``), or the graph cannot be built (then ``--prune`` falls
    back to the planner's branch and bound)."""
    if not settings.prune and settings.large is None:
        return None
    try:
        space = explore(loaded.program, loaded.problem)
    except SpaceError:
        return None
    decompositions = space.decompositions()
    distinct = _distinct(space) if _optimises(decompositions, settings) else None
    return Explored(loaded, space, decompositions, distinct)


def _optimises(decompositions: int, settings: Settings) -> bool:
    """Whether a graph is optimised (``--prune``, or more than ``settings.large`` decompositions) rather
    than its plans read off and evaluated one by one."""
    return decompositions > 0 and (bool(settings.prune) or settings.large is not None
                                   and decompositions > settings.large)


def _optimised(explored: Explored, lookup: Lookup, model: ResourceModel, settings: Settings,
               base: durations_mod.DurationTable) -> Evaluation:
    """The optimiser's choices over an explored space: only the chosen plans, with their numbers."""
    space = explored.space
    metrics = settings.pruned or METRICS
    result = optimise(space, lookup, model, settings, metrics)
    found = Search(result.leaves, result.pruned, space.expanded, tuple(metrics), "optimise",
                   space.merged + result.merged, not settings.prune, explored.distinct)
    return _finish(explored.loaded, result.plans, explored.decompositions, settings, found, base, lookup,
                   result.choices)


def _distinct(space: SpaceGraph) -> int | None:
    """How many distinct plans the space holds (None: too many sets of nodes to count over)."""
    try:
        return space.distinct(frozenset([0]))
    except SpaceError:
        return None


def _finish(loaded: Loaded, results: tuple[PlanResult, ...], decompositions: int, settings: Settings,
            found: Search, base: durations_mod.DurationTable, lookup: Lookup,
            chosen: Mapping[ThesisMetric, int | None] | None = None) -> Evaluation:
    """The Evaluation of ``results``, with the durations used (estimates added to the base table)."""
    if not results and not found.pruned and found.method != "optimise":
        raise PlanningError("the planner found no plan for this problem", Loc(str(loaded.problem_path)))
    estimated = tuple(sorted({(a.op, a.args) for p in results for a in p.actions if a.source == "estimate"}))
    used = base.overlay(durations_mod.DurationTable({k: lookup.get(*k) for k in estimated})) if estimated else base
    if chosen is None:
        chosen = choices(results, settings)
    return Evaluation(loaded.problem_name, loaded.domain_name, results, decompositions, settings, chosen, found, used,
                      estimated)


def _evaluate_stream(plans: Iterable[Steps], effects_of: Callable[[Steps], PlanEffects], table: Lookup,
                     model: ResourceModel, incumbent: Incumbent | None) -> tuple[tuple[PlanResult, ...], int]:
    """Evaluate each distinct plan as it arrives (so a bound can tighten before the next one)."""
    merger = Merger()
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


def _name(obj: Domain | Problem, path: Path) -> str:
    name = getattr(obj, "name", None)
    return str(name).lower() if name else Path(path).stem
