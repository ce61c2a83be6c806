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
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Iterable, Iterator, Mapping

from . import paths
from .errors import DataError, Loc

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
    try:
        value = float(cell.value)
    except ValueError:
        raise DataError(f"{what} {cell.value!r} is not a number", cell.loc) from None
    if not math.isfinite(value):
        raise DataError(f"{what} {cell.value!r} is not a finite number", cell.loc)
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
