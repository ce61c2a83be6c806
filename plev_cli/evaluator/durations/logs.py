"""Execution logs: what an executor (our simulator, a real robot) reports it did, one row per action.

Format (docs/txx.md, "Execution logs"): ``operator,arguments,start,end,outcome[,duration][,run]``,
columns in any order.  ``outcome`` may be left out, for executors that log completed actions only:
every row is then a success, and the parsed log says so (``ParsedLog.notes``).
"""

from __future__ import annotations

import math
import operator
import os
import pickle
import signal
import sys
import threading
import traceback
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.durations.table import OPERATORS_KEPT, make_key, operator_name, parse_arguments, parse_operator
from plev_cli.evaluator.files import MAX_SECONDS, Cell, Chunk, CsvRow, fifo_bytes, finite_number, open_csv, seconds

if sys.platform == "linux":   # the forked reader's pipe size (ReadAside), Linux only
    import fcntl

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


# What the store keeps of one row: operator, arguments (space-separated), outcome, start, end, seconds, run,
# repeat (:func:`iter_identities`), and the file and line it came from (the store's ``source``, ``file:line``).
Record = tuple[str, str, str, float | None, float | None, float | None, str | None, int, str, int | None]
Seen = dict[tuple[object, ...], int]   # the untimed rows of a batch so far, by content: how many of each
# A chunk of records column by column (ten sequences of one length, in Record's order): what the store
# inserts (``zip(*columns)``) and what the forked reader sends, without a tuple per row.
Columns = tuple[Sequence[Any], ...]


def as_columns(records: Sequence[Record]) -> Columns:
    """Records as columns."""
    return tuple(zip(*records))


class LogStream:
    """A log's rows as the store's records, validated as they are read, a chunk (:data:`Columns`) at a
    time: a million-row log in constant memory.  Read afresh each time it is iterated; ``notes`` is known
    once every row was read."""

    def __init__(self, path: str | Path) -> None:
        self.path, self.name = path, str(path)
        self.notes: tuple[str, ...] = ()
        self._data = fifo_bytes(path)  # a pipe (``txx import -``) is read once, then iterated from memory

    def records(self) -> list[Record]:
        """Every record of the log, as one list."""
        return [record for columns in self for record in zip(*columns)]

    def __iter__(self) -> Iterator[Columns]:
        count = 0
        seen: Seen = {}
        with open_csv(self.path, LOG_COLUMNS, LOG_OPTIONAL, self._data) as stream:
            plain = _PlainRows(stream.columns)
            checked = False   # the header's pairs of columns, checked when the first row is read
            for chunk in stream.chunks(CHUNK_ROWS):
                columns = plain.chunk(chunk, seen) if chunk.columns is not None else None
                if columns is None:
                    columns = as_columns(self._one_by_one(chunk, plain, seen,
                                                          None if checked else stream.header_locs))
                elif not checked:
                    _check_columns(self.name, stream.header_locs)
                if columns:
                    checked = True
                    count += len(columns[0])
                    yield columns
            if "outcome" not in stream.columns:
                self.notes = (no_outcome_note(self.name, count),)

    def _one_by_one(self, chunk: Chunk, plain: _PlainRows, seen: Seen,
                    unchecked: Mapping[str, Loc] | None) -> list[Record]:
        """A chunk's records, each read at once when plainly good, else cell by cell (a bad one raises its
        positioned error here); ``unchecked``: the header's cells, when its columns are still to be checked
        (at the first row)."""
        records: list[Record] = []
        width = len(chunk.header)
        for raw in chunk.records():
            one_line = len(raw.values) == width and raw.raw.count("\n") <= 1 and "\x00" not in raw.raw
            row = None if one_line else chunk.row(raw)
            if not one_line and row is None:
                continue   # a blank line
            if unchecked is not None:
                _check_columns(self.name, unchecked)
                unchecked = None
            record = plain.record(raw.values, self.name, raw.line, seen) if one_line else None
            if record is None:
                row = row or chunk.row(raw)
                assert row is not None
                record = make_record(_log_row(row), self.name, row.line, seen)
            records.append(record)
        return records


CHUNK_ROWS = 10_000   # records a log is read in at a time (a million-row log in constant memory)


