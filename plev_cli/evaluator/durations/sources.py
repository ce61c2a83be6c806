"""Action durations: the durations CSV (the thesis's by default) and which source wins.

The evaluator looks every action up in one DurationTable built by ``lookup_table`` with this
precedence (docs/txx.md, "Which source wins"):

1. ``store``: the TXX experience store (Algorithm 1 over the action's 50 newest durations);
2. ``csv``: the durations CSV, the prior for actions the store has not seen (``--durations none``: off);
3. ``estimate``: drives estimated from the world (``evaluator/durations/estimate.py``, applied on top of the table);
4. ``unknown``: no source; the action costs 0 so that it gets explored (thesis 4.2).

The table itself is ``evaluator/durations/table.py``, the store ``evaluator/durations/store.py``, logs ``evaluator/durations/logs.py``;
their public names are re-exported here for the modules that import them from ``durations``.
"""

from __future__ import annotations

import csv
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import IO, TextIO

from plev_cli import paths
from plev_cli.errors import DataError
from plev_cli.evaluator.durations.logs import (
    OUTCOMES,
    LogRow,
    ParsedLog,
    check_row,
    parse_log,
    read_log,
    row_identities,
)
from plev_cli.evaluator.durations.store import (
    NO_STORE,
    WINDOW,
    ActionStats,
    Filtered,
    ImportReport,
    Removal,
    TxxStore,
    algorithm1,
    default_store_path,
    pstd,
    store_or_none,
    store_path,
)
from plev_cli.evaluator.durations.table import (
    CSV,
    ESTIMATE,
    SOURCES,
    STORE,
    UNKNOWN,
    UNKNOWN_SOURCE,
    DurationTable,
    Estimate,
    Key,
    Operators,
    format_action,
    make_key,
    parse_arguments,
    parse_operator,
    prior_estimate,
)
from plev_cli.evaluator.files import (
    MAX_SECONDS,
    CsvRow,
    CsvStream,
    format_number,
    open_csv,
    read_text,
    seconds,
    write_atomically,
)

__all__ = [
    "CSV", "DURATION_COLUMNS", "ESTIMATE", "NO_DURATIONS", "OUTCOMES", "SOURCES", "STORE", "UNKNOWN",
    "UNKNOWN_SOURCE", "WINDOW", "ActionStats", "DurationTable", "Estimate", "Filtered", "ImportReport", "Key",
    "LogRow", "NO_STORE", "ParsedLog", "Removal", "TxxStore", "algorithm1", "check_row", "default_store_path", "export_csv",
    "format_action", "format_number", "load_csv", "load_table", "lookup_table", "make_key", "parse_log",
    "prior_path", "pstd", "read_log", "read_text", "row_identities", "store_or_none", "store_path", "write_csv",
]

DURATION_COLUMNS = ("operator", "arguments", "mean", "std", "n")
NO_DURATIONS = "none"  # --durations none: no prior, only the store


# --------------------------------------------------------------------------- the durations CSV


def _parse_count(row: CsvRow) -> int:
    cell = row.cells["n"]
    if not cell.value:
        return 0
    if not cell.value.isascii():   # int() also reads full-width digits
        raise DataError(f"n {cell.value!r} is not a whole number (digits are ASCII 0-9)", cell.loc)
    try:
        value = int(cell.value)
    except ValueError:
        raise DataError(f"n {cell.value!r} is not a whole number", cell.loc) from None
    if value < 0:
        raise DataError(f"n {cell.value} is negative", cell.loc)
    return value


def _estimate_from_row(row: CsvRow) -> tuple[Key, Estimate]:
    key = (parse_operator(row.cells["operator"]), parse_arguments(row.cells["arguments"]))
    mean_cell, std_cell = row.cells["mean"], row.cells["std"]
    if not mean_cell.value:
        raise DataError("mean is empty", mean_cell.loc)
    mean = seconds(mean_cell, "mean")
    std = seconds(std_cell, "std") if std_cell.value else None
    return key, Estimate(mean, std, _parse_count(row), CSV)


def load_csv(path: str | Path) -> DurationTable:
    """Read a durations CSV (header ``operator,arguments,mean,std,n``, any order).

    Any malformed cell raises DataError at its file:line:col and nothing is loaded.
    An action listed twice is an error too (which row would win is not obvious).
    """
    entries: dict[Key, Estimate] = {}
    with open_csv(path, DURATION_COLUMNS) as stream:   # streamed: a million rows in the memory of their table
        for key, est, _line in _estimates(stream):
            if entries.setdefault(key, est) is not est:
                row = stream.row()
                assert row is not None   # a blank line gives no action
                raise DataError(f"action {format_action(key)} already given on line {_first_line(path, key)}",
                                row.cells["operator"].loc)
    return DurationTable.adopt(entries)   # keys made upper case (and interned) by parse_operator/parse_arguments


