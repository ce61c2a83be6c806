"""``plev txx``: the Temporal Experience Extractor's store (thesis chapter 4, docs/txx.md)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table

from plev_cli.evaluator.durations import ActionStats, ImportReport, TxxStore, default_store_path
from plev_cli.commands.options import format_option, store_option

output_option = click.option(
    "-o", "--output", "output", default=None, type=click.Path(dir_okay=False), metavar="FILE",
    help="Write here (replaced atomically) instead of standard output.",
)


def _store(path: str | None, create: bool) -> TxxStore:
    return TxxStore(Path(path) if path else default_store_path(), create=create)


@click.group("txx")
def txx():
    """The TXX experience store: learned action durations (thesis Algorithm 1).

    The store keeps every imported duration; each action's estimate is the mean of its
    50 newest successful durations after dropping those more than one (population)
    standard deviation from their mean.  Default store: $PLEV_STORE, else
    durations/experience.sqlite.  Log format: docs/txx.md.

    \b
    Examples:
      plev txx import runs/door.csv --store exp.sqlite
      plev txx show --store exp.sqlite
      plev txx export --store exp.sqlite -o learned.csv
      plev evaluate --problem door --durations learned.csv
    """


@txx.command("import")
@click.argument("log", metavar="LOG.csv")
@store_option
@format_option
def import_cmd(log: str, store: str | None, fmt: str):
    """Import an execution log (operator,arguments,start,end,outcome[,duration][,run]).

    One transaction: a bad row anywhere means nothing is imported.  Importing the same
    log again adds nothing.

    \b
    Example:
      plev txx import runs/door.csv --store exp.sqlite
    """
    txx_store = _store(store, create=True)
    report = txx_store.import_log(log)
    if fmt == "json":
        click.echo(json.dumps({"store": str(txx_store.path), **report.to_json()}, indent=2))
    else:
        click.echo(_import_summary(report, txx_store.path))


def _import_summary(report: ImportReport, store: Path) -> str:
    others = ", ".join(f"{o} {n}" for o, n in report.outcomes if o != "success" and n)
    return (f"{report.source}: {report.rows} rows, {report.durations_added} new durations, "
            f"{report.added - report.durations_added} new unsuccessful rows"
            f"{f' ({others} in the log)' if others else ''}, {report.duplicates} already stored"
            f" -> {store}")


@txx.command("show")
@store_option
@format_option
def show_cmd(store: str | None, fmt: str):
    """Per action: n kept, mean, std, filtered out, window (newest 50), stored, failed.

    \b
    Example:
      plev txx show --store exp.sqlite --format json
    """
    txx_store = _store(store, create=False)
    stats = txx_store.stats()
    if fmt == "json":
        click.echo(json.dumps({"store": str(txx_store.path), "window": 50,
                               "actions": [s.to_json() for s in stats]}, indent=2))
        return
    console = Console(highlight=False)
    if not console.is_terminal:
        console = Console(highlight=False, width=132)  # files and pipes: don't squeeze to 80 columns
    console.print(_stats_table(stats, txx_store.path))


def _stats_table(stats: list[ActionStats], store: Path) -> Table:
    table = Table(title=f"TXX store {store}", title_justify="left")
    table.add_column("action", overflow="fold", min_width=32)
    for name in ("n", "mean", "std", "filtered out", "window", "stored", "failed"):
        table.add_column(name, justify="right")
    for s in stats:
        failed = sum(n for _, n in s.unsuccessful)
        table.add_row(" ".join((s.operator,) + s.arguments), str(s.kept), _seconds(s.mean), _seconds(s.std),
                      str(s.filtered), str(s.window), str(s.stored), str(failed))
    if not stats:
        table.caption = "no durations stored yet"
    return table


def _seconds(x: float | None) -> str:
    return "-" if x is None else f"{x:.12g}"


@txx.command("export")
@store_option
@output_option
def export_cmd(store: str | None, output: str | None):
    """Write the store's estimates as a durations CSV (operator,arguments,mean,std,n),
    readable by --durations.

    \b
    Example:
      plev txx export --store exp.sqlite -o learned.csv
    """
    txx_store = _store(store, create=False)
    if output is None:
        txx_store.export(sys.stdout)
    else:
        rows = txx_store.export(output)
        click.echo(f"{rows} actions -> {output}", err=True)

