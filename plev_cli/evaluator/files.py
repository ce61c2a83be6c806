"""Reading and writing plev's data files: UTF-8 text, headed CSV files whose every cell keeps its
``file:line:col``, numbers written so they read back, and the one output writer (atomic for a regular file: fsync, then rename; in place for a device or FIFO).

Lines end only at ``\\n`` or ``\\r\\n``: U+2028, U+0085 or a form feed inside a cell stay in the cell,
and a quoted cell may hold a newline (RFC 4180).  Parsing is the stdlib ``csv`` module's; this module
only adds the positions, so that every complaint can point at the cell it is about.
"""

from __future__ import annotations

import csv
import errno
import io
import math
import os
import re
import stat
import tempfile
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from itertools import islice, repeat
from pathlib import Path
from types import MappingProxyType
from typing import IO, Any

from plev_cli.errors import DataError, Loc
from plev_cli.shop2.inputs import InputRefused, open_input, read_input, read_input_text

MEASUREMENT_DIGITS = 12  # significant digits kept of a measured value (float noise sits near the 16th)

# Where a cell starts: a quoted cell runs to its closing quote ("" is an escaped quote), any other
# cell to the next comma.  Used only to locate cells; their values come from ``csv``.
_OPEN_QUOTE = "unexpected end of data"   # csv's words for data that ends inside a quoted cell
_CELL_SPAN = re.compile(r'"(?:[^"]|"")*"|[^,]*', re.S)


def read_text(path: str | Path) -> str:
    """A file's UTF-8 text, line ends untranslated (a lone \\r stays a \\r), or a DataError naming the
    file (no position) and saying why it cannot be read."""
    with _read_errors(Loc(str(path))):
        return read_input_text(path)


@contextmanager
def _read_errors(where: Loc) -> Iterator[None]:
    """Why a file cannot be read (refused, missing, a directory, not UTF-8, an OS error), as a DataError."""
    try:
        yield
    except InputRefused as e:
        raise DataError(str(e), where) from None
    except FileNotFoundError:
        raise DataError("no such file", where) from None
    except IsADirectoryError:
        raise DataError("is a directory, not a file", where) from None
    except UnicodeDecodeError as e:
        raise DataError(f"not UTF-8 text ({e.reason})", where) from None
    except OSError as e:
        raise DataError(f"cannot read: {e.strerror}", where) from None


# --------------------------------------------------------------------------- CSV with positions


@dataclass(frozen=True, slots=True)
class Cell:
    """One CSV value (surrounding spaces stripped) with the position of its first character."""

    value: str
    loc: Loc


@dataclass(frozen=True, slots=True)
class CsvRow:
    """One data record: its cells by (lower-case) column name, and the line it starts on."""

    cells: Mapping[str, Cell]
    line: int

    def get(self, name: str) -> Cell | None:
        """The cell of an optional column, None when the file has no such column."""
        return self.cells.get(name)


@dataclass(frozen=True, slots=True)
class _Record:
    """A record as ``csv`` parsed it, with its raw text and first line number."""

    values: list[str]
    raw: str
    line: int


def _remember(lines: Iterable[str], taken: list[str]) -> Iterator[str]:
    """The physical lines of a text (ending only at ``\\n``), each also put in ``taken`` as ``csv`` pulls it."""
    for line in lines:
        taken.append(line)
        yield line


def _cell_starts(raw: str, count: int) -> list[int]:
    """Offsets in ``raw`` at which each of ``count`` cells starts."""
    starts, pos = [], 0
    body = raw[:-2] if raw.endswith("\r\n") else raw[:-1] if raw.endswith("\n") else raw
    for _ in range(count):
        starts.append(min(pos, len(body)))
        match = _CELL_SPAN.match(body, min(pos, len(body)))
        pos = (match.end() if match else pos) + 1
    return starts


