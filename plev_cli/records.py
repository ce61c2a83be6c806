"""Value classes that cost nothing to define: a base module every room may use (it imports only the stdlib).

A ``@dataclass`` writes its methods as source text and compiles it each time its module is imported:
about 3.5 million instructions per class on CPython 3.11, and the 44 of them on the way to
``plev find-plans race_restaurant door`` were a fifth of that whole process.  A :class:`Record` writes
its ``__init__`` by hand (compiled once, into the module's ``.pyc``, and as fast as the generated one)
and gets the rest from its ``__slots__``, read once when the class is defined: equality with an
instance of the same class whose fields are equal, and the ``repr`` a dataclass prints,
``Name(field=value, ...)``; a field named in the class's ``_uncompared`` is left out of equality and
hashing (a dataclass's ``field(compare=False)``).  A :class:`Frozen` record is also hashable and refuses assignment, as a
``frozen=True`` dataclass; its ``__init__`` sets the fields with :data:`setfield`.  A record is unhashable
(mutable, as a dataclass with ``eq`` and not ``frozen``)."""

from __future__ import annotations

from collections.abc import Callable
from operator import attrgetter
from typing import Any, ClassVar, TypeVar

R = TypeVar("R", bound="Record")

setfield = object.__setattr__  # what a Frozen record's __init__ sets its fields with


def _no_fields(_record: object) -> tuple[()]:
    return ()


class Record:
    """A mutable value: fields are ``__slots__`` (every subclass declares its own), set by ``__init__``."""

    __slots__ = ()
    _fields: ClassVar[tuple[str, ...]] = ()
    _uncompared: ClassVar[tuple[str, ...]] = ()
    _values: ClassVar[Callable[..., Any]] = _no_fields

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "__slots__" not in cls.__dict__:
            raise TypeError(f"{cls.__qualname__}: a record declares its fields in __slots__")
        fields: list[str] = []
        for klass in reversed(cls.__mro__):
            slots = klass.__dict__.get("__slots__", ())
            fields.extend(name for name in ((slots,) if isinstance(slots, str) else slots) if name not in fields)
        cls._fields = tuple(fields)
        compared = [name for name in fields if name not in getattr(cls, "_uncompared", ())]
        # always a tuple, as a dataclass compares (one field: its value twice), so that a value not equal to
        # itself (a NaN) still makes its record equal to itself, by the tuple's identity test
        cls._values = attrgetter(*compared, *compared[:1]) if len(compared) == 1 else \
            attrgetter(*compared) if compared else _no_fields

    def __eq__(self, other: object) -> bool:
        if other.__class__ is self.__class__:
            return bool(self._values(self) == self._values(other))
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]  # mutable: unhashable, as a non-frozen dataclass

    def __repr__(self) -> str:
        fields = ", ".join(f"{name}={getattr(self, name)!r}" for name in self._fields)
        return f"{self.__class__.__qualname__}({fields})"


class Frozen(Record):
    """An immutable, hashable value (a ``frozen=True`` dataclass); copied and pickled field by field."""

    __slots__ = ()

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"cannot assign to field {name!r} of a frozen {self.__class__.__qualname__}")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"cannot delete field {name!r} of a frozen {self.__class__.__qualname__}")

    def __hash__(self) -> int:  # type: ignore[override]  # Record's None: a mutable record is unhashable
        return hash(self._values(self))

    def __reduce__(self) -> tuple[Callable[..., Any], tuple[Any, ...]]:
        return _rebuild, (self.__class__, tuple(getattr(self, name) for name in self._fields))


def _rebuild(cls: type[Frozen], values: tuple[Any, ...]) -> Frozen:
    """A frozen record from its fields' values (what pickle and copy call), without its ``__init__``."""
    record = object.__new__(cls)
    for name, value in zip(cls._fields, values):
        setfield(record, name, value)
    return record


def replace(record: R, **changes: Any) -> R:
    """A copy of ``record`` with some fields changed, through its ``__init__`` (``dataclasses.replace``):
    the ``__init__`` of a record takes its fields by their names."""
    values = {name: changes.pop(name) if name in changes else getattr(record, name) for name in record._fields}
    if changes:
        raise TypeError(f"{record.__class__.__qualname__} has no field {next(iter(changes))!r}")
    return record.__class__(**values)
