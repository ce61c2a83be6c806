"""Action durations: the lookup table the evaluator reads, its CSV format, and the TXX store.

An *action* is an operator with all its arguments, keyed as ``("!MOVE_TORSO", ("TORSODOWNPOSTURE",))``:
operator upper case with its ``!``, arguments a tuple of upper-case strings (numbers as printed).

Sources (see docs/txx.md):

- a durations CSV (``operator,arguments,mean,std,n``), default ``durations/thesis.csv``;
- the TXX experience store (SQLite), which applies the thesis's Algorithm 1 to the 50 newest
  durations of every action.

An action no source knows costs 0 s (the thesis's rule, so that it gets explored) and is flagged
``source="unknown"``.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import sqlite3
import statistics
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Iterable, Iterator, Mapping

from plev_cli import paths
from plev_cli.errors import DataError, Loc

Key = tuple[str, tuple[str, ...]]

DURATION_COLUMNS = ("operator", "arguments", "mean", "std", "n")


# --------------------------------------------------------------------------- lookup API


@dataclass(frozen=True, slots=True)
class Estimate:
    """The expected duration of one action."""

    mean: float  # seconds; 0.0 when unknown (unseen actions cost 0 so they get explored)
    std: float | None  # None when the source gives none
    n: int  # samples behind it (0 when unknown or not given)
    source: str  # "csv" | "store" | "unknown"

    @property
    def known(self) -> bool:
        return self.source != "unknown"


UNKNOWN = Estimate(0.0, None, 0, "unknown")


def make_key(op: str, args: Iterable) -> Key:
    """Normalise an action: operator and arguments upper case, arguments as printed strings."""
    return (str(op).upper(), tuple(str(a).upper() for a in args))


@dataclass(frozen=True, slots=True)
class DurationTable:
    """An immutable mapping (operator, args-tuple) -> Estimate."""

    entries: Mapping[Key, Estimate] = field(default_factory=dict)

    def __post_init__(self):
        frozen = MappingProxyType({make_key(op, args): est for (op, args), est in self.entries.items()})
        object.__setattr__(self, "entries", frozen)

    def get(self, op: str, args: tuple) -> Estimate:
        """The estimate for an action; ``Estimate(0.0, None, 0, "unknown")`` when no source has it."""
        return self.entries.get(make_key(op, args), UNKNOWN)

    def __contains__(self, key) -> bool:
        op, args = key
        return make_key(op, args) in self.entries

    def __len__(self) -> int:
        return len(self.entries)

    def __iter__(self) -> Iterator[Key]:
        return iter(sorted(self.entries))

    def items(self) -> list[tuple[Key, Estimate]]:
        return sorted(self.entries.items())

    def overlay(self, top: "DurationTable") -> "DurationTable":
        """A table where ``top``'s entries win and this table fills the actions ``top`` lacks."""
        merged = dict(self.entries)
        merged.update(top.entries)
        return DurationTable(merged)


# --------------------------------------------------------------------------- CSV reading


def split_fields(line: str) -> list[tuple[str, int]]:
    """Split one CSV line into (value, 1-based column) pairs (RFC 4180 quoting)."""
    fields: list[tuple[str, int]] = []
    i, n = 0, len(line)
    while True:
        start = i
        if i < n and line[i] == '"':
            value, i = _quoted(line, i + 1)
        else:
            j = line.find(",", i)
            j = n if j < 0 else j
            value, i = line[i:j], j
        fields.append((value, start + 1))
        if i >= n:
            return fields
        i += 1  # skip the comma
        if i == n:
            fields.append(("", n + 1))
            return fields


def _quoted(line: str, i: int) -> tuple[str, int]:
    out = []
    while i < len(line):
        c = line[i]
        if c == '"':
            if i + 1 < len(line) and line[i + 1] == '"':
                out.append('"')
                i += 2
                continue
            return "".join(out), i + 1
        out.append(c)
        i += 1
    return "".join(out), i


@dataclass(frozen=True, slots=True)
class Cell:
    """One CSV value with its position, so every complaint can point at it."""

    value: str
    loc: Loc


@dataclass(frozen=True, slots=True)
class CsvRow:
    cells: Mapping[str, Cell]
    line: int

    def get(self, name: str) -> Cell | None:
        return self.cells.get(name)


