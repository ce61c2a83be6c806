"""``plev campaign`` as a function: seeded faulty missions in the simulator with monitoring and replanning
(``plev_cli.evaluator.replan``, ``plev_sim.faults``), their figures, and a run's page (``--record DIR``, of
``plev campaign`` and of ``plev execute``)."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import cast

from plev_cli import paths
from plev_cli.api.running import Execution
from plev_cli.api.vocabulary import MetricName
from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.choice.evaluation import Settings
from plev_cli.evaluator.durations import sources as durations_mod
from plev_cli.evaluator.parallel.parallelize import load_resources
from plev_cli.evaluator.pipeline import Sources, load_problem
from plev_cli.evaluator.replan import Executed, Mission, Segment
from plev_cli.render.explanation import explain_text
from plev_cli.render.report import render_report
from plev_sim.campaign import FaultRun, fault_campaign, fault_rows, summary
from plev_sim.executor import DEFAULT_DT
from plev_sim.faults import load_spec
from plev_sim.world import load_world

__all__ = ["Campaign", "FaultRun", "campaign", "write_report"]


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
    table = durations_mod.load_table(durations, store)
    loaded = [load_problem(Sources(p, str(paths.resolve_domain(domain)) if domain else None)) for p in problems]
    out = fault_campaign(loaded, table, spec, runs, seed, load_world(world), settings, metric, dt, done)
    report = write_report(Path(record), _showcase(out), metric) if record else None
    where = durations_mod.store_or_none(store) if store is not None else None
    rows = fault_rows(out)
    if where is not None:
        durations_mod.TxxStore(where).record(rows)
    return Campaign(tuple(out), summary(out), report, where, len(rows) if where is not None else 0)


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
