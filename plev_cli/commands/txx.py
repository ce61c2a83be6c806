"""``plev txx``: the Temporal Experience Extractor's store (thesis chapter 4, docs/txx.md)."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import click
from rich.console import Console

from plev_cli import api
from plev_cli.commands import common
from plev_cli.commands.options import format_option, store_option
from plev_cli.render.store import stats_table

PIPE_WIDTH = 132  # text written to a file or pipe (no terminal to fit, COLUMNS unset): one line per action

output_option = click.option(
    "--out", "-o", "--output", "output", default=None, type=click.Path(dir_okay=False), metavar="FILE.csv",
    help="Write here instead of standard output (a file is replaced atomically, a device or FIFO written in "
    "place; -o and --output: the same).",
)
STDIN = "-"  # a log argument that means standard input


@click.group("txx")
def txx() -> None:
    """The TXX experience store: learned action durations (thesis Algorithm 1).

    The store keeps every imported duration; each action's estimate is the mean of its
    50 newest successful durations after dropping those more than one (population)
    standard deviation from their mean.  Default store: $PLEV_STORE, else
    experience.sqlite in your data directory (~/.local/share/plev on Linux).
    Log format: `plev docs txx`.

    \b
    Examples:
      plev txx import run.csv
      plev txx show
      plev txx export --out learned.csv
      plev txx remove --run door/seed0/run3/plan8
      plev evaluate --problem door --durations learned.csv
    """


@txx.command("import")
@click.argument("logs", metavar="LOG.csv...", nargs=-1, required=True)
@store_option
@format_option
def import_cmd(logs: tuple[str, ...], store: str | None, fmt: str) -> None:
    """Import execution logs (operator,arguments,start,end,outcome[,duration][,run]).

    One transaction per log: a bad row anywhere in a log means nothing of it is imported (and
    the logs after it are not read).  Importing the same log again adds nothing.  A log without
    an outcome column is taken as completed actions: every row is imported as a success (the
    summary says so).  '-' reads a log from standard input.

    \b
    Examples:
      plev txx import run.csv --store exp.sqlite
    """
    docs = []
    for log in logs:
        imported = api.txx_import("/dev/stdin" if log == STDIN else log, store)
        report = imported.report
        if fmt == "json":
            docs.append({"store": str(imported.store), **report.to_json()})
        else:
            click.echo(_import_summary(report, imported.store))
        for line in report.notes:   # what plev assumed about the log: on stderr in both formats, unless -q
            common.warn(line)
        if report.added:   # the one line for every file written, as execute's and learn's for the store
            common.wrote(imported.store, f"experience store, {report.added} new rows from {report.source}")
    if fmt == "json":
        click.echo(json.dumps(docs[0] if len(docs) == 1 else docs, indent=2))


def _import_summary(report: api.ImportReport, store: Path) -> str:
    others = ", ".join(f"{o} {n}" for o, n in report.outcomes if o != "success" and n)
    return (f"{report.source}: {report.rows} rows, {report.durations_added} new durations, "
            f"{report.added - report.durations_added} new unsuccessful rows"
            f"{f' ({others} in the log)' if others else ''}, {report.duplicates} already stored"
            f" -> {store}")


@txx.command("show")
@store_option
@format_option
def show_cmd(store: str | None, fmt: str) -> None:
    """Per action: n kept, mean, std, filtered out, window (newest 50), stored, failed.

    The first line names the store read.

    \b
    Example:
      plev txx show --store exp.sqlite --format json
    """
    shown = api.txx_show(store)
    stats = list(shown.actions)
    if fmt == "json":
        click.echo(json.dumps({"store": str(shown.store), "window": api.WINDOW,
                               "actions": [s.to_json() for s in stats]}, indent=2))
        return
    console = Console(highlight=False, markup=False, emoji=False)
    if not console.is_terminal and "COLUMNS" not in os.environ:
        console = Console(highlight=False, markup=False, emoji=False, width=PIPE_WIDTH)
    console.print(f"TXX store {shown.store}", soft_wrap=True)
    console.print(stats_table(stats))


@txx.command("export")
@store_option
@output_option
def export_cmd(store: str | None, output: str | None) -> None:
    """Write the store's estimates as a durations CSV (operator,arguments,mean,std,n),
    readable by --durations.  Numbers are rounded to 12 significant digits.

    \b
    Example:
      plev txx export --store exp.sqlite --out learned.csv
    """
    if output is None:
        api.txx_export(sys.stdout, store)
    else:
        rows = api.txx_export(output, store)
        common.wrote(output, f"durations CSV, {rows} actions")


def _action(text: str) -> api.Key:
    words = text.split()
    if not words or not words[0].startswith("!"):
        raise click.BadParameter(f"{text!r} is not an action like '!MOVE_TORSO TORSODOWNPOSTURE'",
                                 param_hint="--action")
    return api.action_key(words[0], words[1:])


@txx.command("remove")
@click.option("--id", "ids", type=int, multiple=True, metavar="ID", help="A row id (repeatable).")
@click.option("--run", "runs", multiple=True, metavar="RUN", help="Every row of a run (repeatable).")
@click.option("--action", "actions", multiple=True, metavar="'!OP ARGS'",
              help="Every row of an action, operator and all its arguments (repeatable).")
@store_option
@format_option
def remove_cmd(ids: tuple[int, ...], runs: tuple[str, ...], actions: tuple[str, ...], store: str | None,
               fmt: str) -> None:
    """Delete rows from the store: those matching every kind given (any value within a kind),
    in one transaction.  Importing their log again brings them back.

    \b
    Examples:
      plev txx remove --id 17
      plev txx remove --action '!MOVE_TORSO TORSODOWNPOSTURE' --run door/seed0/run1/plan8
    """
    if not (ids or runs or actions):
        raise click.UsageError("say which rows to remove: --id, --run or --action")
    keys = tuple(_action(a) for a in actions)
    path, removed = api.txx_remove(store, ids=ids, runs=runs, actions=keys)
    if fmt == "json":
        click.echo(json.dumps({"store": str(path), "removed": removed}, indent=2))
    else:
        click.echo(f"{removed} rows removed from {path}")