def read_csv_rows(path, required: tuple[str, ...], optional: tuple[str, ...] = ()) -> list[CsvRow]:
    """Read a headed CSV file; every cell keeps its file:line:col.  Blank lines are skipped."""
    name = str(path)
    text = read_text(path)
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise DataError(f"empty file; expected the header {','.join(required)}", Loc(name, 1, 1))
    header = _header(name, lines[0], required, optional)
    rows = []
    for lineno, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = split_fields(line)
        if len(fields) != len(header):
            col = fields[min(len(fields), len(header)) - 1][1]
            raise DataError(f"expected {len(header)} columns ({','.join(header)}), found {len(fields)}",
                            Loc(name, lineno, col))
        cells = {h: Cell(v.strip(), Loc(name, lineno, c)) for h, (v, c) in zip(header, fields)}
        rows.append(CsvRow(MappingProxyType(cells), lineno))
    return rows


def _header(name: str, line: str, required, optional) -> list[str]:
    fields = split_fields(line.lstrip("\ufeff"))
    header = [v.strip().lower() for v, _ in fields]
    for (value, col), h in zip(fields, header):
        if h not in required and h not in optional:
            raise DataError(f"unknown column {value.strip()!r}; expected {','.join(required + optional)}",
                            Loc(name, 1, col))
        if header.count(h) > 1:
            raise DataError(f"column {h!r} appears twice", Loc(name, 1, col))
    missing = [c for c in required if c not in header]
    if missing:
        raise DataError(f"missing column {missing[0]!r}; the header must be {','.join(required)}",
                        Loc(name, 1, len(line) + 1))
    return header


def read_text(path) -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DataError("no such file", Loc(str(path), 1, 1)) from None
    except IsADirectoryError:
        raise DataError("is a directory, not a file", Loc(str(path), 1, 1)) from None
    except UnicodeDecodeError as e:
        raise DataError(f"not UTF-8 text ({e.reason})", Loc(str(path), 1, 1)) from None
    except OSError as e:
        raise DataError(f"cannot read: {e.strerror}", Loc(str(path), 1, 1)) from None


def parse_seconds(cell: Cell, what: str) -> float:
    """A finite, non-negative number of seconds."""
    value = _finite(cell, what)
    if value < 0:
        raise DataError(f"{what} {cell.value} is negative", cell.loc)
    return value


def parse_operator(cell: Cell) -> str:
    op = cell.value.upper()
    if not op.startswith("!") or len(op) < 2 or any(ch.isspace() for ch in op):
        raise DataError(f"operator {cell.value!r} is not a primitive operator name like !MOVE_TORSO", cell.loc)
    return op


def parse_arguments(cell: Cell) -> tuple[str, ...]:
    return tuple(a.upper() for a in cell.value.split())


def _parse_count(cell: Cell) -> int:
    try:
        value = int(cell.value)
    except ValueError:
        raise DataError(f"n {cell.value!r} is not a whole number", cell.loc) from None
    if value < 0:
        raise DataError(f"n {cell.value} is negative", cell.loc)
    return value


def _estimate_from_row(row: CsvRow) -> tuple[Key, Estimate]:
    key = (parse_operator(row.cells["operator"]), parse_arguments(row.cells["arguments"]))
    mean_cell = row.cells["mean"]
    if not mean_cell.value:
        raise DataError("mean is empty", mean_cell.loc)
    mean = parse_seconds(mean_cell, "mean")
    std_cell, n_cell = row.cells["std"], row.cells["n"]
    std = parse_seconds(std_cell, "std") if std_cell.value else None
    n = _parse_count(n_cell) if n_cell.value else 0
    return key, Estimate(mean, std, n, "csv")


def load_csv(path) -> DurationTable:
    """Read a durations CSV (header ``operator,arguments,mean,std,n``).

    Any malformed cell raises DataError at its file:line:col and nothing is loaded.
    An action listed twice is an error too (which row would win is not obvious).
    """
    entries: dict[Key, Estimate] = {}
    first_line: dict[Key, int] = {}
    for row in read_csv_rows(path, DURATION_COLUMNS):
        key, est = _estimate_from_row(row)
        if key in entries:
            raise DataError(f"action {' '.join((key[0],) + key[1])} already given on line {first_line[key]}",
                            row.cells["operator"].loc)
        entries[key] = est
        first_line[key] = row.line
    return DurationTable(entries)


