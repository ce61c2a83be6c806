"""``plev scenario``: write generated problems (``evaluator/tours.py``) to scale the shipped ones."""

from __future__ import annotations

import click

from plev_cli import api
from plev_cli.commands import common


@click.group("scenario")
def scenario() -> None:
    """Write generated problems for the shipped restaurant domain."""


@scenario.command("tour")
@click.option("--legs", "legs", type=int, required=True, metavar="K", help="How many drives the tour has (≥ 1).")
@click.option("--start", "start", default="counter2", show_default=True, metavar="|".join(api.TOUR_STARTS),
              help="The counter the robot starts at (counter 2 is in the hallway: the first leg goes through a door).")
@click.option("--out", "out", type=click.Path(dir_okay=False), default=None, metavar="FILE",
              help="Write the problem here (default: standard output).")
def tour(legs: int, start: str, out: str | None) -> None:
    """A tour of K legs through the restaurant, in the shape of problems/tour_tables.lisp
    (54·3^(K-1) decompositions from counter 2).  Then `plev evaluate --problem tour24.lisp
    --estimate-unknown` chooses its fastest plan.

    \b
    Examples:
      plev scenario tour --legs 24 --out tour24.lisp
      plev scenario tour --legs 8 --start counter1
    """
    text = api.tour(legs, start, out)
    if out is None:
        click.echo(text, nl=False)
    else:
        common.wrote(out, f"problem, a tour of {legs} legs")