class _PlainRows:
    """A log row read from its raw values at once when they are plainly good: a known operator, ASCII
    numbers in range, an outcome as written, text that JSON writes as it is.  Anything else (None) is
    read cell by cell, with positions, by :func:`_log_row`, which is where a bad row raises its error."""

    def __init__(self, columns: dict[str, int]) -> None:
        self.ops: dict[str, str | None] = {}   # raw operator text -> the operator, if plainly one
        self.op, self.args = columns["operator"], columns["arguments"]
        self.start, self.end = columns.get("start", -1), columns.get("end", -1)
        self.outcome, self.duration, self.run = (columns.get(c, -1) for c in ("outcome", "duration", "run"))

    def record(self, values: list[str], file: str, line: int, seen: Seen) -> Record | None:
        op = self.ops.get(values[self.op]) or self._operator(values[self.op])
        args = values[self.args]
        if op is None or not _plain_text(args):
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
        if run is not None and not _plain_text(run):
            return None
        text = " ".join(arguments)
        return (op, text, outcome, start, end, seconds, run, _repeat(op, text, outcome, start, duration, run, seen),
                file, line)

    def chunk(self, chunk: Chunk, seen: Seen) -> Columns | None:
        """A plain chunk's records at once, column by column, when every row is plainly good as
        :meth:`record` would read it (and to the same records); None if any is not (then row by row)."""
        columns = chunk.columns
        assert columns is not None
        n = len(columns[0])
        named = {text: self.ops.get(text) or self._operator(text) for text in set(columns[self.op])}
        if None in named.values() or not _plain_text("".join(columns[self.args])):
            return None
        operators = list(map(named.__getitem__, columns[self.op]))
        texts = _canonical_arguments(columns[self.args])
        if self.outcome >= 0:
            outcomes: Sequence[str] = columns[self.outcome]
            if not _OUTCOME_SET.issuperset(outcomes):
                return None
        else:
            outcomes = ("success",) * n
        timing = self._timing(columns, n)
        if timing is None:
            return None
        starts, ends, durations, spans = timing
        runs: Sequence[str | None] = (None,) * n
        if self.run >= 0:
            stripped = list(map(str.strip, columns[self.run]))
            if not _plain_text("".join(stripped)):
                return None
            runs = [r or None for r in stripped]
        if starts[0] is not None:
            repeats: Sequence[int] = (0,) * n
        else:
            repeats = list(map(_repeat, operators, texts, outcomes, starts, durations, runs, (seen,) * n))
        files = (chunk.name,) * n   # one object n times: the forked reader sends it once
        return operators, texts, outcomes, starts, ends, spans, runs, repeats, files, range(chunk.first, chunk.first + n)

    def _timing(self, columns: list[list[str]], n: int) -> tuple[Sequence[float | None], ...] | None:
        """Starts, ends, given durations and seconds of a chunk whose rows are all timed, or all untimed with
        a duration; None for anything else (a mix, a bad number)."""
        none: Sequence[float | None] = (None,) * n
        starts: Sequence[float | None] = none
        ends: Sequence[float | None] = none
        durations: Sequence[float | None] = none
        try:
            if self.start >= 0 and _all_given(columns[self.start], columns[self.end]):
                s, e = list(map(float, columns[self.start])), list(map(float, columns[self.end]))
                spans = list(map(operator.sub, e, s))
                if not (all(map(operator.le, s, e)) and all(map(_MAX.__ge__, spans))):   # nan and inf fail too
                    return None
                starts, ends = s, e
            elif self.start >= 0 and (any(columns[self.start]) or any(columns[self.end])):
                return None   # some rows timed, some not
            if self.duration >= 0 and any(columns[self.duration]):
                if not _all_given(columns[self.duration]):
                    return None
                given = list(map(float, columns[self.duration]))
                if not all(0.0 <= d <= MAX_SECONDS for d in given):
                    return None
                if starts is not none and not all(abs(t - d) <= AGREEMENT for t, d in zip(spans, given)):
                    return None
                durations = given
        except ValueError:
            return None
        if starts is not none:
            return starts, ends, durations, spans
        if durations is none:
            return None   # untimed: only failures may lack a duration, and the row-by-row reading says so
        return starts, ends, durations, durations

    def _operator(self, text: str) -> str | None:
        op = operator_name(text.strip())
        if op is not None and not _plain_text(op):
            op = None
        if len(self.ops) < OPERATORS_KEPT:
            self.ops[text] = op
        return op


_OUTCOME_TEXT = {o: o for o in OUTCOMES}
_OUTCOME_SET = frozenset(OUTCOMES)
_MAX = float(MAX_SECONDS)


def _canonical_arguments(cells: list[str]) -> Sequence[str]:
    """A column of (plainly good: printable ASCII) argument cells as the store writes them: upper case,
    separated by one space.  Cells already written so are kept as they are."""
    joined = "\n".join(cells)
    if joined == joined.upper() and "  " not in joined and " \n" not in joined and "\n " not in joined \
            and not joined.startswith(" ") and not joined.endswith(" "):
        return cells
    return list(map(" ".join, map(str.split, map(str.upper, cells))))


def _all_given(*columns: list[str]) -> bool:
    """Every cell of these columns has a value, in ASCII (``float`` also reads other Unicode digits)."""
    return all("" not in c and "".join(c).isascii() for c in columns)


def _plain_text(text: str) -> bool:
    """True for printable ASCII without ``"`` or ``\\``: the text the fast readings take as it is (anything
    else is read cell by cell)."""
    return text.isascii() and text.isprintable() and '"' not in text and "\\" not in text