def _lone_carriage_return(raw: str) -> int | None:
    """The offset of a ``\r`` that is neither part of the ``\r\n`` line end nor inside a quoted cell
    (``csv`` would end the record there, but only ``\n`` and ``\r\n`` end a line)."""
    body = raw[:-2] if raw.endswith("\r\n") else raw[:-1] if raw.endswith("\n") else raw
    pos = 0
    while pos <= len(body):
        match = _CELL_SPAN.match(body, pos)
        if match is None:
            return None
        if not match.group().startswith('"') and "\r" in match.group():
            return pos + match.group().index("\r")
        pos = match.end() + 1
    return None


def _position(name: str, raw: str, first_line: int, offset: int) -> Loc:
    """The ``file:line:col`` of a character offset inside a record that starts on ``first_line``."""
    before = raw[:offset]
    newlines = before.count("\n")
    col = offset - (before.rfind("\n") + 1) + 1
    return Loc(name, first_line + newlines, col)


def _malformed(name: str, raw: str, first: int, error: csv.Error) -> DataError:
    """The positioned error for a record ``csv`` refused."""
    lone = _lone_carriage_return(raw)
    if lone is not None:
        return DataError("a carriage return (\\r) inside an unquoted cell: quote the cell (lines end only "
                         "at \\n or \\r\\n)", _position(name, raw, first, lone))
    starts = _cell_starts(raw, raw.count(",") + 1)
    culprit = next((s for s in reversed(starts) if raw[s:s + 1] == '"'), starts[-1])
    return DataError(f"malformed CSV ({error})", _position(name, raw, first, culprit))


def _header(name: str, record: _Record, required: tuple[str, ...], optional: tuple[str, ...]
            ) -> tuple[list[str], dict[str, Loc]]:
    """The header's (lower-case) column names and where each starts.  An unknown column, or one given
    twice, is a DataError at the cell (the second of the two); a missing one at the file (no cell to point at)."""
    header = [v.strip().lower() for v in record.values]
    starts = _cell_starts(record.raw, len(header))
    locs: dict[str, Loc] = {}
    for column, (value, start) in enumerate(zip(record.values, starts)):
        here = _position(name, record.raw, record.line, start)
        if header[column] not in required and header[column] not in optional:
            raise DataError(f"unknown column {value.strip()!r}; expected {','.join(required + optional)}", here)
        if header[column] in locs:
            raise DataError(f"column {header[column]!r} appears twice (first at column {locs[header[column]].col})",
                            here)
        locs[header[column]] = here
    missing = [c for c in required if c not in header]
    if missing:
        raise DataError(f"missing column {missing[0]!r}; the header must be {','.join(required)}", Loc(name))
    return header, locs


def _row(name: str, header: list[str], record: _Record) -> CsvRow:
    if "\x00" in record.raw:
        raise DataError("a NUL character in a cell", _position(name, record.raw, record.line, record.raw.index("\x00")))
    if '"' not in record.raw and record.raw.count("\n") <= 1:  # the common case: cells are the raw text
        starts, col = [], 0
        for value in record.values:
            starts.append(col)
            col += len(value) + 1
        locs = [Loc(name, record.line, start + 1) for start in starts]
    else:
        starts = _cell_starts(record.raw, len(record.values))
        locs = [_position(name, record.raw, record.line, start) for start in starts]
    if len(record.values) != len(header):
        last = locs[min(len(locs), len(header)) - 1]
        raise DataError(f"expected {len(header)} columns ({','.join(header)}), found {len(record.values)}", last)
    cells = {column: Cell(value.strip(), loc) for column, value, loc in zip(header, record.values, locs)}
    return CsvRow(MappingProxyType(cells), record.line)