def _estimates(stream: CsvStream) -> Iterator[tuple[Key, Estimate, int]]:
    """Every action of a durations CSV with its estimate and line.  A plainly good row (a known operator,
    ASCII arguments and numbers in range) is read from its values at once; any other row cell by cell,
    with positions, which is where a bad one raises its DataError."""
    width, ops, reader, intern = len(stream.header), Operators(), stream.reader, sys.intern
    shared: dict[tuple[str, ...], tuple[str, ...]] = {}   # the same arguments given for many operators
    i_op, i_args, i_mean, i_std, i_n = (stream.columns[c] for c in DURATION_COLUMNS)
    for values in stream:
        if values is not None and len(values) == width:
            op, args, mean, std, n = ops.get(values[i_op]), values[i_args], values[i_mean], values[i_std], values[i_n]
            if op is not None and mean.isascii() and std.isascii() and n.isascii() and args.isascii():
                try:
                    m, s, count = float(mean), float(std) if std else None, int(n) if n else 0
                except ValueError:
                    m = -1.0
                if 0.0 <= m <= MAX_SECONDS and (s is None or 0.0 <= s <= MAX_SECONDS) and count >= 0:  # nan fails
                    arguments = tuple(map(intern, args.upper().split()))
                    arguments = shared.setdefault(arguments, arguments)   # one tuple per argument list
                    yield (op, arguments), prior_estimate(m, s, count), reader.line_num
                    continue
        row = stream.row()   # not plainly good: cell by cell
        if row is not None:
            key, est = _estimate_from_row(row)
            yield key, est, row.line


def _first_line(path: str | Path, key: Key) -> int:
    """The line an action is first given on (read again: only an error needs it)."""
    with open_csv(path, DURATION_COLUMNS) as stream:
        return next(line for found, _, line in _estimates(stream) if found == key)


def write_csv(table: DurationTable, stream: IO[str], measured: bool = True) -> None:
    """Write a table in the durations CSV format (rows sorted by operator, then arguments).

    Numbers are the shortest text that reads back as the same float; with ``measured`` (the store's
    means and stds are statistics of measurements) they are first rounded to 12 significant digits,
    so float noise such as 24.279999999999998 is written 24.28.
    """
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(DURATION_COLUMNS)
    for key, est in table.items():
        writer.writerow([key[0], " ".join(key[1]), format_number(est.mean, measured),
                         format_number(est.std, measured), str(est.n) if est.n else ""])


def export_csv(table: DurationTable, target: str | Path | TextIO) -> int:
    """Write ``table`` as a durations CSV to a text stream or, atomically, to a path; returns its rows."""
    if isinstance(target, (str, Path)):
        write_atomically(Path(target), lambda stream: write_csv(table, stream))
    else:
        write_csv(table, target)
    return len(table)


# --------------------------------------------------------------------------- which source wins


def prior_path(option: str | Path | None) -> Path | None:
    """The ``--durations`` option as a path: None (not given) → the thesis CSV; ``none`` → no prior."""
    if option is None:
        return paths.DEFAULT_DURATIONS
    if str(option).lower() == NO_DURATIONS:
        return None
    return Path(option)


def lookup_table(store: str | Path | None, durations: str | Path | None, *,
                 require_store: bool = False) -> DurationTable:
    """The durations a plan is evaluated with: the store's estimates (source "store") win, the
    durations CSV (source "csv") fills the actions the store has not seen.

    ``store``: a TXX store path, or None for no store.  A store file that does not exist yet is a
    store without experience (a new user's default store), unless ``require_store`` (an explicit
    ``--store`` a command only reads: a typo must not silently drop every learned duration).
    ``durations``: a durations CSV path, or None for no prior (``prior_path`` reads the option).
    Actions neither has are ``UNKNOWN`` (0 s, source "unknown").
    """
    prior = load_csv(durations) if durations is not None else DurationTable({})
    if store is None:
        return prior
    txx = TxxStore(Path(store), create=False)
    if not require_store and not txx.path.exists():
        return prior
    return prior.overlay(txx.table())


def load_table(durations_path: str | Path | None = None, store_path: str | Path | None = None) -> DurationTable:
    """The durations every command evaluates with (docs/txx.md): the TXX store wins per action, the
    durations CSV fills what the store has not seen, and an action neither has costs 0 (``unknown``).

    ``store_path``: the store, default ``default_store_path()`` ($PLEV_STORE, else the user's data
    directory); a default store that does not exist yet has no experience, a store named explicitly
    must exist (a typo must not silently drop every learned duration).  ``durations_path``: the CSV,
    default the thesis's; ``none``: no prior at all."""
    if store_path is not None and str(store_path).lower() == NO_STORE:
        return lookup_table(None, prior_path(durations_path))
    store = Path(store_path) if store_path is not None else default_store_path()
    return lookup_table(store, prior_path(durations_path), require_store=store_path is not None)
