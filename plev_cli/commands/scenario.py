"""``plev scenario``: write generated problems (``evaluator/scenario.py``) to scale the shipped ones."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import click

from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.scenario import STARTS, Tour, tour_problem


@click.group("scenario")
def scenario() -> None:
    """Write generated problems for the shipped restaurant domain."""


@scenario.command("tour")
@click.option("--legs", "legs", type=int, required=True, metavar="K", help="How many drives the tour has (≥ 1).")
@click.option("--start", "start", default="counter2", show_default=True, metavar="|".join(STARTS),
              help="The counter the robot starts at (counter 2 is in the hallway: the first leg goes through a door).")
@click.option("--out", "out", type=click.Path(dir_okay=False), default=None, metavar="FILE",
              help="Write the problem here (default: standard output).")
def tour(legs: int, start: str, out: str | None) -> None:
    """A tour of K legs through the restaurant, in the shape of problems/tour_tables.lisp
    (54·3^(K-1) decompositions from counter 2).

    \b
    Examples:
      plev scenario tour --legs 24 --out tour24.lisp
      plev evaluate --problem tour24.lisp --estimate-unknown --metric parallel
    """
    text = tour_problem(Tour(legs, start))
    if out is None:
        click.echo(text, nl=False)
        return
    _write(Path(out), text)


def _write(path: Path, text: str) -> None:
    """Write atomically: the whole file or nothing (a temporary file beside it, fsynced, renamed)."""
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent if str(path.parent) else ".", prefix=f".{path.name}.")
    except OSError as e:
        raise DataError(f"cannot write the problem: {e.strerror}", Loc(str(path))) from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        raise DataError(f"cannot write the problem: {e.strerror}", Loc(str(path))) from None
