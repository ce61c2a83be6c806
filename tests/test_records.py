"""plev_cli.records behaves as the dataclasses it replaces (Python's dataclasses documentation: eq compares
the fields as a tuple when the classes are the same; frozen forbids assignment and hashes the fields;
eq without frozen leaves the class unhashable; ``replace`` goes through ``__init__``)."""

from __future__ import annotations

import copy
import math
import pickle

import pytest

from plev_cli.errors import Loc
from plev_cli.records import Frozen, Record, replace, setfield
from plev_cli.shop2.modes import ModeOptions
from plev_cli.shop2.search import SearchStats


class Point(Frozen):
    __slots__ = ("x", "y")
    x: float
    y: float

    def __init__(self, x: float, y: float = 0.0) -> None:
        setfield(self, "x", x)
        setfield(self, "y", y)


class Counter(Record):
    __slots__ = ("n",)
    n: int

    def __init__(self, n: int = 0) -> None:
        self.n = n


class Point3(Point):
    __slots__ = ("z",)
    z: float

    def __init__(self, x: float, y: float, z: float) -> None:
        super().__init__(x, y)
        setfield(self, "z", z)


def test_equal_fields_equal_records_of_one_class_only():
    assert Point(1, 2) == Point(1, 2) and Point(1, 2) != Point(2, 1)
    assert Point(1, 2) != (1, 2)
    assert Point3(1, 2, 3) != Point(1, 2) and Point3(1, 2, 3) == Point3(1, 2, 3)


def test_a_record_equal_to_itself_even_with_a_nan_field():
    """A dataclass compares field tuples, whose identity test makes a NaN field equal to itself."""
    nan = math.nan
    assert Point(nan) == Point(nan)
    assert Counter(nan) == Counter(nan)  # type: ignore[arg-type]


def test_frozen_hashes_its_fields_and_refuses_assignment():
    assert hash(Point(1, 2)) == hash(Point(1, 2))
    assert len({Point(1, 2), Point(1, 2), Point(2, 1)}) == 2
    p = Point(1, 2)
    with pytest.raises(AttributeError):
        p.x = 5  # type: ignore[misc]
    with pytest.raises(AttributeError):
        del p.y
    assert p.x == 1


def test_a_mutable_record_is_unhashable_and_assignable():
    c = Counter(1)
    c.n += 1
    assert c == Counter(2)
    with pytest.raises(TypeError):
        hash(c)


def test_repr_as_a_dataclass_prints_it():
    assert repr(Point3(1, 2, 3)) == "Point3(x=1, y=2, z=3)"
    assert repr(Loc("door.lisp", 3, 7)) == "Loc(file='door.lisp', line=3, col=7)"


def test_slots_only():
    with pytest.raises(AttributeError):
        Counter().other = 1  # type: ignore[attr-defined]
    with pytest.raises(TypeError, match="__slots__"):
        type("NoSlots", (Record,), {})


def test_pickle_and_copy_keep_the_fields():
    for value in (Point3(1, 2, 3), Loc("a.lisp", 1, 2), Counter(4)):
        assert pickle.loads(pickle.dumps(value)) == value
        assert copy.copy(value) == value and copy.deepcopy(value) == value


def test_replace_through_init():
    assert replace(Point(1, 2), y=5) == Point(1, 5)
    with pytest.raises(TypeError, match="no field 'w'"):
        replace(Point(1, 2), w=1)


def test_an_uncompared_field_is_left_out_of_equality_and_hash():
    """ModeOptions.stats was field(compare=False): two options differing only in it are equal."""
    a, b = ModeOptions(which="all", stats=SearchStats()), ModeOptions(which="all", stats=None)
    assert a == b and hash(a) == hash(b)
    assert ModeOptions(which="all") != ModeOptions(which="first")
