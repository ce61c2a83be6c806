"""The closed loop of thesis fig. 5.2 as a library function: plan → evaluate → execute → learn → plan …

A problem is planned once (:class:`Problem`); every round its plans are evaluated with the durations the
experience store holds now, the metric's choice (or, exploring, every plan) is executed, and what was
measured goes into the store before the next round.  Planned once follows ``evaluate``'s rule
(``pipeline.prepare``): a small space is enumerated once and every plan costed again each round; a space
of more than ``Settings.large`` decompositions, or ``--prune``, is explored once and each round the
optimiser chooses over it with the round's durations — the same choice, never enumerating the plans
(then only the choices are known: no ``--plan N``, no ``--explore all``).  Unknown actions cost 0 under ``--unknown zero``, so
the robot tries them first (the thesis's rule).

The executor is passed in (:class:`Executor`): this module never imports the simulator.  An executor takes
a batch of independent :class:`Episode` s — plain, picklable descriptions: steps, predecessor sets, the
initial facts, seed and run — and returns one :class:`Outcome` per episode, in the batch's order.  How it
runs them (one physics engine, or one per worker process) cannot change the result: every round's rows go
into the store in the batch's order, in one transaction.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Literal, Protocol, get_args

from plev_cli.errors import Loc, PlanningError, PlevError
from plev_cli.evaluator.choice.evaluation import Evaluation, PlanResult, Settings
from plev_cli.evaluator.choice.metrics import METRICS, ThesisLike, ThesisMetric
from plev_cli.evaluator.durations import sources as durations_mod
from plev_cli.evaluator.parallel.schedule import predecessors
from plev_cli.evaluator.pipeline import Explored, Planned, Sources, evaluate_problem, prepare

Explore = Literal["chosen", "all"]  # each round: execute the metric's choice, or every distinct plan
EXPLORE: tuple[Explore, ...] = get_args(Explore)


# --------------------------------------------------------------------------- what an executor is given and gives


@dataclass(frozen=True, slots=True)
class Episode:
    """One execution of one plan: everything an executor needs, in plain (picklable) values."""

    problem: str  # the problem file (errors point at it)
    facts: tuple[tuple[str, ...], ...]  # the problem's initial state, ground atoms in upper case
    steps: tuple[tuple[str, ...], ...]  # the plan's actions
    predecessors: tuple[frozenset[int], ...]  # per action: the actions that must be done before it starts
    seed: int
    run: int  # the round (noise depends on seed, run and the step, never on timing)
    noise: bool
    run_id: str  # problem/seed/run/plan, the log's ``run`` column
    predicted: tuple[float, ...] = ()  # per action its predicted duration (the Start messages' planned start)


class Outcome(Protocol):
    """What an executor reports of one episode."""

    @property
    def rows(self) -> Sequence[durations_mod.LogRow]: ...  # the measured actions, as the store records them

    @property
    def log(self) -> Sequence[tuple[str, ...]]: ...  # the same actions as execution-log CSV rows (--log)

    @property
    def total(self) -> float: ...  # measured makespan in seconds

    @property
    def succeeded(self) -> bool: ...

    @property
    def failure(self) -> str | None: ...


class Executor(Protocol):
    """Runs independent episodes; ``done(k)`` is called as each finishes (for a progress bar).  An executor
    that breaks mid-batch raises a :class:`PlevError` with an ``outcomes`` attribute: what it measured
    before (recorded before the error goes on)."""

    def execute(self, episodes: Sequence[Episode], done: Callable[[int], None] | None = None
                ) -> Sequence[Outcome]: ...


# --------------------------------------------------------------------------- a problem, planned once


@dataclass(frozen=True, slots=True)
class Problem:
    """A problem's plans found once (or its space explored once); evaluated again whenever the durations
    change."""

    sources: Sources
    prepared: Planned | Explored
    settings: Settings

    @classmethod
    def load(cls, sources: Sources, settings: Settings) -> Problem:
        prepared = prepare(sources, settings)
        if isinstance(prepared, Planned) and settings.prune:  # a domain the optimiser cannot treat
            settings = replace(settings, prune=())
        return cls(sources, prepared, settings)

    @property
    def path(self) -> Path:
        return self.prepared.loaded.problem_path

    @property
    def enumerated(self) -> bool:
        """Whether every plan is listed (and numbered): False when the optimiser chooses."""
        return isinstance(self.prepared, Planned)

    @property
    def n_plans(self) -> int | None:
        """Distinct plans (None: an explored space too large to count them over)."""
        return len(self.prepared.effects) if isinstance(self.prepared, Planned) else self.prepared.distinct

    def evaluate(self, table: durations_mod.DurationTable) -> Evaluation:
        return evaluate_problem(self.sources, self.settings, table=table, planned=self.prepared)

    def facts(self) -> tuple[tuple[str, ...], ...]:
        return tuple(tuple(str(x) for x in fact) for fact in self.prepared.loaded.problem.state)

    def episode(self, plan: PlanResult, seed: int, run: int, noise: bool) -> Episode:
        """The execution of ``plan`` in round ``run``, scheduled as ``settings.schedule`` says."""
        n = len(plan.actions)
        if self.settings.schedule == "earliest":
            preds = tuple(frozenset(plan.graph.preds(j)) for j in range(n))
        else:
            preds = tuple(predecessors(plan.schedule, n))
        run_id = f"{self.path.stem}/seed{seed}/run{run}/plan{plan.number}"
        return Episode(str(self.path), self.facts(), plan.steps, preds, seed, run, noise, run_id,
                       tuple(a.duration for a in plan.actions))


def choose_plan(ev: Evaluation, metric: ThesisLike, number: int | None = None) -> PlanResult:
    """Plan ``number`` (1-based, as ``plev plan`` numbers them), or the metric's choice.  A number needs
    the enumerated plans: an optimised evaluation lists only the choices."""
    if number is not None:
        if ev.search is not None and ev.search.method != "exhaustive":
            why = _optimised_because(ev.decompositions, ev.settings)
            raise PlanningError(f"plan numbers need the enumerated plan space, and {ev.problem}'s was optimised "
                                f"({why}): only the metrics' choices are known; execute one with --metric",
                                Loc("--plan", 1, 1))
        plan = next((p for p in ev.plans if p.number == number), None)
        if plan is None:
            raise PlanningError(f"there is no plan #{number}: the problem has {len(ev.plans)} distinct plans "
                                f"of {ev.problem}", Loc("--plan", 1, 1))
        return plan
    if not ev.settings.computed(metric):
        raise ValueError(f"the evaluation optimised {', '.join(ev.settings.prune)}, not {metric}")
    chosen = ev.chosen(metric)
    if chosen is None:
        raise PlanningError(f"no plan is eligible for {ThesisMetric(metric).alias} (every plan has an action without a "
                            f"duration; use --unknown zero)", Loc(ev.problem))
    return chosen


def _optimised_because(decompositions: int, settings: Settings) -> str:
    """Why a problem's plans were optimised, not enumerated: ``--prune``, or a large space."""
    return "--prune" if settings.prune else f"{decompositions:,} decompositions, more than {settings.large:,}"


