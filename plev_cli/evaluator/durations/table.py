"""The lookup table the evaluator reads: action → Estimate (mean, std, n, source).

An *action* is an operator with all its arguments, keyed as ``("!MOVE_TORSO", ("TORSODOWNPOSTURE",))``:
operator upper case with its ``!``, arguments a tuple of upper-case strings (numbers as printed).
"""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Protocol, cast

from plev_cli.errors import DataError
from plev_cli.evaluator.files import Cell

Key = tuple[str, tuple[str, ...]]
WILDCARD = "*"  # an argument of a durations row that matches any value (every argument of the row must be one)

# Where a duration came from, in precedence order (docs/txx.md, "Which source wins"):
STORE = "store"  # the TXX experience store (Algorithm 1 over the 50 newest durations)
CSV = "csv"  # the durations CSV, the prior (default the thesis's)
ESTIMATE = "estimate"  # estimated from the world (evaluator/durations/estimate.py), for drives no source has
UNKNOWN_SOURCE = "unknown"  # no source: costs 0 so that it gets explored (thesis 4.2)
SOURCES = (STORE, CSV, ESTIMATE, UNKNOWN_SOURCE)


@dataclass(frozen=True, slots=True)
class Estimate:
    """The expected duration of one action."""

    mean: float  # seconds; 0.0 when unknown (unseen actions cost 0 so they get explored)
    std: float | None  # None when the source gives none
    n: int  # samples behind it (0 when unknown or not given)
    source: str  # one of SOURCES

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise ValueError(f"an Estimate's source is one of {', '.join(SOURCES)}, not {self.source!r}")

    @property
    def known(self) -> bool:
        """False for an action no source has a duration for."""
        return self.source != UNKNOWN_SOURCE


UNKNOWN = Estimate(0.0, None, 0, UNKNOWN_SOURCE)
_SLOTS = cast(Any, Estimate)   # the slot descriptors, which set a frozen instance's fields without its checks
_SET_FIELDS = (_SLOTS.mean.__set__, _SLOTS.std.__set__, _SLOTS.n.__set__, _SLOTS.source.__set__)


def prior_estimate(mean: float, std: float | None, n: int) -> Estimate:
    """``Estimate(mean, std, n, CSV)`` for values a reader has checked, made without the dataclass's
    constructor (a million-row durations CSV spends a quarter of its time there otherwise)."""
    estimate = object.__new__(Estimate)
    set_mean, set_std, set_n, set_source = _SET_FIELDS
    set_mean(estimate, mean)
    set_std(estimate, std)
    set_n(estimate, n)
    set_source(estimate, CSV)
    return estimate


class Lookup(Protocol):
    """What the evaluator costs a plan with: a DurationTable, or an estimator over one."""

    def get(self, op: str, args: tuple[str, ...]) -> Estimate: ...


def make_key(op: object, args: Iterable[object]) -> Key:
    """Normalise an action: operator and arguments upper case, arguments as printed strings."""
    return (str(op).upper(), tuple(str(a).upper() for a in args))


def format_action(key: Key) -> str:
    """``!OP ARG1 ARG2``, as listings print an action."""
    return " ".join((key[0],) + key[1])


@dataclass(frozen=True, slots=True)
class DurationTable:
    """An immutable mapping (operator, args-tuple) -> Estimate."""

    entries: Mapping[Key, Estimate] = field(default_factory=dict)

    def __post_init__(self) -> None:
        frozen = MappingProxyType({make_key(op, args): est for (op, args), est in self.entries.items()})
        object.__setattr__(self, "entries", frozen)

    @classmethod
    def adopt(cls, entries: dict[Key, Estimate]) -> DurationTable:
        """A table over ``entries`` itself, not a copy: for a reader that built the dict with keys
        already made by :func:`make_key` and hands it over (a million rows: one dict, not two)."""
        table = cls()
        object.__setattr__(table, "entries", MappingProxyType(entries))
        return table

    def get(self, op: str, args: Iterable[object]) -> Estimate:
        """The estimate for an action; else the operator's row with every argument ``*`` (a wildcard row,
        as ``plev init`` writes them); ``UNKNOWN`` (0 s, source "unknown") when no source has either."""
        key = make_key(op, args)
        found = self.entries.get(key)
        if found is None:
            found = self.entries.get((key[0], (WILDCARD,) * len(key[1])), UNKNOWN)
        return found

    def __contains__(self, key: object) -> bool:
        if not isinstance(key, tuple) or len(key) != 2:
            return False
        op, args = key
        return make_key(op, args) in self.entries

    def __len__(self) -> int:
        return len(self.entries)

    def __iter__(self) -> Iterator[Key]:
        return iter(sorted(self.entries))

    def items(self) -> list[tuple[Key, Estimate]]:
        """(key, estimate) pairs sorted by operator, then arguments."""
        return sorted(self.entries.items())

    def overlay(self, top: DurationTable) -> DurationTable:
        """A table where ``top``'s entries win and this table fills the actions ``top`` lacks."""
        merged = dict(self.entries)
        merged.update(top.entries)
        return DurationTable(merged)


def parse_operator(cell: Cell) -> str:
    """A primitive operator name like ``!MOVE_TORSO`` (upper-cased), or a DataError at the cell."""
    op = operator_name(cell.value)
    if op is None:
        raise DataError(f"operator {cell.value!r} is not a primitive operator name like !MOVE_TORSO", cell.loc)
    return op


def operator_name(value: str) -> str | None:
    """A cell's (stripped) text as a primitive operator name, upper case and interned (a few operators,
    a million rows: one string each); None if it is not one."""
    op = sys.intern(value.upper())
    if not op.startswith("!") or len(op) < 2 or any(ch.isspace() for ch in op):
        return None
    return op


def parse_arguments(cell: Cell) -> tuple[str, ...]:
    """Space-separated arguments, upper-cased (any whitespace separates: tabs, U+2028, ...)."""
    return tuple(sys.intern(a.upper()) for a in cell.value.split())


OPERATORS_KEPT = 4096   # raw operator texts a reader remembers (bounded memory for any file)


class Operators:
    """Operator cells already read, by their raw text (surrounding spaces and case as in the file): a large
    file names a few operators a million times.  At most OPERATORS_KEPT texts are kept."""

    def __init__(self) -> None:
        self._known: dict[str, str] = {}

    def get(self, text: str) -> str | None:
        """The operator a cell's raw text names, or None if it is not plainly one (read it cell by cell)."""
        op = self._known.get(text)
        if op is not None:
            return op
        op = operator_name(text.strip())
        if op is not None and len(self._known) < OPERATORS_KEPT:
            self._known[text] = op
        return op