def format_number(x: float | None) -> str:
    """Shortest text that reads back as the same float; integers without '.0'; None as ''."""
    if x is None:
        return ""
    return str(int(x)) if x == int(x) and abs(x) < 1e15 else repr(x)


def write_csv(table: DurationTable, stream) -> None:
    """Write a table in the durations CSV format (rows sorted by operator, then arguments)."""
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(DURATION_COLUMNS)
    for (op, args), est in table.items():
        writer.writerow([op, " ".join(args), format_number(est.mean), format_number(est.std),
                         str(est.n) if est.n else ""])


# --------------------------------------------------------------------------- which source wins


def default_store_path() -> Path:
    """``$PLEV_STORE`` if set, else ``durations/experience.sqlite`` beside the shipped data."""
    env = os.environ.get("PLEV_STORE")
    return Path(env) if env else paths.DURATIONS / "experience.sqlite"


def load_table(durations_path=None, store_path=None) -> DurationTable:
    """The durations a plan is evaluated with.

    The rule (docs/txx.md, "Which source wins"):

    - no store: the CSV, ``durations_path`` or else ``durations/thesis.csv``;
    - a store only: the store alone (the shipped CSV is *not* mixed in, so actions the robot
      has not experienced cost 0 and get explored, as in the thesis);
    - both given: the store wins for every action it has a duration for, the CSV fills the rest.
    """
    if store_path is None:
        return load_csv(durations_path if durations_path is not None else paths.DEFAULT_DURATIONS)
    store_table = TxxStore(store_path, create=False).table()
    if durations_path is None:
        return store_table
    return load_csv(durations_path).overlay(store_table)


# --------------------------------------------------------------------------- Algorithm 1

WINDOW = 50  # durations kept per action (thesis 4.2: "the 50 newest time duration values")


@dataclass(frozen=True, slots=True)
class Filtered:
    """Algorithm 1 applied to one action's window of durations."""

    mean: float  # mean of the kept durations
    std: float  # population standard deviation of the kept durations
    kept: tuple[float, ...]
    dropped: tuple[float, ...]


def pstd(values) -> float:
    """Population standard deviation (divide by n): defined for one sample, numpy.std's default."""
    return statistics.pstdev(values) if values else 0.0


def algorithm1(durations) -> Filtered:
    """Thesis Algorithm 1: mean and std of the window, drop every d with |d - mean| > std,
    return mean and std of the rest.  Population std throughout (see docs/txx.md).

    With the population std at least one duration is always within one std of the mean
    (their mean squared distance *is* std²), so ``kept`` is never empty for a non-empty window.
    """
    values = tuple(float(d) for d in durations)
    if not values:
        raise ValueError("algorithm1 needs at least one duration")
    mean = statistics.mean(values)
    std = pstd(values)
    kept = tuple(d for d in values if abs(d - mean) <= std)
    dropped = tuple(d for d in values if abs(d - mean) > std)
    if not kept:  # only reachable through float rounding; keep the window as it is
        kept, dropped = values, ()
    return Filtered(statistics.mean(kept), pstd(kept), kept, dropped)


# --------------------------------------------------------------------------- execution logs

OUTCOMES = ("success", "failure", "collision", "precondition")
LOG_COLUMNS = ("operator", "arguments", "start", "end", "outcome")
LOG_OPTIONAL = ("duration", "run")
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
        if self.start is not None and self.end is not None:
            return self.end - self.start
        return self.duration


@dataclass(frozen=True, slots=True)
class ImportReport:
    source: str
    rows: int  # data rows read
    added: int  # rows new to the store (any outcome)
    durations_added: int  # new success rows, i.e. new durations
    duplicates: int  # rows the store already had (or repeated within this batch)
    outcomes: tuple[tuple[str, int], ...]  # rows read per outcome, in OUTCOMES order

    def to_json(self) -> dict:
        return {"source": self.source, "rows": self.rows, "added": self.added,
                "durations_added": self.durations_added, "duplicates": self.duplicates,
                "outcomes": dict(self.outcomes)}


def _parse_time(cell: Cell | None, what: str) -> float | None:
    if cell is None or not cell.value:
        return None
    return _finite(cell, what)


