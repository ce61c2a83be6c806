"""The Temporal Experience Extractor's store (thesis chapter 4): a SQLite file of experienced
durations, and Algorithm 1 (the 50 newest durations of an action, filtered at one std).

Many processes may use one store at once: it runs in WAL mode (readers never wait for a writer),
every connection waits up to BUSY_TIMEOUT for a lock, and an operation that still finds the store
busy is retried until BUSY_DEADLINE.  A store is only ever created whole: the first import builds
schema and rows in a temporary file that is linked into place after it committed (docs/txx.md).
"""

from __future__ import annotations

import glob
import os
import secrets
import sqlite3
import stat
import statistics
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TypeVar

import platformdirs

from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.durations.logs import (
    OUTCOMES,
    LogRow,
    LogStream,
    ReadAside,
    Seen,
    as_columns,
    check_row,
    make_record,
)
from plev_cli.evaluator.durations.storedb import (
    BUSY_TIMEOUT,
    COUNTS,
    FIRST_BAD_ROW,
    OLD_VERSIONS,
    SCHEMA,
    SCHEMA_VERSION,
    WINDOW_OF,
    Batch,
    fsync_file,
    insert,
    is_not_a_database,
    migrate,
    pid_alive,
    rollback,
    with_retries,
)
from plev_cli.evaluator.durations.table import STORE, DurationTable, Estimate, Key
from plev_cli.evaluator.files import fsync_directory, round_measurement

WINDOW = 50  # durations kept per action (thesis 4.2: "the 50 newest time duration values")
STORE_FILE = "experience.sqlite"
SQLITE_HEADER = b"SQLite format 3\x00"   # the first 16 bytes of every SQLite 3 database file

T = TypeVar("T")


def _cannot_open(error: sqlite3.OperationalError) -> bool:
    """SQLite could not open a read-only connection normally: on read-only media a WAL store's
    ``-shm`` file can be neither created nor written."""
    text = str(error)
    return text.startswith(("unable to open database file", "attempt to write a readonly database")) or \
        "readonly" in text


def default_store_path() -> Path:
    """``$PLEV_STORE`` if set (and not empty), else ``experience.sqlite`` in the user's data
    directory (platformdirs: ``~/.local/share/plev`` on Linux)."""
    env = os.environ.get("PLEV_STORE")
    if env:
        return Path(env)
    return platformdirs.user_data_path("plev", appauthor=False) / STORE_FILE


def store_path(option: str | Path | None) -> Path:
    """The ``--store`` option as a path: the option's value, or ``default_store_path()`` when not given."""
    return Path(option) if option else default_store_path()


NO_STORE = "none"  # --store none: no experience store (nothing read, nothing recorded)


def store_or_none(option: str | Path | None) -> Path | None:
    """The ``--store`` option of a command that evaluates or executes: ``none`` → None (no store)."""
    if option is not None and str(option).lower() == NO_STORE:
        return None
    return store_path(option)


# --------------------------------------------------------------------------- Algorithm 1


@dataclass(frozen=True, slots=True)
class Filtered:
    """Algorithm 1 applied to one action's window of durations."""

    mean: float  # mean of the kept durations
    std: float  # population standard deviation of the kept durations
    kept: tuple[float, ...]
    dropped: tuple[float, ...]


def pstd(values: Iterable[float]) -> float:
    """Population standard deviation (divide by n): defined for one sample, numpy.std's default."""
    values = tuple(values)
    return statistics.pstdev(values) if values else 0.0


def algorithm1(durations: Iterable[float]) -> Filtered:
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


# --------------------------------------------------------------------------- reports


@dataclass(frozen=True, slots=True)
class ImportReport:
    """What one import or record did."""

    source: str
    rows: int  # data rows read
    added: int  # rows new to the store (any outcome)
    durations_added: int  # new success rows, i.e. new durations
    duplicates: int  # rows the store already had (or repeated within this batch)
    outcomes: tuple[tuple[str, int], ...]  # rows read per outcome, in OUTCOMES order
    notes: tuple[str, ...] = ()  # e.g. a log without an outcome column

    def to_json(self) -> dict[str, object]:
        return {"source": self.source, "rows": self.rows, "added": self.added,
                "durations_added": self.durations_added, "duplicates": self.duplicates,
                "outcomes": dict(self.outcomes), "notes": list(self.notes)}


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

    def to_json(self) -> dict[str, object]:
        """JSON fields; mean and std rounded as measurements (no float noise)."""
        return {"op": self.operator, "args": list(self.arguments), "stored": self.stored,
                "window": self.window, "n": self.kept, "filtered_out": self.filtered,
                "mean": None if self.mean is None else round_measurement(self.mean),
                "std": None if self.std is None else round_measurement(self.std),
                "unsuccessful": dict(self.unsuccessful)}


