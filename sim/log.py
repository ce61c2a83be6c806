"""The execution log: one CSV row per executed action, the format ``plev txx import`` reads
(docs/txx.md): ``operator,arguments,start,end,outcome,duration,run``; arguments space-separated upper case."""

from __future__ import annotations

import csv
import io
import os
import tempfile
from pathlib import Path
from typing import Iterable, Sequence

from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.durations import LogRow

from .executor import ActionRecord

HEADER = ("operator", "arguments", "start", "end", "outcome", "duration", "run")


DECIMALS = 3  # times are logged to the millisecond


def _t(x: float) -> str:
    return f"{x:.{DECIMALS}f}"


def rows(records: Iterable[ActionRecord], run: str) -> list[tuple[str, ...]]:
    """CSV rows of one run's records (in the order given)."""
    return [(r.operator, " ".join(r.arguments), _t(r.start), _t(r.end), r.outcome, _t(r.end - r.start), run)
            for r in records]


def experience(records: Iterable[ActionRecord], run: str) -> list[LogRow]:
    """The same rows as :func:`rows`, for the TXX store: times rounded as the log writes them (Python's
    ``round`` and ``format`` round the same way), so importing the log later stores exactly these."""
    return [LogRow(r.operator, tuple(r.arguments), r.outcome, round(r.start, DECIMALS), round(r.end, DECIMALS),
                   None, run) for r in records]


def render(all_rows: Sequence[tuple[str, ...]]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(HEADER)
    writer.writerows(all_rows)
    return buf.getvalue()


def write(path, all_rows: Sequence[tuple[str, ...]]) -> None:
    """Write the whole log at once (a temporary file renamed into place: never half a log)."""
    path = Path(path)
    text = render(all_rows)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent if str(path.parent) else ".", prefix=f".{path.name}.",
                                   suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        os.replace(tmp, path)
        tmp = None
    except OSError as e:
        raise DataError(f"cannot write the log: {e.strerror or e}", Loc(str(path))) from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
