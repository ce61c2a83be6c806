"""SQLite plumbing of the TXX store: the schema, waiting for another process's lock, inserting
a validated batch of rows in the caller's transaction."""

from __future__ import annotations

import gc
import os
import sqlite3
import time
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeVar

from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.durations.logs import Columns

BUSY_TIMEOUT = 30.0  # seconds one statement waits for another process's lock
BUSY_DEADLINE = 120.0  # seconds an operation keeps retrying while the store stays busy

T = TypeVar("T")

SCHEMA_VERSION = 2
# Version 1 (plev before 2026-12-20) had ``id ... AUTOINCREMENT`` and a SHA-256 digest of each row's identity as
# a column; it is read as it is and rewritten as version 2 by its first write (``migrate``).
OLD_VERSIONS = (1,)
SCHEMA = (
    """CREATE TABLE experience (
    id        INTEGER PRIMARY KEY,                -- import order: larger is newer
    operator  TEXT NOT NULL,
    arguments TEXT NOT NULL,                      -- space-separated, upper case
    outcome   TEXT NOT NULL CHECK (outcome = 'success' OR outcome = 'failure' OR outcome = 'collision'
                                   OR outcome = 'precondition'),  -- not IN (...): built anew for every row
    start     REAL,
    "end"     REAL,
    duration  REAL CHECK (duration IS NULL OR (duration >= 0 AND duration <= 1.7976931348623157e308)),
    run       TEXT,
    repeat    INTEGER NOT NULL DEFAULT 0,         -- an untimed row: its equals before it in the same log
    source    TEXT NOT NULL                       -- file:line it came from, or 'record'
)""",
    # built after a new store's rows are in (one sort each instead of a million inserts at random places).
    # The identity (logs.iter_identities) makes re-imports idempotent; x'' (a blob, never equal to a number
    # or a text) stands for a value not given.  A timed row's start comes first: it tells most rows apart
    # by one number, which halves the sort that builds the index.
    """CREATE UNIQUE INDEX experience_identity ON experience (ifnull(start, x''), ifnull("end", x''), operator,
    arguments, outcome, ifnull(run, x''), ifnull(duration, x''), repeat)""",
    # one action's rows in import order (the rowid ends every index entry): the window's query names both
    # columns, so the more varied one leads, which halves the sort
    "CREATE INDEX experience_action ON experience (arguments, operator)",
)
COLUMNS = 'operator, arguments, outcome, start, "end", duration, run, repeat, source'
VALUES = "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)"
INSERT = f"INSERT OR IGNORE INTO experience ({COLUMNS}) {VALUES}"
# A new store has no identity index while its rows go in; the rows a log repeats are dropped afterwards.
INSERT_NEW = f"INSERT INTO experience ({COLUMNS}) {VALUES}"
REPEATS = """DELETE FROM experience WHERE id NOT IN (SELECT min(id) FROM experience GROUP BY ifnull(start, x''),
    ifnull("end", x''), operator, arguments, outcome, ifnull(run, x''), ifnull(duration, x''), repeat)"""
# The first row that is not what plev writes (a hand edit): readers refuse the store until it is removed.
FIRST_BAD_ROW = """SELECT id, operator, arguments, outcome, duration FROM experience
WHERE typeof(operator) != 'text' OR typeof(arguments) != 'text'
   OR outcome IS NULL OR outcome NOT IN ('success', 'failure', 'collision', 'precondition')
   OR (outcome = 'success' AND NOT (typeof(duration) IN ('real', 'integer') AND duration >= 0
                                    AND duration <= 1.7976931348623157e308))
ORDER BY id LIMIT 1"""
# One action's newest successful durations, newest first, at most ? of them (walks the action index).
WINDOW_OF = """SELECT duration FROM experience WHERE operator = ? AND arguments = ? AND outcome = 'success'
ORDER BY id DESC LIMIT ?"""
COUNTS = "SELECT operator, arguments, outcome, count(*) FROM experience GROUP BY operator, arguments, outcome"
_BUSY_CODES = (5, 6)  # SQLITE_BUSY, SQLITE_LOCKED (sqlite3 names them from Python 3.11 on)
_BUSY_TEXTS = ("database is locked", "database table is locked")  # SQLite's messages for the two
_NOTADB_CODE, _NOTADB_TEXT = 26, "file is not a database"  # SQLITE_NOTADB and its message


def is_busy(error: sqlite3.Error) -> bool:
    """A lock held by another connection (never a damaged or foreign file)."""
    code = getattr(error, "sqlite_errorcode", None)
    if code is None:  # Python 3.10: no error code on the exception, only SQLite's message
        return str(error).startswith(_BUSY_TEXTS)
    return (code & 0xFF) in _BUSY_CODES


def is_not_a_database(error: sqlite3.Error) -> bool:
    """The file is not an SQLite database at all."""
    code = getattr(error, "sqlite_errorcode", None)
    return str(error).startswith(_NOTADB_TEXT) if code is None else code == _NOTADB_CODE


