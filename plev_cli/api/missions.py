"""``plev campaign`` as a function: seeded faulty missions in the simulator with monitoring and replanning
(``plev_cli.evaluator.replan``, ``plev_sim.faults``), their figures, and a run's page (``--record DIR``)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from plev_cli import paths
from plev_cli.api.vocabulary import MetricName
from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.choice.evaluation import Settings
from plev_cli.evaluator.durations import sources as durations_mod
from plev_cli.evaluator.parallel.parallelize import load_resources
from plev_cli.evaluator.pipeline import Sources, load_problem
from plev_cli.render.explanation import explain_text
from plev_cli.render.report import render_report
from plev_sim.campaign import FaultRun, fault_campaign, summary
from plev_sim.executor import DEFAULT_DT
from plev_sim.faults import load_spec
from plev_sim.world import load_world

__all__ = ["Campaign", "FaultRun", "campaign", "write_report"]


@dataclass(frozen=True, slots=True)
class Campaign:
    runs: tuple[FaultRun, ...]
    figures: dict[str, object]
    report: Path | None


def campaign(problems: Sequence[str | None] = ("door",), *, faults: str, runs: int = 10, seed: int = 0,
             metric: MetricName = "parallel", durations: str | None = None, store: str | None = None,
             domain: str | None = None, settings: Settings = Settings(), world: str | None = None,
             dt: float = DEFAULT_DT, record: str | None = None,
             done: Callable[[int], None] | None = None) -> Campaign:
    """``runs`` missions under the fault spec ``faults`` (a JSON file or text; docs/replanning.md), run k
    of ``problems[k mod n]`` under seed ``seed + k``, each beside the same run without faults."""
    spec = load_spec(faults)
    table = durations_mod.load_table(durations, store)
    loaded = [load_problem(Sources(p, str(paths.resolve_domain(domain)) if domain else None)) for p in problems]
    out = fault_campaign(loaded, table, spec, runs, seed, load_world(world), settings, metric, dt, done)
    report = write_report(Path(record), _showcase(out), metric) if record else None
    return Campaign(tuple(out), summary(out), report)


def _showcase(runs: Sequence[FaultRun]) -> FaultRun:
    """The run the page shows: the first that replanned, else the first."""
    return next((r for r in runs if r.mission.replans), runs[0])


def write_report(directory: Path, run: FaultRun, metric: str) -> Path:
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise DataError(f"cannot create the record directory: {e.strerror or e}", Loc(str(directory))) from None
    why = [explain_text(s.evaluation, metric) if s.evaluation is not None else "" for s in run.mission.segments]
    path = directory / "report.html"
    path.write_text(render_report(run.mission, load_resources(), run.faults, why), encoding="utf-8")
    return path
