"""Execution logs: what an executor (our simulator, a real robot) reports it did, one row per action.

Format (docs/txx.md, "Execution logs"): ``operator,arguments,start,end,outcome[,duration][,run]``,
columns in any order.  ``outcome`` may be left out, for executors that log completed actions only:
every row is then a success, and the parsed log says so (``ParsedLog.notes``).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.durations.table import OPERATORS_KEPT, make_key, operator_name, parse_arguments, parse_operator
from plev_cli.evaluator.files import MAX_SECONDS, Cell, CsvRow, fifo_bytes, finite_number, open_csv, seconds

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


def _check_columns(path: str, columns: Mapping[str, Loc]) -> None:
    """start and end come as a pair of columns (the one given alone is the error, at its header cell); a
    log without them needs a duration column (an error about the whole file: no cell to point at)."""
    for given, partner in (("start", "end"), ("end", "start")):
        if given in columns and partner not in columns:
            raise DataError(f"column {given!r} without {partner!r}: the columns start and end come together",
                            columns[given])
    if "start" not in columns and "duration" not in columns:
        raise DataError("missing column 'start' (with 'end') or 'duration': a log needs timing", Loc(path))


def no_outcome_note(name: str, rows: int) -> str:
    """The note for a log without an outcome column: about the whole file, so without a position."""
    return f"{name}: note: no outcome column: all {rows} rows imported as successes"


# What the store keeps of one row: digest, operator, arguments (space-separated), outcome, start, end,
# seconds, run, source (``file:line``).
Record = tuple[str, str, str, str, float | None, float | None, float | None, str | None, str]


class LogStream:
    """A log's rows as the store's records, validated as they are read (a million-row log in constant
    memory) and read afresh each time it is iterated.  ``notes`` is known once every row was read."""

    def __init__(self, path: str | Path) -> None:
        self.path, self.name = path, str(path)
        self.notes: tuple[str, ...] = ()
        self._data = fifo_bytes(path)  # a pipe (``txx import -``) is read once, then iterated from memory

    def __iter__(self) -> Iterator[Record]:
        name, checked, count = self.name, False, 0
        seen: dict[str, int] = {}
        with open_csv(self.path, LOG_COLUMNS, LOG_OPTIONAL, self._data) as stream:
            plain, width, reader = _PlainRows(stream.columns), len(stream.header), stream.reader
            for values in stream:
                record = None
                if values is not None and len(values) == width:
                    if not checked:
                        _check_columns(name, stream.header_locs)
                        checked = True
                    record = plain.record(values, f"{name}:{reader.line_num}", seen)
                if record is None:
                    row = stream.row()
                    if row is None:
                        continue
                    if not checked:
                        _check_columns(name, stream.header_locs)
                        checked = True
                    record = make_record(_log_row(row), f"{name}:{row.line}", seen)
                count += 1
                yield record
            if "outcome" not in stream.columns:
                self.notes = (no_outcome_note(name, count),)


class _PlainRows:
    """A log row read from its raw values at once when they are plainly good: a known operator, ASCII
    numbers in range, an outcome as written, text that JSON writes as it is.  Anything else (None) is
    read cell by cell, with positions, by :func:`_log_row`, which is where a bad row raises its error."""

    def __init__(self, columns: dict[str, int]) -> None:
        self.ops: dict[str, str | None] = {}   # raw operator text -> the operator, if plainly one
        self.op, self.args = columns["operator"], columns["arguments"]
        self.start, self.end = columns.get("start", -1), columns.get("end", -1)
        self.outcome, self.duration, self.run = (columns.get(c, -1) for c in ("outcome", "duration", "run"))

    def record(self, values: list[str], source: str, seen: dict[str, int]) -> Record | None:
        op = self.ops.get(values[self.op]) or self._operator(values[self.op])
        args = values[self.args]
        if op is None or not _plain_json(args):
            return None
        arguments = args.upper().split()
        outcome = _OUTCOME_TEXT.get(values[self.outcome], None) if self.outcome >= 0 else "success"
        if outcome is None:
            return None
        start: float | None = None
        end: float | None = None
        duration: float | None = None
        try:
            if self.start >= 0:
                s, e = values[self.start], values[self.end]
                if s or e:
                    if not (s.isascii() and e.isascii()):
                        return None
                    start, end = float(s), float(e)
                    if not (start <= end and end - start <= MAX_SECONDS):   # nan and inf fail these too
                        return None
            if self.duration >= 0 and values[self.duration]:
                d = values[self.duration]
                duration = float(d) if d.isascii() else -1.0
                if not 0.0 <= duration <= MAX_SECONDS:
                    return None
        except ValueError:
            return None
        seconds = duration if start is None or end is None else end - start
        if start is not None and seconds is not None and duration is not None and abs(seconds - duration) > AGREEMENT:
            return None
        if seconds is None and outcome == "success":
            return None
        run = values[self.run].strip() or None if self.run >= 0 else None
        if run is not None and not _plain_json(run):
            return None
        digest = _plain_digest(op, arguments, outcome, start, end, duration, run, seen)
        return (digest, op, " ".join(arguments), outcome, start, end, seconds, run, source)

    def _operator(self, text: str) -> str | None:
        op = operator_name(text.strip())
        if op is not None and not _plain_json(op):
            op = None
        if len(self.ops) < OPERATORS_KEPT:
            self.ops[text] = op
        return op


_OUTCOME_TEXT = {o: o for o in OUTCOMES}


def _plain_json(text: str) -> bool:
    """True if ``json.dumps`` writes ``text`` as it is between quotes (printable ASCII, no ``"`` or ``\\``)."""
    return text.isascii() and text.isprintable() and '"' not in text and "\\" not in text


def _plain_digest(op: str, args: list[str], outcome: str, start: float | None, end: float | None,
                  duration: float | None, run: str | None, seen: dict[str, int]) -> str:
    """:func:`_digest` of a row whose text JSON writes as it is, formatted directly: the same text
    ``json.dumps`` makes (its separators, floats as ``repr``), so the same digest."""
    quoted_run = "null" if run is None else f'"{run}"'
    quoted_args = '["' + '", "'.join(args) + '"]' if args else "[]"
    if start is not None:
        text = f'["timed", {quoted_run}, "{op}", {quoted_args}, "{outcome}", {start!r}, {end!r}]'
    else:
        base = f'["untimed", {quoted_run}, "{op}", {quoted_args}, "{outcome}", ' \
               f'{"null" if duration is None else repr(duration)}]'
        count = seen.get(base, 0)
        seen[base] = count + 1
        text = f"{base[:-1]}, {count}]"
    return hashlib.sha256(text.encode()).hexdigest()


def make_record(row: LogRow, source: str, seen: dict[str, int]) -> Record:
    """What the store keeps of a validated row (``seen``: the untimed rows' counts so far, :func:`iter_digests`)."""
    return (_digest(row, seen), row.operator, " ".join(row.arguments), row.outcome, row.start, row.end,
            row.seconds, row.run, source)


def parse_log(path: str | Path) -> ParsedLog:
    """Parse and validate a whole execution log.  Any bad cell: a DataError at its file:line:col."""
    name = str(path)
    with open_csv(path, LOG_COLUMNS, LOG_OPTIONAL) as stream:
        table = [row for row in (stream.row() for _ in stream) if row is not None]
        if table:
            _check_columns(name, stream.header_locs)
    rows = tuple(_log_row(r) for r in table)
    notes: tuple[str, ...] = ()
    if table and "outcome" not in table[0].cells:
        notes = (no_outcome_note(name, len(rows)),)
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
        yield _digest(r, seen)


def _digest(r: LogRow, seen: dict[str, int]) -> str:
    """One row's identity (:func:`iter_digests`); ``seen`` counts the untimed rows so far."""
    if r.start is not None:
        content: list[object] = ["timed", r.run, r.operator, list(r.arguments), r.outcome, r.start, r.end]
    else:
        content = ["untimed", r.run, r.operator, list(r.arguments), r.outcome, r.duration]
        base = json.dumps(content)
        content.append(seen.get(base, 0))
        seen[base] = seen.get(base, 0) + 1
    return hashlib.sha256(json.dumps(content).encode()).hexdigest()