def _finite(cell: Cell, what: str) -> float:
    """A cell's finite number, or a DataError at the cell."""
    try:
        value = float(cell.value)
    except ValueError:
        raise DataError(f"{what} {cell.value!r} is not a number", cell.loc) from None
    if not math.isfinite(value):
        raise DataError(f"{what} {cell.value!r} is not a finite number", cell.loc)
    return value


def _parse_outcome(cell: Cell) -> str:
    outcome = cell.value.lower()
    if outcome not in OUTCOMES:
        raise DataError(f"outcome {cell.value!r} is not one of {', '.join(OUTCOMES)}", cell.loc)
    return outcome


def _log_row(row: CsvRow) -> LogRow:
    c = row.cells
    start, end = _parse_time(c["start"], "start"), _parse_time(c["end"], "end")
    if (start is None) != (end is None):
        missing = c["end"] if end is None else c["start"]
        raise DataError("start and end must be given together", missing.loc)
    if start is not None and end < start:
        raise DataError(f"end {c['end'].value} is before start {c['start'].value}", c["end"].loc)
    dur_cell = c.get("duration")
    duration = parse_seconds(dur_cell, "duration") if dur_cell is not None and dur_cell.value else None
    if duration is not None and start is not None and abs((end - start) - duration) > AGREEMENT:
        raise DataError(f"duration {dur_cell.value} disagrees with end - start = {end - start:g}", dur_cell.loc)
    outcome = _parse_outcome(c["outcome"])
    if outcome == "success" and start is None and duration is None:
        raise DataError("a success row needs start and end, or duration", c["start"].loc)
    run_cell = c.get("run")
    run = run_cell.value if run_cell is not None and run_cell.value else None
    return LogRow(parse_operator(c["operator"]), parse_arguments(c["arguments"]), outcome,
                  start, end, duration, run)


def read_log(path) -> list[tuple[LogRow, str]]:
    """Parse and validate a whole execution log; each row with its ``file:line``."""
    return [(_log_row(r), f"{path}:{r.line}") for r in read_csv_rows(path, LOG_COLUMNS, LOG_OPTIONAL)]


def check_row(row: LogRow, loc: Loc) -> LogRow:
    """Validate and normalise a row handed to ``TxxStore.record``."""
    if not isinstance(row, LogRow):
        raise DataError(f"expected a LogRow, got {type(row).__name__}", loc)
    op, args = make_key(row.operator, row.arguments)
    parse_operator(Cell(op, loc))
    outcome = _parse_outcome(Cell(str(row.outcome), loc))
    times = (row.start, row.end)
    if (times[0] is None) != (times[1] is None):
        raise DataError("start and end must be given together", loc)
    for value in (*times, row.duration):
        if value is not None and not math.isfinite(value):
            raise DataError(f"{value!r} is not a finite number", loc)
    if row.start is not None and row.end < row.start:
        raise DataError(f"end {row.end} is before start {row.start}", loc)
    if row.duration is not None and row.duration < 0:
        raise DataError(f"duration {row.duration} is negative", loc)
    if row.duration is not None and row.start is not None and abs(row.seconds - row.duration) > AGREEMENT:
        raise DataError(f"duration {row.duration} disagrees with end - start = {row.seconds:g}", loc)
    if outcome == "success" and row.seconds is None:
        raise DataError("a success row needs start and end, or duration", loc)
    return LogRow(op, args, outcome, row.start, row.end, row.duration, row.run)


def row_digests(rows: Iterable[LogRow]) -> list[str]:
    """The identity of each experience (what makes re-imports idempotent; docs/txx.md).

    A timed row is identified by run, operator, arguments, outcome, start and end: the same event,
    whatever file it came from.  A row with only a duration has no time to tell two executions
    apart, so its identity also counts how many identical rows came before it in the batch.
    """
    seen: dict[str, int] = {}
    out = []
    for r in rows:
        if r.start is not None:
            content = ["timed", r.run, r.operator, list(r.arguments), r.outcome, r.start, r.end]
        else:
            content = ["untimed", r.run, r.operator, list(r.arguments), r.outcome, r.duration]
            base = json.dumps(content)
            content.append(seen.get(base, 0))
            seen[base] = seen.get(base, 0) + 1
        out.append(hashlib.sha256(json.dumps(content).encode()).hexdigest())
    return out


# --------------------------------------------------------------------------- the TXX store