class CsvStream:
    """A headed CSV file's records as ``csv`` parses them, one at a time: the fast way through a large
    file.  Iterating yields each record's raw values (a list, surrounding spaces not stripped) when the
    record is one NUL-free line, else None; :meth:`row` gives the current record with every cell's
    position (None for a blank line), which is what a reader asks for when the values are not plainly
    good (a reader that finds a value bad re-derives it there, with its ``file:line:col``).
    ``reader.line_num`` is the line of a record the iteration yielded values for."""

    def __init__(self, name: str, lines: Iterable[str], required: tuple[str, ...], optional: tuple[str, ...]) -> None:
        self.name = name
        self._taken: list[str] = []
        self._values: list[str] = []
        self._lines = iter(lines)   # past the header, chunks() reads these lines itself
        self.reader = csv.reader(_remember(_without_bom(self._lines), self._taken), strict=True)
        first = self._first_record()
        if first is None:
            raise DataError(f"empty file; expected the header {','.join(required)}", Loc(name))
        self.header, self.header_locs = _header(name, first, required, optional)
        self.columns = {column: index for index, column in enumerate(self.header)}

    def _first_record(self) -> _Record | None:
        """The first record that is not a blank line (the header)."""
        while True:
            self._taken.clear()
            values = self._next()
            if values is None:
                return None
            self._values = values
            record = self._record()
            if record.raw.strip(" \t\r\n"):
                return record

    def _first_line(self) -> int:
        return self.reader.line_num - len(self._taken) + 1

    def _record(self) -> _Record:
        return _Record(self._values, "".join(self._taken), self._first_line())

    def __iter__(self) -> Iterator[list[str] | None]:
        taken, reader = self._taken, self.reader
        taken.clear()
        try:
            for values in reader:
                self._values = values
                yield values if len(taken) == 1 and "\x00" not in taken[0] else None
                taken.clear()
        except (UnicodeDecodeError, csv.Error) as e:
            raise self._refused(e) from None

    def _next(self) -> list[str] | None:
        try:
            return next(self.reader, None)
        except (UnicodeDecodeError, csv.Error) as e:
            raise self._refused(e) from None

    def _refused(self, error: UnicodeDecodeError | csv.Error) -> DataError:
        if isinstance(error, UnicodeDecodeError):   # as read_text says it
            return DataError(f"not UTF-8 text ({error.reason})", Loc(self.name))
        return _malformed(self.name, "".join(self._taken), self._first_line(), error)

    def chunks(self, size: int) -> Iterator[Chunk]:
        """The records, about ``size`` lines at a time, as :class:`Chunk` s: the fast way through a large
        file (its lines taken at once, ``csv`` parsing a whole chunk).  Use either this or plain iteration,
        not both.  A record ``csv`` refuses raises its positioned error after the records before it."""
        lines_read = self.reader.line_num   # the header's lines (and blank lines before it)
        while True:
            lines = self._take(size)
            if not lines:
                return
            first = lines_read + 1
            columns = _columns(lines, len(self.header))
            if columns is not None:   # the common case: plain lines, split at their commas
                lines_read += len(lines)
                yield Chunk(self.name, self.header, first, lines, columns)
                continue
            while True:
                try:
                    values = list(csv.reader(lines, strict=True))
                    break
                except csv.Error as e:
                    more = self._take(size) if str(e) == _OPEN_QUOTE else []
                    if not more:   # a malformed record, or a quoted cell that the file never closes
                        yield from self._up_to_refused(lines, first, e)
                        return
                    lines += more   # a quoted cell that goes on past the chunk's last line
            lines_read += len(lines)
            yield Chunk(self.name, self.header, first, lines, None, values)

    def _take(self, size: int) -> list[str]:
        try:
            return list(islice(self._lines, size))
        except UnicodeDecodeError as e:
            raise self._refused(e) from None

    def _up_to_refused(self, lines: list[str], first: int, error: csv.Error) -> Iterator[Chunk]:
        """A chunk of ``lines`` (from line ``first``) in which ``csv`` refused a record, read again record
        by record: the records before it as a chunk, then the refused record's positioned error."""
        taken: list[str] = []
        again = csv.reader(_remember(lines, taken), strict=True)
        good: list[list[str]] = []
        try:
            for values in again:
                good.append(values)
                taken.clear()
        except csv.Error as e:
            if good:
                yield Chunk(self.name, self.header, first, lines[:again.line_num - len(taken)], None, good)
            raise _malformed(self.name, "".join(taken), first + again.line_num - len(taken), e) from None
        raise _malformed(self.name, "".join(lines), first, error)   # not refused again: the whole chunk

    def row(self) -> CsvRow | None:
        """The current record with its cells' positions; None for a blank line.  A NUL character or the
        wrong number of cells is a DataError at its position."""
        record = self._record()
        if not record.raw.strip(" \t\r\n"):
            return None
        return _row(self.name, self.header, record)