# --------------------------------------------------------------------------- the experience


@dataclass(frozen=True, slots=True)
class Experience:
    """The TXX store the loop learns into, and the ``--durations`` option for the CSV that fills what it
    has not seen (None: the thesis's; ``"none"``: nothing, so an action the store has not seen costs 0
    and gets explored, as in the thesis's closed loop)."""

    store: Path | None  # None: --store none (nothing read, nothing recorded)
    prior: str | None = None

    def table(self) -> durations_mod.DurationTable:
        """The durations to evaluate with now; a store that does not exist yet is an empty one."""
        return durations_mod.lookup_table(self.store, durations_mod.prior_path(self.prior))

    def record(self, rows: Sequence[durations_mod.LogRow]) -> None:
        """One transaction: all the rows or none (no store: nothing)."""
        if self.store is not None:
            durations_mod.TxxStore(self.store).record(rows)

    @property
    def where(self) -> str:
        """Where recorded rows go, for messages."""
        return "no store (--store none)" if self.store is None else str(self.store)


# --------------------------------------------------------------------------- the loop


@dataclass(frozen=True, slots=True)
class Options:
    runs: int = 20
    explore: Explore = "chosen"
    metric: ThesisLike = ThesisMetric.PARALLEL
    seed: int = 0
    noise: bool = True
    seeds: int = 1  # each round executes every plan under seeds seed, seed + 1, …, seed + seeds - 1

    def __post_init__(self) -> None:
        if self.runs < 1 or self.seeds < 1:
            raise ValueError(f"runs and seeds must be at least 1, not {self.runs} and {self.seeds}")
        if self.explore not in EXPLORE:
            raise ValueError(f"explore {self.explore!r}")
        if self.metric not in METRICS:
            raise ValueError(f"metric {self.metric!r}")
        object.__setattr__(self, "metric", ThesisMetric(self.metric))  # "parallel" → the member


