"""Execution logs: what an executor (our simulator, a real robot) reports it did, one row per action.

Format (docs/txx.md, "Execution logs"): ``operator,arguments,start,end,outcome[,duration][,run]``,
columns in any order.  ``outcome`` may be left out, for executors that log completed actions only:
every row is then a success, and the parsed log says so (``ParsedLog.notes``).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.durations.table import make_key, parse_arguments, parse_operator
from plev_cli.evaluator.files import MAX_SECONDS, Cell, CsvRow, finite_number, iter_csv_rows, read_csv_rows, seconds

OUTCOMES = ("success", "failure", "collision", "precondition")
LOG_COLUMNS = ("operator", "arguments")
LOG_OPTIONAL = ("start", "end", "outcome", "duration", "run")
AGREEMENT = 1e-3  # seconds: a given duration must agree with end - start to within this


@dataclass(frozen=True, slots=True)
class LogRow:
    """One executed action.  Give ``start`` and ``end`` (seconds on the run's clock) or ``duration``."""

    operator: str
    arguments: tuple[str, ...]
    outcome: str = "success"
    start: float | None = None
    end: float | None = None
    duration: float | None = None
    run: str | None = None

    @property
    def seconds(self) -> float | None:
        """How long the action took: end - start when timed, else the given duration."""
        if self.start is not None and self.end is not None:
            return self.end - self.start
        return self.duration


@dataclass(frozen=True, slots=True)
class ParsedLog:
    """A whole validated log: its rows, where each came from (``file:line``), and notes for the user."""

    rows: tuple[LogRow, ...]
    sources: tuple[str, ...]
    notes: tuple[str, ...]


def _parse_time(cell: Cell | None, what: str) -> float | None:
    if cell is None or not cell.value:
        return None
    return finite_number(cell, what)


def parse_outcome(cell: Cell) -> str:
    """One of OUTCOMES (case-insensitive), or a DataError at the cell."""
    outcome = cell.value.lower()
    if outcome not in OUTCOMES:
        raise DataError(f"outcome {cell.value!r} is not one of {', '.join(OUTCOMES)}", cell.loc)
    return outcome


def _timing(row: CsvRow) -> tuple[float | None, float | None]:
    """start and end: both or neither, finite, end ≥ start, and end − start a finite number."""
    start_cell, end_cell = row.get("start"), row.get("end")
    if start_cell is None or end_cell is None:  # the two columns come together (_check_columns)
        return None, None
    start, end = _parse_time(start_cell, "start"), _parse_time(end_cell, "end")
    if (start is None) != (end is None):
        missing = end_cell if end is None else start_cell
        raise DataError("start and end must be given together", missing.loc)
    if start is None or end is None:
        return None, None
    if end < start:
        raise DataError(f"end {end_cell.value} is before start {start_cell.value}", end_cell.loc)
    if not math.isfinite(end - start):
        raise DataError(f"end - start ({end_cell.value} - {start_cell.value}) is not a finite number of seconds",
                        end_cell.loc)
    if end - start > MAX_SECONDS:
        raise DataError(f"end - start ({end_cell.value} - {start_cell.value}) is more than plev's bound of "
                        f"{MAX_SECONDS:g} s for one action", end_cell.loc)
    return start, end


def _log_row(row: CsvRow) -> LogRow:
    start, end = _timing(row)
    dur_cell = row.get("duration")
    duration = seconds(dur_cell, "duration") if dur_cell is not None and dur_cell.value else None
    if dur_cell is not None and duration is not None and start is not None and end is not None \
            and abs((end - start) - duration) > AGREEMENT:
        raise DataError(f"duration {dur_cell.value} disagrees with end - start = {end - start:g}", dur_cell.loc)
    outcome_cell = row.get("outcome")
    outcome = parse_outcome(outcome_cell) if outcome_cell is not None else "success"
    if outcome == "success" and start is None and duration is None:
        timing_cell = row.get("start") or row.get("duration") or row.cells["arguments"]
        raise DataError("a success row needs start and end, or duration", timing_cell.loc)
    run_cell = row.get("run")
    run = run_cell.value if run_cell is not None and run_cell.value else None
    return LogRow(parse_operator(row.cells["operator"]), parse_arguments(row.cells["arguments"]), outcome,
                  start, end, duration, run)


def _check_columns(path: str, rows: list[CsvRow]) -> None:
    """start and end come as a pair of columns; a log without them needs a duration column."""
    if not rows:
        return
    columns = set(rows[0].cells)
    if ("start" in columns) != ("end" in columns):
        raise DataError("the columns start and end come together", Loc(path, 1, 1))
    if "start" not in columns and "duration" not in columns:
        raise DataError("missing column 'start' (with 'end') or 'duration': a log needs timing", Loc(path, 1, 1))


class LogStream:
    """A log's validated rows with their ``file:line``, read as they are taken (a million-row log in
    constant memory) and read afresh each time it is iterated.  ``notes`` is known once the first row
    was read."""

    def __init__(self, path: str | Path) -> None:
        self.path, self.name = path, str(path)
        self.notes: tuple[str, ...] = ()

    def __iter__(self) -> Iterator[tuple[LogRow, str]]:
        name, checked, count, outcome_column = self.name, False, 0, True
        for row in iter_csv_rows(self.path, LOG_COLUMNS, LOG_OPTIONAL):
            if not checked:
                _check_columns(name, [row])
                checked, outcome_column = True, "outcome" in row.cells
            count += 1
            yield _log_row(row), f"{name}:{row.line}"
        if not outcome_column:
            self.notes = (f"{name}:1:1: note: no outcome column: all {count} rows imported as successes",)


def parse_log(path: str | Path) -> ParsedLog:
    """Parse and validate a whole execution log.  Any bad cell: a DataError at its file:line:col."""
    name = str(path)
    table = read_csv_rows(path, LOG_COLUMNS, LOG_OPTIONAL)
    _check_columns(name, table)
    rows = tuple(_log_row(r) for r in table)
    notes: tuple[str, ...] = ()
    if table and "outcome" not in table[0].cells:
        notes = (f"{name}:1:1: note: no outcome column: all {len(rows)} rows imported as successes",)
    return ParsedLog(rows, tuple(f"{name}:{r.line}" for r in table), notes)


def read_log(path: str | Path) -> list[tuple[LogRow, str]]:
    """Parse and validate a whole execution log; each row with its ``file:line``."""
    parsed = parse_log(path)
    return list(zip(parsed.rows, parsed.sources))


def check_row(row: LogRow, loc: Loc) -> LogRow:
    """Validate and normalise a row handed to ``TxxStore.record``."""
    if not isinstance(row, LogRow):
        raise DataError(f"expected a LogRow, got {type(row).__name__}", loc)
    op, args = make_key(row.operator, row.arguments)
    parse_operator(Cell(op, loc))
    outcome = parse_outcome(Cell(str(row.outcome), loc))
    if (row.start is None) != (row.end is None):
        raise DataError("start and end must be given together", loc)
    for value in (row.start, row.end, row.duration):
        if value is not None and not (isinstance(value, (int, float)) and math.isfinite(value)):
            raise DataError(f"{value!r} is not a finite number", loc)
    if row.start is not None and row.end is not None:
        if row.end < row.start:
            raise DataError(f"end {row.end} is before start {row.start}", loc)
        if not math.isfinite(row.end - row.start):
            raise DataError(f"end - start ({row.end} - {row.start}) is not a finite number of seconds", loc)
    if row.duration is not None and row.duration < 0:
        raise DataError(f"duration {row.duration} is negative", loc)
    if row.duration is not None and row.start is not None and row.end is not None \
            and abs((row.end - row.start) - row.duration) > AGREEMENT:
        raise DataError(f"duration {row.duration} disagrees with end - start = {row.end - row.start:g}", loc)
    if outcome == "success" and row.seconds is None:
        raise DataError("a success row needs start and end, or duration", loc)
    return LogRow(op, args, outcome, row.start, row.end, row.duration, row.run)


def row_digests(rows: Iterable[LogRow]) -> list[str]:
    """The identity of each experience (:func:`iter_digests`), as a list."""
    return list(iter_digests(rows))


def iter_digests(rows: Iterable[LogRow]) -> Iterator[str]:
    """The identity of each experience (what makes re-imports idempotent; docs/txx.md).

    A timed row is identified by run, operator, arguments, outcome, start and end: the same event,
    whatever file it came from.  A row with only a duration has no time to tell two executions
    apart, so its identity also counts how many identical rows came before it in the batch.
    """
    seen: dict[str, int] = {}
    for r in rows:
        if r.start is not None:
            content: list[object] = ["timed", r.run, r.operator, list(r.arguments), r.outcome, r.start, r.end]
        else:
            content = ["untimed", r.run, r.operator, list(r.arguments), r.outcome, r.duration]
            base = json.dumps(content)
            content.append(seen.get(base, 0))
            seen[base] = seen.get(base, 0) + 1
        yield hashlib.sha256(json.dumps(content).encode()).hexdigest()