SCHEMA_VERSION = 1
SCHEMA = """
CREATE TABLE experience (
    id        INTEGER PRIMARY KEY AUTOINCREMENT,  -- import order: larger is newer
    digest    TEXT NOT NULL UNIQUE,               -- row_digests(): makes re-imports idempotent
    operator  TEXT NOT NULL,
    arguments TEXT NOT NULL,                      -- space-separated, upper case
    outcome   TEXT NOT NULL CHECK (outcome IN ('success', 'failure', 'collision', 'precondition')),
    start     REAL,
    "end"     REAL,
    duration  REAL CHECK (duration IS NULL OR duration >= 0),  -- seconds (end - start when timed)
    run       TEXT,
    source    TEXT NOT NULL                       -- file:line it came from, or 'record'
);
CREATE INDEX experience_action ON experience (operator, arguments, id);
"""


@dataclass(frozen=True, slots=True)
class ActionStats:
    """What the store knows about one action."""

    operator: str
    arguments: tuple[str, ...]
    stored: int  # success durations stored (all of them, not only the window)
    window: int  # the newest ones Algorithm 1 looks at (at most WINDOW)
    kept: int  # window durations within one std of the window's mean
    filtered: int  # window durations Algorithm 1 dropped
    mean: float | None  # of the kept durations; None without any success
    std: float | None
    unsuccessful: tuple[tuple[str, int], ...]  # rows per non-success outcome

    def to_json(self) -> dict:
        return {"op": self.operator, "args": list(self.arguments), "stored": self.stored,
                "window": self.window, "n": self.kept, "filtered_out": self.filtered,
                "mean": self.mean, "std": self.std, "unsuccessful": dict(self.unsuccessful)}