def _columns(lines: list[str], width: int) -> list[list[str]] | None:
    """The cells of whole lines, column by column, when every line is plain: no quote, carriage return or
    NUL, and ``width`` cells (what ``csv`` reads from such lines, split at their commas ten times faster);
    None for anything else."""
    text = "".join(lines)
    if '"' in text or "\r" in text or "\x00" in text or set(map(str.count, lines, repeat(","))) != {width - 1}:
        return None
    cells = text.replace("\n", ",").split(",")
    if text.endswith("\n"):
        cells.pop()   # what follows the last line end
    return [cells[k::width] for k in range(width)]


@dataclass(slots=True)
class Chunk:
    """Consecutive records of a headed CSV file (:meth:`CsvStream.chunks`): the physical lines they were
    read from and the first one's number, and their cells: ``columns`` (a list per column) when every
    record is one plain line with a cell for every column (record ``i`` is then ``lines[i]``, on line
    ``first + i``), else None and the records' ``values`` as ``csv`` reads them."""

    name: str
    header: list[str]
    first: int
    lines: list[str]
    columns: list[list[str]] | None
    _values: list[list[str]] | None = None

    @property
    def values(self) -> list[list[str]]:
        """Each record's values, as ``csv`` reads them."""
        if self._values is None:
            self._values = list(csv.reader(self.lines, strict=True))   # plain lines: csv reads them too
        return self._values

    def records(self) -> Iterator[_Record]:
        """Each record with its raw text and first line (a record may span lines: a quoted newline)."""
        if len(self.lines) == len(self.values):
            for i, (values, raw) in enumerate(zip(self.values, self.lines)):
                yield _Record(values, raw, self.first + i)
            return
        taken: list[str] = []
        again = csv.reader(_remember(self.lines, taken), strict=True)
        for values in again:
            yield _Record(values, "".join(taken), self.first + again.line_num - len(taken))
            taken.clear()

    def row(self, record: _Record) -> CsvRow | None:
        """A record with its cells' positions (CsvStream.row); None for a blank line."""
        if not record.raw.strip(" \t\r\n"):
            return None
        return _row(self.name, self.header, record)


def fifo_bytes(path: str | Path) -> bytes | None:
    """The bytes of a FIFO (a pipe: ``-``'s /dev/stdin, a ``mkfifo``), read once, since it cannot be read
    twice; None for anything else (a regular file is read as its records are taken, as often as needed)."""
    try:
        if not stat.S_ISFIFO(os.stat(path).st_mode):
            return None
    except OSError:
        return None  # open_csv says why it cannot be read
    with _read_errors(Loc(str(path))):
        return read_input(path)


@contextmanager
def open_csv(path: str | Path, required: tuple[str, ...], optional: tuple[str, ...] = (),
             data: bytes | None = None) -> Iterator[CsvStream]:
    """A headed CSV file (columns in any order, case-insensitive) opened as a :class:`CsvStream`;
    ``data``: its bytes already read (``fifo_bytes``), named ``path``.

    The file is read as its records are taken (a million-row CSV in constant memory).  A missing,
    unknown or repeated column is a DataError at its ``file:line:col`` here; malformed quoting in a
    later record when that record is reached.
    """
    name = str(path)
    where = Loc(name)
    with _read_errors(where):
        raw: IO[bytes] = io.BytesIO(data) if data is not None else open_input(path)
    with io.TextIOWrapper(raw, encoding="utf-8", newline="\n") as stream:   # lines end only at \n
        yield CsvStream(name, stream, required, optional)


