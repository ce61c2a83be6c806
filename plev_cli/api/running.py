"""``plev execute`` and ``plev learn`` as functions: plans executed — in the PyBullet restaurant, by a
command that speaks the executor protocol (docs/executor.md), or by any Python object with the
protocol's :class:`StepExecutor` methods — and the closed loop of thesis fig. 5.2.  This module wires
the simulator (``plev_sim``) into the evaluator's closed loop (``evaluator.loop``), which itself never
imports it; only these two commands load it.  Whatever executes, the schedule is dispatched by the same
code (``evaluator.dispatch.run_steps``) and what was measured reaches the store the same way."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from plev_cli import paths
from plev_cli.analysis import gantt as gantt_mod
from plev_cli.analysis.provenance import DurationsUsed
from plev_cli.analysis.provenance import durations_used as provenance_of
from plev_cli.analysis.views import plan_label
from plev_cli.api.vocabulary import Explore, MetricName
from plev_cli.errors import Loc, PlevError
from plev_cli.evaluator.choice.evaluation import Evaluation, PlanResult, Settings
from plev_cli.evaluator.dispatch import ExecutorFault
from plev_cli.evaluator.durations import sources as durations_mod
from plev_cli.evaluator.loop import Episode, Experience, Learning, Options, Problem, choose_plan
from plev_cli.evaluator.loop import learn as learn_loop
from plev_cli.evaluator.parallel.parallelize import load_resources
from plev_cli.evaluator.pipeline import Sources
from plev_cli.evaluator.process import DEFAULT_TIMEOUT, ProcessExecutor
from plev_cli.evaluator.protocol import StepExecutor
from plev_cli.evaluator.stepped import StepEpisodes, Stepped, execute_episode
from plev_sim import log as simlog
from plev_sim.campaign import Executed, SimExecutor, Workers
from plev_sim.executor import DEFAULT_DT
from plev_sim.record import write_record
from plev_sim.world import World, load_world

__all__ = ["DEFAULT_DT", "DEFAULT_TIMEOUT", "Executed", "Execution", "ExecutorFault", "Learning", "SIM", "StepExecutor",
           "Stepped", "execute", "learn"]

SIM = "sim"  # the executor named so (or None): the simulator
ExecutorLike = str | StepExecutor | None  # None or "sim": the simulator; another string: a command to start


def _sources(problem: str | None, domain: str | None, resources: str | None = None) -> Sources:
    return Sources(problem, str(paths.resolve_domain(domain)) if domain else None, resources=resources)


def _is_sim(executor: ExecutorLike) -> bool:
    return executor is None or executor == SIM


def _name(executor: ExecutorLike) -> str:
    return SIM if _is_sim(executor) else executor if isinstance(executor, str) else type(executor).__name__


# --------------------------------------------------------------------------- executing one plan


@dataclass(frozen=True, slots=True)
class Execution:
    """One plan executed: what was predicted (``evaluation``, ``plan``), what was measured
    (``records``: one per action started, the totals), and what was written where."""

    evaluation: Evaluation
    plan: PlanResult
    executed: Executed | Stepped  # the simulator's (with its ExecutionResult) or any other executor's
    log: Path | None  # the execution log written, if asked for
    pictures: tuple[Path, ...]  # the record's pictures written, if asked for
    executor: str = SIM  # what executed it: "sim", the command, or the StepExecutor's class name
    store: Path | None = None  # where the measured rows went (None: --store none)
    durations: DurationsUsed | None = None  # which durations chose the plan (before the run)

    @property
    def records(self) -> tuple[Any, ...]:
        """Per action started: index, operator, arguments, start, end, duration, outcome, message."""
        return self.executed.result.records if isinstance(self.executed, Executed) else self.executed.records

    @property
    def total(self) -> float:
        return self.executed.total

    @property
    def succeeded(self) -> bool:
        return self.executed.succeeded

    @property
    def failure(self) -> str | None:
        return self.executed.failure

    @property
    def recorded(self) -> int:
        """How many rows went into the store (and the log)."""
        return len(self.executed.rows)


def execute(problem: str | None = None, *, plan: int | None = None, metric: MetricName = "parallel",
            domain: str | None = None, durations: str | None = None, store: str | None = None,
            resources: str | None = None, settings: Settings = Settings(), executor: ExecutorLike = None,
            executor_timeout: float = DEFAULT_TIMEOUT, world: str | None = None, dt: float = DEFAULT_DT,
            seed: int = 0, noise: bool = True, gui: bool = False, log: str | None = None, record: str | None = None,
            on_tick: Callable[[float, float], None] | None = None) -> Execution:
    """Execute plan number ``plan`` (1-based), or ``metric``'s choice (``plev execute``).

    ``executor``: None or ``"sim"``, the simulated restaurant (``world``, ``dt``, ``gui``, ``record``
    and ``on_tick`` are its options); another string, a command that speaks the executor protocol
    (docs/executor.md), started for this plan, with ``executor_timeout`` seconds of silence allowed;
    or any object with the :class:`StepExecutor` methods (the caller closes it).  ``resources``: the
    robot's resource model (a JSON file; None: the shipped one).  If the executor breaks,
    what it measured before goes to ``log`` and the store all the same, and :class:`ExecutorFault`
    says what broke and where the measured rows went.

    The durations to choose with are ``durations`` and ``store`` as in :func:`evaluate` (a store that
    does not exist yet is empty).  Afterwards the measured rows go to ``log`` (a CSV, written atomically)
    and then into ``store`` (default: the user's store, ``$PLEV_STORE``; one transaction) — both get
    exactly the same rows.  ``record``: a directory
    for a top-down picture of the driven path and a Gantt chart of the measured schedule.
    ``on_tick(t, predicted)``: after every physics step, with the plan's predicted duration."""
    if record and not _is_sim(executor):
        raise PlevError("--record draws the simulator's world: it needs --executor sim", Loc("--record", 1, 1))
    planned = Problem.load(_sources(problem, domain, resources), settings)
    experience = Experience(durations_mod.store_or_none(store), durations)
    ev = planned.evaluate(experience.table())
    chosen = choose_plan(ev, metric, plan)
    used = provenance_of(ev, durations_mod.prior_path(durations), experience.store)
    episode = planned.episode(chosen, seed, 0, noise)
    if _is_sim(executor):
        predicted = chosen.parallel_in(settings.schedule)
        tick = None if on_tick is None else (lambda t: on_tick(t, predicted))
        the_world = load_world(world)
        with SimExecutor(the_world, dt, gui=gui) as sim:
            done: Executed | Stepped = sim.run(episode, on_tick=tick,
                                               trace_every=max(1, round(0.1 / dt)) if record else 0)
    else:
        done = _stepped(episode, executor, executor_timeout)
    if log:
        simlog.write(log, done.log)
    experience.record(done.rows)
    fault = done.dispatched.fault if isinstance(done, Stepped) else None
    if fault is not None:
        kept = f" and {log}" if log else ""
        raise ExecutorFault(f"{fault.message} ({len(done.rows)} actions measured before it are recorded in "
                            f"{experience.where}{kept})", fault.loc)
    pictures = _record(Path(record), the_world, done, ev, chosen, settings.schedule) \
        if record and isinstance(done, Executed) else []
    return Execution(ev, chosen, done, Path(log) if log else None, tuple(pictures), _name(executor), experience.store,
                     used)


def _stepped(episode: Episode, executor: ExecutorLike, timeout: float) -> Stepped:
    """One episode on a command (started for it, closed after it) or on the caller's StepExecutor."""
    if isinstance(executor, str):
        with ProcessExecutor(executor, timeout) as process:
            return execute_episode(episode, process, executor)
    assert executor is not None
    return execute_episode(episode, executor, _name(executor))


def _record(directory: Path, the_world: World, done: Executed, ev: Evaluation, plan: PlanResult,
            mode: str) -> list[Path]:
    """The record's pictures: the driven path, and the Gantt chart with the lanes of ``plev gantt``."""
    model = load_resources()
    drawer = gantt_mod.record_drawer(ev.problem, plan, mode, model.holds, model.resources, done.result.records)
    return write_record(directory, the_world, done.result, plan, f"{ev.problem} plan {plan_label(plan)}", drawer)


# --------------------------------------------------------------------------- the closed loop


def learn(problems: Sequence[str | None] = ("door",), *, runs: int = 20, explore: Explore = "chosen",
          metric: MetricName = "parallel", store: str | None = None, durations: str | None = None,
          domain: str | None = None, resources: str | None = None, settings: Settings = Settings(),
          executor: ExecutorLike = None, executor_timeout: float = DEFAULT_TIMEOUT, world: str | None = None,
          dt: float = DEFAULT_DT, seed: int = 0, seeds: int = 1, noise: bool = True, workers: int = 1,
          log: str | None = None, done: Callable[[int], None] | None = None) -> Learning:
    """The closed loop of thesis fig. 5.2 (``plev learn``): ``runs`` rounds of plan → execute → learn.

    Each round every problem is evaluated with the store as it is, and its ``metric`` choice (``explore=
    "chosen"``) or every distinct plan (``"all"``) is executed; the round's rows go into ``store``
    (default ``$PLEV_STORE`` or ``durations/experience.sqlite``; a missing store starts empty) in one
    transaction, ``durations`` filling what the store has not seen.  ``seeds`` > 1 executes each of them
    under that many seeds (``seed``, ``seed`` + 1, …) every round.  ``workers`` > 1 runs a round's
    executions in that many processes; the store and the choices are the same as with one.  ``log``: all
    rows as one CSV at the end; ``done(k)``: k more executions finished.  ``executor`` and ``resources``
    as in :func:`execute` (a command is started once per execution; a StepExecutor object runs them all,
    one after another); a broken executor stops the loop after its measurements are recorded."""
    if workers > 1 and not _is_sim(executor):
        raise PlevError("--workers runs several simulators; another executor runs one plan at a time",
                        Loc("--workers", 1, 1))
    experience = Experience(durations_mod.store_or_none(store), durations)
    options = Options(runs, explore, metric, seed, noise, seeds)
    planned = [Problem.load(_sources(p, domain, resources), settings) for p in problems]
    with _executor(executor, executor_timeout, world, dt, workers) as running:
        learned = learn_loop(planned, running, experience, options, done)
    if log:  # every outcome (sim.campaign.Executed, evaluator.stepped.Stepped) carries its CSV rows
        simlog.write(log, [row for outcome in learned.outcomes for row in outcome.log])
    return learned


def _executor(executor: ExecutorLike, timeout: float, world: str | None, dt: float, workers: int
              ) -> SimExecutor | Workers | StepEpisodes:
    if workers < 1:
        raise ValueError(f"workers must be at least 1, not {workers}")
    if isinstance(executor, str) and not _is_sim(executor):
        command = executor
        return StepEpisodes(lambda _episode: ProcessExecutor(command, timeout), command)
    if executor is not None and not isinstance(executor, str):
        given = executor
        return StepEpisodes(lambda _episode: given, _name(given), owned=False)
    the_world = load_world(world)
    return SimExecutor(the_world, dt) if workers == 1 else Workers(the_world, dt, workers)