@dataclass(frozen=True, slots=True)
class Removal:
    """Which rows ``TxxStore.remove`` deletes: every row matching all the kinds given, any value
    within a kind (``--action A --run R``: A's rows in run R)."""

    ids: tuple[int, ...] = ()
    runs: tuple[str, ...] = ()
    actions: tuple[Key, ...] = ()

    def where(self) -> tuple[str, list[object]]:
        """The SQL condition and its parameters."""
        clauses: list[str] = []
        params: list[object] = []
        if self.ids:
            clauses.append(f"id IN ({', '.join('?' * len(self.ids))})")
            params.extend(self.ids)
        if self.runs:
            clauses.append(f"run IN ({', '.join('?' * len(self.runs))})")
            params.extend(self.runs)
        if self.actions:
            clauses.append("(" + " OR ".join("(operator = ? AND arguments = ?)" for _ in self.actions) + ")")
            for op, args in self.actions:
                params.extend((op, " ".join(args)))
        return " AND ".join(clauses), params


# --------------------------------------------------------------------------- the store


@dataclass(frozen=True, slots=True)
class TxxStore:
    """The store at ``path``.  Every write (``import_log``, ``record``, ``remove``) is one transaction:
    it commits whole or not at all, and a store that does not exist yet is created only whole."""

    path: Path
    create: bool = True  # False: a missing file is an error instead of a new store

    def __post_init__(self) -> None:
        object.__setattr__(self, "path", Path(self.path))

    def _loc(self) -> Loc:
        return Loc(str(self.path))  # a store is a database: it has no line to point at

    def _missing(self) -> DataError:
        return DataError("no such TXX store (create one with `plev txx import LOG.csv`)", self._loc())

    # -- connections
    def _run(self, action: Callable[[], T], failure: str) -> T:
        """``action`` with retries while busy; SQLite's other errors become one-line DataErrors."""
        try:
            return with_retries(action, self._loc())
        except sqlite3.DatabaseError as e:
            if is_not_a_database(e):
                raise DataError(f"not a plev TXX store ({e})", self._loc()) from None
            raise DataError(f"{failure} ({e})", self._loc()) from None
        except OSError as e:
            raise DataError(f"{failure} ({e.strerror})", self._loc()) from None

    @property
    def file(self) -> Path:
        """The file the store is in: ``path`` with its symbolic links followed (a link stays a link)."""
        return Path(os.path.realpath(self.path))

    def _look(self) -> bool:
        """A read-only look before anything opens the store: True if a file is there, False if none;
        a DataError, with nothing changed, for a directory, a device, a FIFO or a file that is not an
        SQLite database (SQLite would otherwise switch it to WAL or leave a journal beside it)."""
        try:
            mode = os.stat(self.file).st_mode
        except FileNotFoundError:
            return False
        except OSError as e:
            raise DataError(f"cannot read the TXX store ({e.strerror})", self._loc()) from None
        if stat.S_ISDIR(mode):
            raise DataError("is a directory, not a TXX store", self._loc())
        if not stat.S_ISREG(mode):
            raise DataError("not a plev TXX store (not a regular file)", self._loc())
        try:
            with open(self.file, "rb") as stream:
                head = stream.read(len(SQLITE_HEADER))
        except OSError as e:
            raise DataError(f"cannot read the TXX store ({e.strerror})", self._loc()) from None
        if head and head != SQLITE_HEADER:
            raise DataError("not a plev TXX store (not an SQLite database)", self._loc())
        return True

    def _connect(self, readonly: bool, immutable: bool = False) -> sqlite3.Connection:
        """A connection to the existing store (never creates the file): read-only for reading, and with
        SQLite's ``immutable`` flag where even a read-only connection cannot work (read-only media: a
        WAL store needs its ``-shm`` file)."""
        if not self._look():
            raise self._missing()
        query = "?mode=ro&immutable=1" if immutable else "?mode=ro" if readonly else "?mode=rw"
        return sqlite3.connect(self.file.as_uri() + query, uri=True, timeout=BUSY_TIMEOUT, isolation_level=None)

    def _has_schema(self, con: sqlite3.Connection) -> bool:
        """True for a plev store (of this schema version or an older one that reads the same), False for an
        empty database; a DataError for anything else."""
        version = con.execute("PRAGMA user_version").fetchone()[0]
        if version == SCHEMA_VERSION or version in OLD_VERSIONS:
            return True
        tables = con.execute("SELECT count(*) FROM sqlite_master").fetchone()[0]
        if version != 0 or tables:
            raise DataError(f"not a plev TXX store (schema version {version}, expected {SCHEMA_VERSION})",
                            self._loc())
        return False

    def _has_current_schema(self, con: sqlite3.Connection) -> bool:
        """:meth:`_has_schema` for a write: an older store is first migrated, in the write's transaction."""
        if not self._has_schema(con):
            return False
        version = con.execute("PRAGMA user_version").fetchone()[0]
        if version != SCHEMA_VERSION:
            migrate(con, version)
        return True

    @staticmethod
    def _use_wal(con: sqlite3.Connection) -> None:
        """Switch a store made before WAL mode (best effort: a store in use keeps its mode for now)."""
        if con.execute("PRAGMA journal_mode").fetchone()[0] != "wal":
            con.execute("PRAGMA busy_timeout = 0")  # don't wait for the switch: the write itself will wait
            try:
                con.execute("PRAGMA journal_mode = WAL")
            except sqlite3.OperationalError:
                pass
            finally:
                con.execute(f"PRAGMA busy_timeout = {int(BUSY_TIMEOUT * 1000)}")

    def _transaction(self, work: Callable[[sqlite3.Connection], T], write: bool) -> T:
        """Run ``work`` in one transaction (IMMEDIATE when writing) on a fresh connection.  A write first
        checks, on a read-only connection, that the file is a plev store (or an empty database)."""
        if write:
            self._transaction(self._has_schema, write=False)
        try:
            return self._attempt(work, write, immutable=False)
        except sqlite3.OperationalError as e:
            if write or not _cannot_open(e):
                raise
        return self._attempt(work, write, immutable=True)   # read-only media

    def _attempt(self, work: Callable[[sqlite3.Connection], T], write: bool, immutable: bool) -> T:
        con = self._connect(readonly=not write, immutable=immutable)
        try:
            if write:
                self._use_wal(con)
            con.execute("BEGIN IMMEDIATE" if write else "BEGIN")
            result = work(con)
            con.execute("COMMIT")
            return result
        except BaseException:
            rollback(con)
            raise
        finally:
            con.close()

    # -- writing
    def import_log(self, path: str | Path) -> ImportReport:
        """Import an execution log CSV (docs/txx.md), streamed: rows are validated as they are inserted in
        one transaction, so a bad row anywhere rolls it back and nothing is imported."""
        self._look()   # a foreign store is refused before the log is read
        log = LogStream(path)
        first = next(iter(log), None)   # the header and the first row are checked before any store is touched
        del first
        report = self._write(Batch(ReadAside(log), str(path)))
        return replace(report, notes=log.notes)

    def record(self, rows: Iterable[LogRow]) -> ImportReport:
        """Store rows directly (the simulator's way in), with the same all-or-nothing rule."""
        checked = [check_row(r, Loc("record", i, 1)) for i, r in enumerate(rows, start=1)]
        seen: Seen = {}
        records = [make_record(r, "record", None, seen) for r in checked]
        return self._write(Batch([as_columns(records)] if records else [], "record"))

    def _write(self, batch: Batch) -> ImportReport:
        counts: tuple[int, int] | None = None
        if not self._look():
            if not self.create:
                raise self._missing()
            counts = self._run(lambda: self._create_with(batch), "cannot create the TXX store, nothing was stored")
        if counts is None:
            counts = self._run(lambda: self._transaction(lambda con: self._append(con, batch), write=True),
                               "import into the TXX store failed, nothing was stored")
        added, durations_added = counts
        outcomes = tuple((o, batch.outcomes.get(o, 0)) for o in OUTCOMES)
        rows = sum(batch.outcomes.values())
        return ImportReport(batch.name, rows, added, durations_added, rows - added, outcomes)

    def _append(self, con: sqlite3.Connection, batch: Batch) -> tuple[int, int]:
        if self._has_current_schema(con):
            return insert(con, batch)
        # an empty database file: schema and rows in this one transaction, the indexes built after the rows
        con.execute(SCHEMA[0])
        counts = insert(con, batch, fresh=True)
        con.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
        return counts

    def _temp_name(self) -> Path:
        return self.file.with_name(f".{self.file.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")

    def _sweep_stale(self) -> None:
        """Remove the temporary files of first imports whose process died (kill -9) before the rename."""
        if os.name != "posix":
            return
        for leftover in self.file.parent.glob(f".{glob.escape(self.file.name)}.*.tmp*"):
            pid = leftover.name[len(self.file.name) + 2:].split(".")[0]
            if pid.isdigit() and not pid_alive(int(pid)):
                leftover.unlink(missing_ok=True)

    def _create_with(self, batch: Batch) -> tuple[int, int] | None:
        """Build a new store holding ``batch`` beside ``path`` and link it into place.  None when
        another process created the store meanwhile (the caller then appends to that one)."""
        self.file.parent.mkdir(parents=True, exist_ok=True)
        self._sweep_stale()
        tmp = self._temp_name()
        try:
            con = sqlite3.connect(tmp, timeout=BUSY_TIMEOUT, isolation_level=None)
            try:
                # the new file is fsynced whole below before it is linked into place: no sync per write
                # (the rollback journal stays: a failed statement, such as an index refused for a repeated
                # row, is undone by it while the transaction goes on)
                con.execute("PRAGMA synchronous = OFF")
                con.execute("BEGIN IMMEDIATE")
                counts = self._append(con, batch)
                con.execute("COMMIT")
                con.execute("PRAGMA journal_mode = WAL")  # persistent: every later connection uses WAL
            finally:
                rollback(con)
                con.close()  # the last connection checkpoints and removes the -wal file
            fsync_file(tmp)
            if not self._place(tmp):
                return None
            fsync_directory(self.file.parent)
            return counts
        finally:
            for suffix in ("", "-journal", "-wal", "-shm"):
                Path(f"{tmp}{suffix}").unlink(missing_ok=True)

    def _place(self, tmp: Path) -> bool:
        """Put the finished temporary store at ``path``; False if a store appeared there meanwhile."""
        try:
            os.link(tmp, self.file)  # atomic, and never replaces a store another process made
            return True
        except FileExistsError:
            return False
        except OSError:  # a file system without hard links: rename, unless a store appeared
            if self.file.exists():
                return False
            os.replace(tmp, self.file)
            return True

    def remove(self, removal: Removal) -> int:
        """Delete the rows ``removal`` selects, in one transaction; returns how many were deleted."""
        condition, params = removal.where()
        if not condition:
            raise DataError("say which rows to remove (--id, --run or --action)", self._loc())

        def delete(con: sqlite3.Connection) -> int:
            if not self._has_schema(con):
                return 0
            return con.execute(f"DELETE FROM experience WHERE {condition}", params).rowcount

        return self._run(lambda: self._transaction(delete, write=True), "cannot remove rows from the TXX store")

    # -- reading
    def _bad_row(self, row: tuple[object, ...]) -> DataError:
        """The one-line error for a row FIRST_BAD_ROW found, naming its id and what is wrong."""
        row_id, op, args, outcome, duration = row
        if not isinstance(op, str) or not isinstance(args, str):
            what = "operator and arguments must be text"
        elif outcome not in OUTCOMES:
            what = f"outcome {outcome!r} is not one of {', '.join(OUTCOMES)}"
        else:
            what = f"duration {duration!r} is not a finite number of seconds >= 0"
        return DataError(f"row id {row_id}: {what}; remove it with `plev txx remove --id {row_id}`", self._loc())

    def _fetch(self) -> tuple[dict[Key, list[float]], dict[Key, dict[str, int]]]:
        """The WINDOW newest success durations per action (newest first) and the rows per outcome,
        read in one snapshot.  A row that is not what plev writes is an error naming its id."""

        def select(con: sqlite3.Connection) -> tuple[dict[Key, list[float]], dict[Key, dict[str, int]]]:
            if not self._has_schema(con):
                raise DataError("the TXX store is empty (import a log with `plev txx import LOG.csv`)", self._loc())
            bad = con.execute(FIRST_BAD_ROW).fetchone()
            if bad is not None:
                raise self._bad_row(bad)
            counts: dict[Key, dict[str, int]] = {}
            windows: dict[Key, list[float]] = {}
            for op, args, outcome, n in con.execute(COUNTS).fetchall():
                key = (op, tuple(args.split()))
                counts.setdefault(key, {})[outcome] = n
                if outcome == "success":
                    windows[key] = [float(d) for (d,) in con.execute(WINDOW_OF, (op, args, WINDOW))]
            return windows, counts

        return self._run(lambda: self._transaction(select, write=False), "cannot read the TXX store")

    def stats(self) -> list[ActionStats]:
        """Per action (sorted): stored, window, kept and filtered-out counts, mean and std."""
        windows, counts = self._fetch()
        out = []
        for key in sorted(set(windows) | set(counts)):
            newest = windows.get(key, [])
            per_outcome = counts.get(key, {})
            fails = tuple((o, per_outcome.get(o, 0)) for o in OUTCOMES[1:])
            stored = per_outcome.get("success", 0)
            if newest:
                f = algorithm1(newest)
                out.append(ActionStats(key[0], key[1], stored, len(newest), len(f.kept), len(f.dropped), f.mean,
                                       f.std, fails))
            else:
                out.append(ActionStats(key[0], key[1], 0, 0, 0, 0, None, None, fails))
        return out

    def table(self) -> DurationTable:
        """Algorithm 1's estimate for every action with at least one success (source "store")."""
        return DurationTable({(s.operator, s.arguments): Estimate(s.mean, s.std, s.kept, STORE)
                              for s in self.stats() if s.mean is not None and s.std is not None})