def with_retries(action: Callable[[], T], where: Loc) -> T:
    """Run ``action``; while the store is busy, wait and try again until BUSY_DEADLINE."""
    deadline = time.monotonic() + BUSY_DEADLINE
    pause = 0.05
    while True:
        try:
            return action()
        except sqlite3.Error as e:
            if not is_busy(e):
                raise
            if time.monotonic() + pause > deadline:
                raise DataError(f"the TXX store stayed busy for {BUSY_DEADLINE:g} s (another plev is using it); "
                                "try again", where) from None
        time.sleep(pause)
        pause = min(pause * 2, 1.0)


def rollback(con: sqlite3.Connection) -> None:
    """Roll back an open transaction (a no-op outside one)."""
    if con.in_transaction:
        con.execute("ROLLBACK")


def pid_alive(pid: int) -> bool:
    """Whether a process with this id exists (POSIX; used to spot a killed import's leftovers)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


@dataclass(frozen=True, slots=True)
class Batch:
    """Validated rows as the store's records, ready to be inserted, in chunks (column by column): a list of
    them, or a :class:`LogStream` that validates as it reads (a bad row then rolls the transaction back).
    Iterated afresh by each attempt; ``outcomes`` counts the rows of the last one by outcome."""

    chunks: Iterable[Columns]
    name: str
    outcomes: dict[str, int] = field(default_factory=dict)


# The page cache of a bulk import (KiB): the digest index of a million rows (about 90 MB) mostly stays in
# memory instead of being written out and read back as its pages fill.
IMPORT_CACHE_KIB = 96 * 1024


def insert(con: sqlite3.Connection, batch: Batch, fresh: bool = False) -> tuple[int, int]:
    """Insert inside the caller's transaction, a chunk at a time, in the batch's order (ids are import
    order); (rows added, durations added).  ``fresh``: the table was just created, without its indexes
    (``SCHEMA[1:]``), which this builds after the rows are in, dropping the rows the batch repeats."""
    batch.outcomes.clear()
    con.execute(f"PRAGMA cache_size = -{IMPORT_CACHE_KIB}")
    last_id = con.execute("SELECT coalesce(max(id), 0) FROM experience").fetchone()[0]
    before = con.total_changes
    outcomes, statement = Counter[str](), INSERT_NEW if fresh else INSERT
    with _no_collection():
        for columns in batch.chunks:
            outcomes.update(columns[2])
            con.executemany(statement, zip(*columns[:8], _sources(columns[8], columns[9])))
    batch.outcomes.update(outcomes)
    added = con.total_changes - before
    repeated = _index_new(con) if fresh else None
    if repeated == 0:   # a new store holding every row: no need to count them again
        return added, outcomes["success"]
    durations = con.execute("SELECT count(*) FROM experience WHERE id > ? AND outcome = 'success'",
                            (last_id,)).fetchone()[0]
    return added - (repeated or 0), durations


def _sources(files: Sequence[str], lines: Sequence[int | None]) -> list[str]:
    """The ``source`` column of records: file:line, or the file alone when there is no line (``record``)."""
    return [file if line is None else f"{file}:{line}" for file, line in zip(files, lines)]


@contextmanager
def _no_collection() -> Iterator[None]:
    """Python's cyclic garbage collector paused: a million rows make millions of short-lived lists and
    tuples, none of them in a cycle, and each collection would walk them all (11 % of an import's time)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _index_new(con: sqlite3.Connection) -> int:
    """Build a new store's indexes; the rows whose digest an earlier row has (a log that repeats a row) are
    deleted first if there are any (the unique index then refuses to build).  Returns how many were."""
    unique, *others = SCHEMA[1:]
    repeated = 0
    try:
        con.execute(unique)
    except sqlite3.IntegrityError:   # only this statement failed: the transaction and its rows stay
        repeated = con.execute(REPEATS).rowcount
        con.execute(unique)
    for statement in others:
        con.execute(statement)
    return repeated


def migrate(con: sqlite3.Connection, version: int) -> None:
    """Rewrite a store of an older schema as the current one, inside the caller's write transaction; ids
    and rows stay as they were.  Version 1 kept a digest of each row's identity instead of ``repeat``:
    an untimed row's repeat is how many equal untimed rows came before it (what its digest counted)."""
    if version != 1:
        raise ValueError(f"no migration from schema version {version}")
    con.execute("ALTER TABLE experience RENAME TO experience_v1")
    con.execute("DROP INDEX IF EXISTS experience_action")
    con.execute(SCHEMA[0])
    con.execute(f"""INSERT INTO experience (id, {COLUMNS})
        SELECT id, operator, arguments, outcome, start, "end", duration, run,
               CASE WHEN start IS NULL THEN row_number() OVER (PARTITION BY start IS NULL, run, operator, arguments,
                                                               outcome, duration ORDER BY id) - 1 ELSE 0 END,
               source
        FROM experience_v1 ORDER BY id""")
    con.execute("DROP TABLE experience_v1")
    _index_new(con)
    con.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")


def fsync_file(path: Path) -> None:
    """Flush a closed file's data to the disk."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
