"""``plev campaign``: seeded faulty missions with monitoring and replanning (``plev_cli.api.campaign``):
parse the options, call the library, print the figures."""

from __future__ import annotations

import json

import click

from plev_cli import api
from plev_cli.commands import common
from plev_cli.commands.execute import _progress, dt_option
from plev_cli.commands.options import (
    domain_option,
    durations_option,
    format_option,
    seed_option,
    store_option,
    world_option,
)


@click.command("campaign")
@click.option("--faults", "faults", required=True, metavar="SPEC",
              help="The fault spec: a JSON file, or the JSON text (docs/replanning.md).")
@click.option("--runs", "runs", type=click.IntRange(1, 100000), default=10, show_default=True,
              help="Missions to run (run k: problem k mod the number of problems, seed + k).")
@click.option("--problem", "problems", multiple=True, metavar="NAME",
              help="A problem (repeatable; default door).")
@click.option("--out", "out", default=None, type=click.Path(dir_okay=False), metavar="FILE.json",
              help="Also write the figures and every run as JSON.")
@click.option("--record", "record", default=None, type=click.Path(file_okay=False), metavar="DIR",
              help="Write DIR/report.html: the first run that replanned, as a page.")
@seed_option
@dt_option
@world_option
@format_option
@store_option
@durations_option
@domain_option
def campaign_command(faults: str, runs: int, problems: tuple[str, ...], out: str | None, record: str | None,
                     seed: int, dt: float, world: str | None, fmt: str, store: str | None, durations: str | None,
                     domain: str | None) -> None:
    """Run seeded faulty missions with monitoring and replanning; print success rate, replans and latency.

    Each mission executes the parallel metric's choice in the simulator under the faults of SPEC;
    a failed or stalled action is cancelled safely and what is left of the task network is planned
    again from the observed state.  Each run is compared with the same run without faults.  With
    --store FILE every attempt the missions measured goes into that TXX store afterwards (one
    transaction; the runs choose with the store as it was, so they stay reproducible).  SPEC is a
    JSON file or JSON text (`plev docs replanning`); docs/faults.json is the campaign of the docs.

    \b
    Examples:
      plev campaign --faults '{"failures":[{"operator":"*","p":0.1}]}' --runs 3 --seed 0
      plev campaign --problem door --faults '{"events":[{"at":20,"close":"DOOR1"}]}' --runs 2 --record out/
    """
    with _progress() as progress:
        task = progress.add_task("missions", total=runs)
        result = api.campaign(problems or ("door",), faults=faults, runs=runs, seed=seed, durations=durations,
                                       store=store, domain=domain, world=world, dt=dt, record=record,
                                       done=lambda k: progress.advance(task, k))
    doc = {"figures": result.figures,
           "runs": [{"problem": r.problem, "seed": r.seed, "succeeded": r.mission.succeeded, "reason": r.mission.reason,
                     "replans": r.mission.replans, "latencies": r.mission.latencies, "makespan": r.mission.end,
                     "fault_free": r.baseline, "clean": r.clean, "faults": [list(f) for f in r.faults],
                     "attempts": [{"segment": x.segment, "step": x.step, "action": x.action, "start": x.start,
                                   "end": x.end, "outcome": x.outcome, "predicted": x.predicted, "std": x.std}
                                  for x in r.mission.executed],
                     "decisions": [{"time": d.time, "step": d.step, "cause": d.cause, "choice": d.choice,
                                    "reason": d.reason} for d in r.mission.decisions]}
                    for r in result.runs]}
    if out:
        with open(out, "w", encoding="utf-8") as f:
            json.dump(doc, f, indent=1)
    if result.report is not None and common.verbosity() > common.QUIET:
        click.echo(f"plev: wrote {result.report}", err=True)
    if result.store is not None:
        common.wrote(result.store, f"experience store, {result.recorded} measured rows")
    if fmt == "json":
        click.echo(json.dumps(doc, indent=1))
        return
    for key, value in result.figures.items():
        click.echo(f"{key:36} {value if not isinstance(value, float) else round(value, 4)}")