@dataclass(frozen=True, slots=True)
class TxxStore:
    """The Temporal Experience Extractor's store: a SQLite file of experienced durations.

    Every write (``import_log``, ``record``) is one transaction: it commits whole or not at all.
    """

    path: Path
    create: bool = True  # False: a missing file is an error instead of a new empty store

    def __post_init__(self):
        object.__setattr__(self, "path", Path(self.path))

    # -- connections
    def _loc(self) -> Loc:
        return Loc(str(self.path), 1, 1)

    def _connect(self, write: bool) -> sqlite3.Connection:
        if not self.path.exists() and not (write and self.create):
            raise DataError("no such TXX store (create one with `plev txx import LOG.csv`)", self._loc())
        if self.path.is_dir():
            raise DataError("is a directory, not a TXX store", self._loc())
        try:
            con = sqlite3.connect(self.path, isolation_level=None)
            self._check_schema(con, write)
        except sqlite3.DatabaseError as e:
            raise DataError(f"not a plev TXX store ({e})", self._loc()) from None
        return con

    def _check_schema(self, con: sqlite3.Connection, write: bool) -> None:
        if self._schema_ok(con):
            return
        if not write:
            con.close()
            raise DataError("the TXX store is empty (import a log with `plev txx import LOG.csv`)", self._loc())
        con.execute("BEGIN IMMEDIATE")  # re-checked inside the lock: another process may have won
        try:
            if not self._schema_ok(con):
                for statement in SCHEMA.split(";"):
                    if statement.strip():
                        con.execute(statement)
                con.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
            con.execute("COMMIT")
        except BaseException:
            _rollback(con)
            con.close()
            raise

    def _schema_ok(self, con: sqlite3.Connection) -> bool:
        """True for a plev store, False for an empty database; an error for anything else."""
        version = con.execute("PRAGMA user_version").fetchone()[0]
        if version == SCHEMA_VERSION:
            return True
        tables = con.execute("SELECT count(*) FROM sqlite_master").fetchone()[0]
        if version != 0 or tables:
            con.close()
            raise DataError(f"not a plev TXX store (schema version {version}, expected {SCHEMA_VERSION})",
                            self._loc())
        return False

    # -- writing
    def import_log(self, path) -> ImportReport:
        """Import an execution log CSV (docs/txx.md).  A bad row anywhere: nothing is imported."""
        rows = read_log(path)
        return self._write([r for r, _ in rows], [src for _, src in rows], str(path))

    def record(self, rows: Iterable[LogRow]) -> ImportReport:
        """Store rows directly (the simulator's way in), with the same all-or-nothing rule."""
        checked = [check_row(r, Loc("record", i, 1)) for i, r in enumerate(rows, start=1)]
        return self._write(checked, ["record"] * len(checked), "record")

    def _write(self, rows: list[LogRow], sources: list[str], name: str) -> ImportReport:
        digests = row_digests(rows)
        con = self._connect(write=True)
        added = durations_added = 0
        try:
            con.execute("BEGIN IMMEDIATE")
            for row, digest, source in zip(rows, digests, sources):
                cur = con.execute(
                    'INSERT OR IGNORE INTO experience (digest, operator, arguments, outcome, start, "end", '
                    "duration, run, source) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    (digest, row.operator, " ".join(row.arguments), row.outcome, row.start, row.end,
                     row.seconds, row.run, source))
                added += cur.rowcount
                durations_added += cur.rowcount if row.outcome == "success" else 0
            con.execute("COMMIT")
        except sqlite3.DatabaseError as e:
            _rollback(con)
            raise DataError(f"import into the TXX store failed, nothing was stored ({e})", self._loc()) from None
        except BaseException:
            _rollback(con)
            raise
        finally:
            con.close()
        counts = tuple((o, sum(1 for r in rows if r.outcome == o)) for o in OUTCOMES)
        return ImportReport(name, len(rows), added, durations_added, len(rows) - added, counts)

    # -- reading
    def _fetch(self) -> tuple[dict[Key, list[float]], dict[Key, dict[str, int]]]:
        """Success durations per action, newest first, and non-success counts per action."""
        con = self._connect(write=False)
        try:
            durations: dict[Key, list[float]] = {}
            for op, args, d in con.execute(
                    "SELECT operator, arguments, duration FROM experience WHERE outcome = 'success' "
                    "ORDER BY operator, arguments, id DESC"):
                durations.setdefault((op, tuple(args.split())), []).append(d)
            others: dict[Key, dict[str, int]] = {}
            for op, args, outcome, count in con.execute(
                    "SELECT operator, arguments, outcome, count(*) FROM experience WHERE outcome != 'success' "
                    "GROUP BY operator, arguments, outcome"):
                others.setdefault((op, tuple(args.split())), {})[outcome] = count
        except sqlite3.DatabaseError as e:
            raise DataError(f"cannot read the TXX store ({e})", self._loc()) from None
        finally:
            con.close()
        return durations, others

    def stats(self) -> list[ActionStats]:
        """Per action (sorted): stored, window, kept and filtered-out counts, mean and std."""
        durations, others = self._fetch()
        out = []
        for key in sorted(set(durations) | set(others)):
            newest = durations.get(key, [])[:WINDOW]
            fails = tuple((o, others.get(key, {}).get(o, 0)) for o in OUTCOMES[1:])
            if newest:
                f = algorithm1(newest)
                out.append(ActionStats(key[0], key[1], len(durations[key]), len(newest), len(f.kept),
                                       len(f.dropped), f.mean, f.std, fails))
            else:
                out.append(ActionStats(key[0], key[1], 0, 0, 0, 0, None, None, fails))
        return out

    def table(self) -> DurationTable:
        """Algorithm 1's estimate for every action with at least one success."""
        return DurationTable({(s.operator, s.arguments): Estimate(s.mean, s.std, s.kept, "store")
                              for s in self.stats() if s.mean is not None})

    def export(self, target) -> int:
        """Write ``table()`` as a durations CSV to a path (atomically) or a text stream; returns rows."""
        table = self.table()
        if hasattr(target, "write"):
            write_csv(table, target)
            return len(table)
        write_atomically(Path(target), lambda stream: write_csv(table, stream))
        return len(table)


def _rollback(con: sqlite3.Connection) -> None:
    if con.in_transaction:
        con.execute("ROLLBACK")


def write_atomically(path: Path, write) -> None:
    """Write to a temporary file beside ``path`` and rename it: never a half-written file."""
    tmp_name = None
    try:
        with tempfile.NamedTemporaryFile("w", encoding="utf-8", newline="", dir=path.parent,
                                         prefix=f".{path.name}.", suffix=".tmp", delete=False) as tmp:
            tmp_name = tmp.name
            write(tmp)
        os.replace(tmp_name, path)
        tmp_name = None
    except OSError as e:
        raise DataError(f"cannot write: {e.strerror}", Loc(str(path), 1, 1)) from None
    finally:
        if tmp_name is not None and os.path.exists(tmp_name):
            os.unlink(tmp_name)
