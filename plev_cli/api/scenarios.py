"""``plev scenario`` as a function: generated tours that scale the shipped problems
(``evaluator/tours.py``).  Apart from ``catalogue`` so that ``plev problems`` loads neither the tours nor
the file writer."""

from __future__ import annotations

from pathlib import Path
from typing import IO

from plev_cli.evaluator.files import write_atomically
from plev_cli.evaluator.tours import STARTS, Tour, tour_problem

TOUR_STARTS = STARTS  # the counters a tour may start at

__all__ = ["TOUR_STARTS", "tour"]


def tour(legs: int, start: str = "counter2", out: str | Path | None = None) -> str:
    """A problem touring ``legs`` tables of the shipped restaurant from counter ``start`` (the shape of
    problems/tour_tables.lisp, 54·3^(legs-1) decompositions from counter 2), as text; written whole or not
    at all to ``out`` when given.  A bad ``legs`` or ``start`` raises :class:`plev_cli.errors.PlevError`."""
    text = tour_problem(Tour(legs, start))

    def write(stream: IO[str]) -> None:
        stream.write(text)

    if out is not None:
        write_atomically(Path(out), write)
    return text