@dataclass(frozen=True, slots=True)
class Round:
    """One round of one problem: what was chosen, predicted and measured."""

    run: int  # 1-based
    plan: int | None  # its number, 1-based (None: an optimised space too large to number it)
    predicted: float
    measured: float
    unknown: int  # actions of the chosen plan without a duration before the round
    outcome: str
    executed: int  # plans executed in the round


@dataclass(frozen=True, slots=True)
class Learning:
    """What the loop did: per problem its rounds and its evaluation with what was learned; every executed
    episode's outcome, in the order the store got them."""

    rounds: tuple[tuple[Round, ...], ...]  # rounds[k]: problem k's, in order
    final: tuple[Evaluation, ...]  # final[k]: problem k evaluated with the store at the end
    outcomes: tuple[Outcome, ...]
    store: Path | None  # None: --store none


def learn(problems: Sequence[Problem], executor: Executor, experience: Experience, options: Options = Options(),
          done: Callable[[int], None] | None = None) -> Learning:
    """Run ``options.runs`` rounds of plan → execute → learn over ``problems`` (the episodes of a round are
    independent: all are chosen from the store as it was when the round began)."""
    if options.explore == "all":
        for problem in problems:
            if isinstance(problem.prepared, Explored):  # not enumerated
                why = _optimised_because(problem.prepared.decompositions, problem.settings)
                raise PlanningError(f"--explore all executes every plan, and {problem.path.name}'s are not "
                                    f"enumerated (optimised: {why}); use --explore chosen", Loc("--explore", 1, 1))
    rounds: list[list[Round]] = [[] for _ in problems]
    outcomes: list[Outcome] = []
    for run in range(options.runs):
        batch, chosen = _round_plan(problems, experience.table(), run, options)
        try:
            results = list(executor.execute(batch, done))
        except PlevError as e:  # a broken executor: keep what it measured, then report it
            partial: Sequence[Outcome] | None = getattr(e, "outcomes", None)
            if partial is None:
                raise
            experience.record([row for result in partial for row in result.rows])
            raise PlevError(f"{e.message} ({sum(len(r.rows) for r in partial)} actions measured before it are "
                            f"recorded in {experience.where})", e.loc) from None
        experience.record([row for result in results for row in result.rows])  # one transaction per round
        outcomes.extend(results)
        for k, (problem, (choice, at, executed)) in enumerate(zip(problems, chosen)):
            rounds[k].append(round_record(problem, choice, results[at], run, executed, options))
    table = experience.table()
    return Learning(tuple(map(tuple, rounds)), tuple(p.evaluate(table) for p in problems), tuple(outcomes),
                    experience.store)


def _round_plan(problems: Sequence[Problem], table: durations_mod.DurationTable, run: int, options: Options
                ) -> tuple[list[Episode], list[tuple[PlanResult, int, int]]]:
    """A round's episodes, problem after problem (each problem's by seed, then in plan order), and per
    problem its choice, the position of the choice's first-seed episode in the batch and how many plans
    it executes."""
    batch: list[Episode] = []
    chosen: list[tuple[PlanResult, int, int]] = []
    for problem in problems:
        ev = problem.evaluate(table)
        choice = choose_plan(ev, options.metric)
        todo = list(ev.plans) if options.explore == "all" else [choice]
        chosen.append((choice, len(batch) + (choice.index if options.explore == "all" else 0), len(todo)))
        for seed in range(options.seed, options.seed + options.seeds):
            batch.extend(problem.episode(plan, seed, run, options.noise) for plan in todo)
    return batch, chosen


def round_record(problem: Problem, chosen: PlanResult, result: Outcome, run: int, executed: int, options: Options
                 ) -> Round:
    """One round of one problem: ``chosen`` executed (``result`` its first seed's outcome) in round ``run``."""
    mode = problem.settings.schedule
    predicted = chosen.parallel_in(mode) if options.metric == "steps" else chosen.value(options.metric, mode)
    outcome = "success" if result.succeeded else (result.failure or "failure")
    return Round(run + 1, chosen.number, predicted, result.total, len(chosen.unknown_actions),
                 outcome, executed)
