"""Type specifiers of CLHS 4.2.3 as ``typecase``/``etypecase`` use them: the standard type of each
kind of value plev's Lisp has (:mod:`plev_cli.shop2.lisp.values`), numeric intervals such as
``(integer 0 9)``, and the compound specifiers ``(or ...)``, ``(and ...)``, ``(not x)``,
``(member ...)`` and ``(eql x)``.  A specifier is turned
into a predicate when the form is compiled; one plev does not know is a positioned error then."""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction
from typing import TypeAlias

from plev_cli.errors import DomainError, Loc
from plev_cli.shop2.clause import value
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.floats import DoubleFloat
from plev_cli.shop2.lisp.runtime import FuncRef, Value
from plev_cli.shop2.lisp.values import Number
from plev_cli.shop2.reader import NIL, LispChar, LispString, SList

TypeTest: TypeAlias = Callable[[Value], bool]


def _symbol(x: Value) -> bool:
    return x == () or (isinstance(x, str) and not isinstance(x, LispString))


def _integer(x: Value) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


ATOMIC: dict[str, TypeTest] = {
    "T": lambda x: True,
    "NIL": lambda x: False,
    "NULL": lambda x: x == (),
    "SYMBOL": _symbol,
    "KEYWORD": lambda x: _symbol(x) and x != () and str(x).startswith(":"),
    "BOOLEAN": lambda x: x == () or (x == "T" and not isinstance(x, LispString)),
    "STRING": lambda x: isinstance(x, LispString),
    "CHARACTER": lambda x: type(x) is LispChar,
    "NUMBER": lisp.is_number,
    "REAL": lisp.is_number,
    "RATIONAL": lambda x: _integer(x) or isinstance(x, Fraction),
    "INTEGER": _integer,
    "RATIO": lambda x: isinstance(x, Fraction),
    "FLOAT": lambda x: isinstance(x, float),
    "SINGLE-FLOAT": lambda x: isinstance(x, float) and not isinstance(x, DoubleFloat),
    "DOUBLE-FLOAT": lambda x: isinstance(x, DoubleFloat),
    "LIST": lambda x: isinstance(x, tuple),
    "CONS": lambda x: isinstance(x, tuple) and x != (),
    "ATOM": lambda x: not (isinstance(x, tuple) and x != ()),
    "SEQUENCE": lambda x: isinstance(x, (tuple, LispString)),
    "FUNCTION": lambda x: isinstance(x, FuncRef),
}


def type_test(spec: object, loc: Loc | None, what: str) -> TypeTest:
    """The predicate of the type specifier ``spec``."""
    if spec == NIL:
        return ATOMIC["NIL"]
    if isinstance(spec, str) and not isinstance(spec, LispString) and spec in ATOMIC:
        return ATOMIC[spec]
    if isinstance(spec, SList) and spec and spec[0] in ("OR", "AND", "NOT", "MEMBER", "EQL"):
        return _compound(spec, loc, what)
    if isinstance(spec, SList) and spec and spec[0] in NUMERIC and len(spec) <= 3:
        return _interval(spec, loc, what)
    raise DomainError(f"{what}: the type {lisp.fmt(value(spec))} is not supported (plev knows "
                      f"{', '.join(t.lower() for t in ATOMIC)}, ({'/'.join(t.lower() for t in NUMERIC)} low high), "
                      f"and or/and/not/member/eql of types)", loc)


NUMERIC = ("INTEGER", "RATIONAL", "REAL", "FLOAT", "SINGLE-FLOAT", "DOUBLE-FLOAT")


def _interval(spec: SList, loc: Loc | None, what: str) -> TypeTest:
    """``(integer low high)`` and the like: each bound ``*`` (none), a number (inclusive) or
    ``(number)`` (exclusive), CLHS 12.1.6."""
    kind = ATOMIC[spec[0]]
    bounds = [_bound(b, loc, what) for b in list(spec[1:]) + ["*"] * (3 - len(spec))]
    (low, low_open), (high, high_open) = bounds

    def test(x: Value) -> bool:
        if not kind(x) or not lisp.is_number(x):
            return False
        if low is not None and (x < low or (low_open and x == low)):
            return False
        return high is None or not (x > high or (high_open and x == high))
    return test


def _bound(bound: object, loc: Loc | None, what: str) -> tuple[Number | None, bool]:
    if bound == "*":
        return None, False
    if lisp.is_number(bound):
        return bound, False
    if isinstance(bound, SList) and len(bound) == 1 and lisp.is_number(bound[0]):
        return bound[0], True
    raise DomainError(f"{what}: a bound of a numeric type is *, a number or (number), got {lisp.fmt(value(bound))}",
                      loc)


def _compound(spec: SList, loc: Loc | None, what: str) -> TypeTest:
    kind = spec[0]
    if kind in ("MEMBER", "EQL"):
        if kind == "EQL" and len(spec) != 2:
            raise DomainError(f"{what}: (eql object) takes one object", loc)
        objects = tuple(() if o == NIL else o for o in spec[1:])
        return lambda x: any(lisp.eql(x, o) for o in objects)
    parts = [type_test(s, spec.item_loc(i + 1), what) for i, s in enumerate(spec[1:])]
    if kind == "NOT":
        if len(parts) != 1:
            raise DomainError(f"{what}: (not type) takes one type", loc)
        inner = parts[0]
        return lambda x: not inner(x)
    if kind == "OR":
        return lambda x: any(p(x) for p in parts)
    return lambda x: all(p(x) for p in parts)