def read_csv_rows(path: str | Path, required: tuple[str, ...], optional: tuple[str, ...] = ()) -> list[CsvRow]:
    """Read a headed CSV file (columns in any order, case-insensitive); every cell keeps its position.

    A missing, unknown or repeated column, a record with the wrong number of cells or malformed
    quoting is a DataError at its ``file:line:col``.
    """
    return list(iter_csv_rows(path, required, optional))


def iter_csv_rows(path: str | Path, required: tuple[str, ...], optional: tuple[str, ...] = ()) -> Iterator[CsvRow]:
    """:func:`read_csv_rows`, streamed: the file is read as its rows are taken (a million-row CSV in
    constant memory); an error in a later row is raised when that row is reached."""
    with open_csv(path, required, optional) as stream:
        for _ in stream:
            row = stream.row()
            if row is not None:
                yield row


def _without_bom(lines: Iterable[str]) -> Iterator[str]:
    """The lines of a text, a byte-order mark at its start dropped."""
    iterator = iter(lines)
    first = next(iterator, None)
    if first is None:
        return
    yield first[1:] if first.startswith("\ufeff") else first
    yield from iterator


# --------------------------------------------------------------------------- cells → values


def finite_number(cell: Cell, what: str) -> float:
    """A cell's finite number, or a DataError at the cell."""
    if not cell.value.isascii():   # Python's float() also reads full-width and other Unicode digits
        raise DataError(f"{what} {cell.value!r} is not a number (digits are ASCII 0-9)", cell.loc)
    try:
        value = float(cell.value)
    except ValueError:
        raise DataError(f"{what} {cell.value!r} is not a number", cell.loc) from None
    if not math.isfinite(value):
        raise DataError(f"{what} {cell.value!r} is not a finite number", cell.loc)
    return value


# No robot action lasts a billion seconds (31.7 years).  The bound keeps every sum, square and product
# the evaluator forms of durations (plans of up to a million actions, variances) finite.
MAX_SECONDS = 1e9


def seconds(cell: Cell, what: str) -> float:
    """A finite, non-negative number of seconds, at most MAX_SECONDS."""
    value = finite_number(cell, what)
    if value < 0:
        raise DataError(f"{what} {cell.value} is negative", cell.loc)
    if value > MAX_SECONDS:
        raise DataError(f"{what} {cell.value} s is more than plev's bound of {MAX_SECONDS:g} s for one action",
                        cell.loc)
    return value


# --------------------------------------------------------------------------- numbers out


def round_measurement(x: float) -> float:
    """A measured value (or a statistic of measurements) to MEASUREMENT_DIGITS significant digits,
    which drops float noise such as 24.279999999999998 → 24.28."""
    if x == 0 or not math.isfinite(x):
        return x
    return float(f"{x:.{MEASUREMENT_DIGITS}g}")


def format_number(x: float | None, measured: bool = False) -> str:
    """The shortest text that reads back as the same float (after ``round_measurement`` when the
    value is a measurement); whole numbers without '.0'; None as ''."""
    if x is None:
        return ""
    value = round_measurement(x) if measured else x
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


# --------------------------------------------------------------------------- the atomic write


