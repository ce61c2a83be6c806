"""``plev campaign``: seeded faulty missions with monitoring and replanning (``plev_cli.api.campaign``):
parse the options, call the library, print the figures."""

from __future__ import annotations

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
from plev_cli.render.json import dumps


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
    doc = api.campaign_json(result)
    if out:
        common.wrote(api.write_campaign(result, out), f"the campaign, {len(result.runs)} run{'' if len(result.runs) == 1 else 's'}, as JSON")
    if result.report is not None:
        common.wrote(result.report, "the showcase run as a page")
    if result.store is not None:
        common.wrote(result.store, f"experience store, {result.recorded} measured rows")
    if fmt == "json":
        click.echo(dumps(doc))
        return
    for key, value in result.figures.items():
        click.echo(f"{key:36} {value if not isinstance(value, float) else round(value, 4)}")
