"""``plev campaign`` as a function: seeded faulty missions in the simulator with monitoring and replanning
(``plev_cli.evaluator.replan``, ``plev_sim.faults``), their figures, and a run's page (``--record DIR``, of
``plev campaign`` and of ``plev execute``)."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, cast

from plev_cli import paths
from plev_cli.api.running import Execution
from plev_cli.api.vocabulary import MetricName
from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.choice.evaluation import Settings
from plev_cli.evaluator.durations import sources as durations_mod
from plev_cli.evaluator.files import write_atomically
from plev_cli.evaluator.loop import Experience, Learning, Options, Problem, Round, round_record
from plev_cli.evaluator.parallel.parallelize import load_resources
from plev_cli.evaluator.pipeline import Sources, load_problem
from plev_cli.evaluator.replan import Executed, Mission, Segment
from plev_cli.render.explanation import explain_text
from plev_cli.render.json import dumps
from plev_cli.render.report import render_report
from plev_sim import log as simlog
from plev_sim.campaign import FaultRun, fault_campaign, fault_records, fault_rows, fault_run, summary
from plev_sim.executor import DEFAULT_DT, Simulator
from plev_sim.faults import load_spec
from plev_sim.world import load_world

__all__ = ["Campaign", "FaultLearning", "FaultRun", "campaign", "campaign_json", "learn_under_faults", "write_campaign",
           "write_report"]


@dataclass(frozen=True, slots=True)
class Campaign:
    runs: tuple[FaultRun, ...]
    figures: dict[str, object]
    report: Path | None
    store: Path | None = None  # where the measured attempts went (None: no --store given, or --store none)
    recorded: int = 0  # how many rows


def campaign(problems: Sequence[str | None] = ("door",), *, faults: str, runs: int = 10, seed: int = 0,
             metric: MetricName = "parallel", durations: str | None = None, store: str | None = None,
             domain: str | None = None, settings: Settings = Settings(), world: str | None = None,
             dt: float = DEFAULT_DT, record: str | None = None,
             done: Callable[[int], None] | None = None) -> Campaign:
    """``runs`` missions under the fault spec ``faults`` (a JSON file or text; docs/replanning.md), run k
    of ``problems[k mod n]`` under seed ``seed + k``, each beside the same run without faults.  With a
    ``store`` given (not ``none``), every attempt the missions measured goes into it afterwards, in one
    transaction (the durations chosen with are the store's as it was before: runs stay reproducible)."""
    spec = load_spec(faults)
    # a store the campaign writes into starts empty where it does not exist yet, as execute's and learn's do
    table = durations_mod.load_table(durations, None) if store is None else \
        Experience(durations_mod.store_or_none(store), durations).table()
    loaded = [load_problem(Sources(p, str(paths.resolve_domain(domain)) if domain else None)) for p in problems]
    out = fault_campaign(loaded, table, spec, runs, seed, load_world(world), settings, metric, dt, done)
    report = write_report(Path(record), _showcase(out), metric) if record else None
    where = durations_mod.store_or_none(store) if store is not None else None
    rows = fault_rows(out)
    if where is not None:
        durations_mod.TxxStore(where).record(rows)
    return Campaign(tuple(out), summary(out), report, where, len(rows) if where is not None else 0)


@dataclass(frozen=True, slots=True)
class FaultEpisode:
    """One learning episode under faults, as the closed loop's outcome (``evaluator.loop.Outcome``): the
    mission's attempts are its records, the store's rows and the log's the same."""

    run: FaultRun
    run_id: str

    @property
    def rows(self) -> list[durations_mod.LogRow]:
        return simlog.experience(fault_records(self.run), self.run_id)

    @property
    def log(self) -> list[tuple[str, ...]]:
        return simlog.rows(fault_records(self.run), self.run_id)

    @property
    def total(self) -> float:
        return self.run.mission.end

    @property
    def succeeded(self) -> bool:
        return self.run.mission.succeeded

    @property
    def failure(self) -> str | None:
        return None if self.run.mission.succeeded else self.run.mission.reason


@dataclass(frozen=True, slots=True)
class FaultLearning:
    """``plev learn --faults``: the closed loop's record (rounds, final evaluations, every episode in the
    order the store got them) and the campaign's figures over its episodes (``sim.campaign.summary``;
    no fault-free runs beside them, so no makespan overhead)."""

    learning: Learning
    runs: tuple[FaultRun, ...]
    figures: dict[str, object]


def campaign_json(result: Campaign) -> dict[str, object]:
    """The campaign as the JSON document ``plev campaign --format json`` prints and ``--out`` writes
    (docs/replanning.md): ``figures``, then every run with its attempts and decisions."""
    return {"figures": result.figures,
            "runs": [{"problem": r.problem, "seed": r.seed, "succeeded": r.mission.succeeded, "reason": r.mission.reason,
                      "replans": r.mission.replans, "latencies": r.mission.latencies, "makespan": r.mission.end,
                      "fault_free": r.baseline, "clean": r.clean, "faults": [list(f) for f in r.faults],
                      "attempts": [{"segment": x.segment, "step": x.step, "action": x.action, "start": x.start,
                                    "end": x.end, "outcome": x.outcome, "predicted": x.predicted, "std": x.std}
                                   for x in r.mission.executed],
                      "decisions": [{"time": d.time, "step": d.step, "cause": d.cause, "choice": d.choice,
                                     "reason": d.reason} for d in r.mission.decisions]}
                     for r in result.runs]}


def write_campaign(result: Campaign, out: str | Path) -> Path:
    """:func:`campaign_json` written to ``out`` whole or not at all, by the output rules of every file plev
    writes (``files.write_atomically``: a device or FIFO written in place, a symlink followed)."""
    text = dumps(campaign_json(result)) + "\n"

    def write(stream: IO[str]) -> None:
        stream.write(text)

    target = Path(out)
    write_atomically(target, write)
    return target


def learn_under_faults(problems: Sequence[str | None] = ("door",), *, faults: str, runs: int = 20,
                       metric: MetricName = "parallel", store: str | None = None, durations: str | None = None,
                       domain: str | None = None, resources: str | None = None, settings: Settings = Settings(),
                       world: str | None = None, dt: float = DEFAULT_DT, seed: int = 0, seeds: int = 1,
                       noise: bool = True, log: str | None = None,
                       done: Callable[[int], None] | None = None) -> FaultLearning:
    """``plev learn --faults SPEC``: :func:`plev_cli.api.learn`'s rounds with every episode a mission under
    the faults of SPEC (monitored, replanned from the observed state: ``sim.campaign.fault_run``).  Each
    round every problem's missions (seeds ``seed`` … ``seed + seeds - 1``, fault draws from (seed, round,
    attempt)) choose with the store as it was when the round began; then every attempt they measured,
    those of the replanned continuations included, goes into ``store`` in one transaction (a cancelled or
    failed attempt as a failure), as in a fault-free learn.  ``log``: all rows as one CSV at the end."""
    spec = load_spec(faults)
    experience = Experience(durations_mod.store_or_none(store), durations)
    planned = [Problem.load(Sources(p, str(paths.resolve_domain(domain)) if domain else None, resources=resources),
                            settings) for p in problems]
    options = Options(runs, "chosen", metric, seed, noise, seeds)
    rounds: list[list[Round]] = [[] for _ in planned]
    episodes: list[FaultEpisode] = []
    with Simulator(load_world(world), dt) as simulator:
        for run in range(runs):
            table = experience.table()
            batch: list[FaultEpisode] = []
            for k, problem in enumerate(planned):
                for s in range(seed, seed + seeds):
                    mission = fault_run(simulator, problem.prepared.loaded, table, spec, s, problem.settings,
                                        metric, run, noise, baseline=False)
                    batch.append(FaultEpisode(mission, f"{problem.path.stem}/seed{s}/run{run}/faults"))
                    if done is not None:
                        done(1)
                first = batch[k * seeds].run.mission
                rounds[k].append(round_record(problem, first.segments[0].plan, batch[k * seeds], run, 1, options))
            experience.record([row for e in batch for row in e.rows])  # one transaction per round
            episodes.extend(batch)
    if log:
        simlog.write(log, [row for e in episodes for row in e.log])
    table = experience.table()
    learned = Learning(tuple(map(tuple, rounds)), tuple(p.evaluate(table) for p in planned), tuple(episodes),
                       experience.store)
    done_runs = tuple(e.run for e in episodes)
    return FaultLearning(learned, done_runs, summary(done_runs))


def _showcase(runs: Sequence[FaultRun]) -> FaultRun:
    """The run the page shows: the first that replanned, else the first."""
    return next((r for r in runs if r.mission.replans), runs[0])


def write_report(directory: Path, run: FaultRun | Execution, metric: MetricName, domain: str | None = None) -> Path:
    """``--record DIR``'s report.html: a campaign's mission under faults, or one plan ``plev execute`` ran
    (``domain``: the one it was planned with, as ``execute`` takes it)."""
    mission, faults = (run.mission, run.faults) if isinstance(run, FaultRun) else \
        (execution_mission(run, metric, domain), ())
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise DataError(f"cannot create the record directory: {e.strerror or e}", Loc(str(directory))) from None
    why = [explain_text(s.evaluation, metric) if s.evaluation is not None else "" for s in mission.segments]
    path = directory / "report.html"
    path.write_text(render_report(mission, load_resources(), faults, why), encoding="utf-8")
    return path


def execution_mission(done: Execution, metric: MetricName, domain: str | None = None) -> Mission:
    """One executed plan as the record of a mission of one segment (no monitor, no replan)."""
    plan, ev = done.plan, done.evaluation
    considered = tuple((p.number, p.value(metric, ev.settings.schedule) if metric != "steps" else float(p.n_steps))
                       for p in ev.plans)
    episode = done.executed.episode
    problem = load_problem(Sources(episode.problem, str(paths.resolve_domain(domain)) if domain else None)).problem
    tasks = tuple(tuple(str(x).upper() for x in t) for t in cast(Iterable[Iterable[object]], problem.tasks))
    mission = Mission(ev.problem, metric, [Segment(0.0, tasks, episode.facts, plan, considered, None, None, ev)])
    for r in sorted(done.records, key=lambda r: (r.start, r.index)):
        a = plan.actions[r.index]
        mission.executed.append(Executed(0, r.index, " ".join((a.op,) + a.args), r.start, r.end,
                                         _OUTCOMES.get(r.outcome, "failed"), a.duration, a.std, r.message))
    mission.succeeded, mission.reason, mission.end = done.succeeded, done.failure or "", done.total
    return mission


_OUTCOMES = {"success": "succeeded", "succeeded": "succeeded", "cancelled": "cancelled"}  # the simulator's, the protocol's