def fsync_directory(directory: Path) -> None:
    """Make a rename inside ``directory`` durable (a no-op where directories cannot be opened)."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # some file systems refuse fsync on a directory; the rename itself is still atomic
    finally:
        os.close(fd)


def write_atomically(path: str | Path, write: Callable[[IO[Any]], None], binary: bool = False) -> None:
    """Write an output file: ``write`` fills a stream (UTF-8 text with untranslated newlines, or bytes
    when ``binary``).  What ``path`` names decides how (:func:`output_kind`):

    - a regular file or nothing: written whole or not at all, through a temporary file beside it that is
      flushed and fsynced before it is renamed over the file (on any error the file is untouched);
    - a symbolic link: followed, its target written by these same rules (the link stays a link);
    - a character device (``/dev/null``, a terminal) or a FIFO with a reader: written in place, never
      replaced by a regular file;
    - a directory, a socket, a block device or a FIFO nobody reads: refused with one line."""
    given = str(path)
    target = Path(os.path.realpath(path))
    kind = output_kind(target, given)
    if kind == "regular":
        _write_replacing(target, given, write, binary)
    else:
        _write_in_place(target, given, write, binary, fifo=kind == "fifo")


def output_kind(target: Path, given: str) -> str:
    """``regular`` (a regular file or no file), ``device`` (a character device) or ``fifo``; a
    DataError at ``given`` for anything plev does not write into."""
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        return "regular"
    except OSError as e:
        raise DataError(f"cannot write: {e.strerror}", Loc(given)) from None
    if stat.S_ISREG(mode):
        return "regular"
    if stat.S_ISCHR(mode):
        return "device"
    if stat.S_ISFIFO(mode):
        return "fifo"
    what = "a directory" if stat.S_ISDIR(mode) else "a socket" if stat.S_ISSOCK(mode) else \
        "a block device" if stat.S_ISBLK(mode) else "not a regular file"
    raise DataError(f"cannot write: {what}, not a regular file", Loc(given))


def _write_replacing(target: Path, given: str, write: Callable[[IO[Any]], None], binary: bool) -> None:
    tmp_name: str | None = None
    text_mode: dict[str, Any] = {} if binary else {"encoding": "utf-8", "newline": ""}
    try:
        with tempfile.NamedTemporaryFile("wb" if binary else "w", dir=target.parent, prefix=f".{target.name}.",
                                         suffix=".tmp", delete=False, **text_mode) as tmp:
            tmp_name = tmp.name
            os.chmod(tmp_name, _new_file_mode(target))
            write(tmp)
            tmp.flush()
            os.fsync(tmp.fileno())
        os.replace(tmp_name, target)
        tmp_name = None
        fsync_directory(target.parent)
    except OSError as e:
        raise DataError(f"cannot write: {e.strerror or e}", Loc(given)) from None
    finally:
        if tmp_name is not None and os.path.exists(tmp_name):
            os.unlink(tmp_name)


def _new_file_mode(target: Path) -> int:
    """The permissions the written file gets: those of the file it replaces, else what a new file gets
    (0666 less the umask), not the temporary file's 0600."""
    try:
        return stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        mask = os.umask(0o22)
        os.umask(mask)
        return 0o666 & ~mask


def _write_in_place(target: Path, given: str, write: Callable[[IO[Any]], None], binary: bool, fifo: bool) -> None:
    """Write into a device or FIFO as it is: opened for writing, never created, truncated or renamed.  A
    FIFO is opened without waiting: nobody reading it is an error, not a hang."""
    where = Loc(given)
    try:
        fd = os.open(target, os.O_WRONLY | os.O_NOCTTY | (os.O_NONBLOCK if fifo else 0))
    except OSError as e:
        if fifo and e.errno == errno.ENXIO:
            raise DataError("cannot write: a FIFO that nobody reads", where) from None
        raise DataError(f"cannot write: {e.strerror or e}", where) from None
    if fifo:
        os.set_blocking(fd, True)
    stream: IO[Any] = os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", encoding="utf-8", newline="")
    try:
        write(stream)
        stream.flush()
    except OSError as e:
        raise DataError(f"cannot write: {e.strerror or e}", where) from None
    finally:
        try:
            stream.close()
        except OSError:
            pass   # the error (a full device) was reported by the flush above