def _repeat(op: str, arguments: str, outcome: str, start: float | None, duration: float | None, run: str | None,
            seen: Seen) -> int:
    """How many rows of the batch so far are this untimed row's equal (:func:`iter_identities`); 0 when timed."""
    if start is not None:
        return 0
    key = (run, op, arguments, outcome, duration)
    count = seen.get(key, 0)
    seen[key] = count + 1
    return count


def make_record(row: LogRow, file: str, line: int | None, seen: Seen) -> Record:
    """What the store keeps of a validated row (``seen``: the untimed rows' counts so far, :func:`iter_identities`)."""
    text = " ".join(row.arguments)
    return (row.operator, text, row.outcome, row.start, row.end, row.seconds, row.run,
            _repeat(row.operator, text, row.outcome, row.start, row.duration, row.run, seen), file, line)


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


Identity = tuple[str, str, str, str | None, float | None, float | None, float | None, int]


def row_identities(rows: Iterable[LogRow]) -> list[Identity]:
    """The identity of each experience (:func:`iter_identities`), as a list."""
    return list(iter_identities(rows))


def iter_identities(rows: Iterable[LogRow]) -> Iterator[Identity]:
    """The identity of each experience, what makes re-imports idempotent (docs/txx.md): the store's unique
    index on the same columns (storedb.SCHEMA) keeps one row per identity.

    A timed row is identified by run, operator, arguments, outcome, start and end: the same event,
    whatever file it came from.  A row with only a duration has no time to tell two executions
    apart, so its identity also counts how many identical rows came before it in the batch (``repeat``).
    """
    seen: Seen = {}
    for r in rows:
        text = " ".join(r.arguments)
        yield (r.operator, text, r.outcome, r.run, r.start, r.end, r.seconds,
               _repeat(r.operator, text, r.outcome, r.start, r.duration, r.run, seen))


class ReadAside:
    """A :class:`LogStream` read and validated by a child process, forked for each iteration, while this
    process stores the chunk before: an import's two halves on two cores.  Where a fork is not safe (not
    Linux, or other threads running, whose locks a child would inherit) the stream is read here.  The
    child's DataError is raised here, positioned the same; a child that died is a RuntimeError."""

    def __init__(self, log: LogStream) -> None:
        self.log = log

    def __iter__(self) -> Iterator[Columns]:
        if sys.platform != "linux" or threading.active_count() > 1:
            yield from self.log
            return
        read_end, write_end = os.pipe()
        try:   # room in the pipe for a whole chunk: the child goes on reading while this one inserts
            fcntl.fcntl(write_end, fcntl.F_SETPIPE_SZ, _PIPE_BUFFER)
        except OSError:   # above /proc/sys/fs/pipe-max-size: the default size works, with less overlap
            pass
        pid = os.fork()
        if pid == 0:   # the child: read, send, and leave without running anything of the parent's
            os.close(read_end)
            os._exit(_send_chunks(self.log, write_end))
        os.close(write_end)
        try:
            with os.fdopen(read_end, "rb", buffering=_PIPE_BUFFER) as pipe:
                yield from self._received(pipe)
        finally:
            _reap(pid)

    def _received(self, pipe: IO[bytes]) -> Iterator[Columns]:
        while True:
            try:
                kind, value = pickle.load(pipe)
            except EOFError:
                raise RuntimeError("the process reading the log died") from None
            if kind == "chunk":
                yield value
            elif kind == "done":
                self.log.notes = value
                return
            elif kind == "error":
                message, file, line, col = value
                raise DataError(message, Loc(file, line, col))
            else:
                raise RuntimeError(f"the process reading the log failed:\n{value}")


_PIPE_BUFFER = 1 << 20


def _send_chunks(log: LogStream, fd: int) -> int:
    """The child's work: every chunk of ``log`` into the pipe ``fd``, then its notes, or the error that
    stopped it.  The exit status: 0, or 1 if even that could not be said (the parent is gone)."""
    try:
        with os.fdopen(fd, "wb", buffering=_PIPE_BUFFER) as out:
            try:
                for chunk in log:
                    pickle.dump(("chunk", chunk), out, pickle.HIGHEST_PROTOCOL)
                    out.flush()   # the whole chunk into the pipe now, not when the next one fills the buffer
                pickle.dump(("done", log.notes), out)
            except DataError as e:
                where = e.loc or Loc(log.name)
                pickle.dump(("error", (e.message, where.file, where.line, where.col)), out)
            except Exception:   # a bug: its traceback goes to the parent, which raises it
                pickle.dump(("crash", traceback.format_exc()), out)
        return 0
    except BaseException:   # the parent closed the pipe (killed, or stopped early), or Ctrl-C
        return 1


def _reap(pid: int) -> None:
    """Stop the child if it is still running (the parent stopped early) and collect it."""
    try:
        if os.waitpid(pid, os.WNOHANG) == (0, 0):
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
    except ChildProcessError:
        pass
