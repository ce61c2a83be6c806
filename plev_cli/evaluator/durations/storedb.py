"""SQLite plumbing of the TXX store: the schema, waiting for another process's lock, inserting
a validated batch of rows in the caller's transaction."""

from __future__ import annotations

import os
import sqlite3
import time
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from itertools import islice
from operator import itemgetter
from pathlib import Path
from typing import TypeVar

from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.durations.logs import Record

BUSY_TIMEOUT = 30.0  # seconds one statement waits for another process's lock
BUSY_DEADLINE = 120.0  # seconds an operation keeps retrying while the store stays busy

T = TypeVar("T")

SCHEMA_VERSION = 1
SCHEMA = (
    """CREATE TABLE experience (
    id        INTEGER PRIMARY KEY AUTOINCREMENT,  -- import order: larger is newer
    digest    TEXT NOT NULL UNIQUE,               -- row_digests(): makes re-imports idempotent
    operator  TEXT NOT NULL,
    arguments TEXT NOT NULL,                      -- space-separated, upper case
    outcome   TEXT NOT NULL CHECK (outcome IN ('success', 'failure', 'collision', 'precondition')),
    start     REAL,
    "end"     REAL,
    duration  REAL CHECK (duration IS NULL OR (duration >= 0 AND duration <= 1.7976931348623157e308)),
    run       TEXT,
    source    TEXT NOT NULL                       -- file:line it came from, or 'record'
)""",
    "CREATE INDEX experience_action ON experience (operator, arguments, id)",
)
INSERT = ('INSERT OR IGNORE INTO experience (digest, operator, arguments, outcome, start, "end", duration, run, '
          "source) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)")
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
    """Validated rows as the store's records, ready to be inserted: a list, or a :class:`LogStream` that
    validates as it reads (a bad row then rolls the transaction back).  Iterated afresh by each
    attempt; ``outcomes`` counts the rows of the last one by outcome."""

    rows: Iterable[Record]
    name: str
    outcomes: dict[str, int] = field(default_factory=dict)


CHUNK = 10_000   # rows handed to SQLite per executemany
# The page cache of a bulk import (KiB): the digest index of a million rows (about 90 MB) mostly stays in
# memory instead of being written out and read back as its pages fill.
IMPORT_CACHE_KIB = 96 * 1024


def insert(con: sqlite3.Connection, batch: Batch) -> tuple[int, int]:
    """Insert inside the caller's transaction, CHUNK rows at a time, in the batch's order (ids are import
    order); (rows added, durations added)."""
    batch.outcomes.clear()
    con.execute(f"PRAGMA cache_size = -{IMPORT_CACHE_KIB}")
    last_id = con.execute("SELECT coalesce(max(id), 0) FROM experience").fetchone()[0]
    before = con.total_changes
    outcomes, rows = Counter[str](), iter(batch.rows)
    while True:
        chunk = list(islice(rows, CHUNK))
        if not chunk:
            break
        outcomes.update(map(itemgetter(3), chunk))
        con.executemany(INSERT, chunk)
    batch.outcomes.update(outcomes)
    added = con.total_changes - before
    durations = con.execute("SELECT count(*) FROM experience WHERE id > ? AND outcome = 'success'",
                            (last_id,)).fetchone()[0]
    return added, durations


def fsync_file(path: Path) -> None:
    """Flush a closed file's data to the disk."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
