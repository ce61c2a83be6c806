"""Runtime and compiled terms of the SHOP2 core, and unification.

Compiled templates (``Slot``: a variable's place in a clause environment; ``Compound``: a list
with variables inside) are built by the compiler; logic variables (``Var``) live in an
environment at run time.  ``deref``/``resolve``/``instantiate``/``unify`` work on both.
Imports nothing of plev: every other module of the core may use it.
"""

from __future__ import annotations

from typing import Union, final


@final
class Slot:
    """A variable occurrence: slot ``i`` of the clause environment."""

    __slots__ = ("i", "name")

    def __init__(self, i: int, name: str) -> None:
        self.i, self.name = i, name

    def __repr__(self) -> str:
        return self.name


@final
class Compound:
    """A compound term with variables inside: ``items`` and an optional dotted ``tail``."""

    __slots__ = ("items", "tail")

    def __init__(self, items: tuple[object, ...], tail: object = None) -> None:
        self.items, self.tail = items, tail

    def __repr__(self) -> str:
        return f"C{self.items}" + (f" . {self.tail}" if self.tail is not None else "")


class _Unbound:
    """The value of a variable that is not bound (a singleton, UNB)."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "<unbound>"


UNB = _Unbound()


@final
class Var:
    """A logic variable cell.  ``val`` is UNB, a value, or another Var (alias)."""

    __slots__ = ("val", "name")

    def __init__(self, name: str = "?") -> None:
        self.val: object = UNB
        self.name = name

    def __repr__(self) -> str:
        return self.name if self.val is UNB else f"{self.name}={self.val!r}"


def deref(x: object) -> object:
    """Follow a chain of bound variables to a value or an unbound variable."""
    while type(x) is Var:
        v = x.val
        if v is UNB:
            return x
        x = v
    return x


def resolve(x: object) -> object:
    """Deep dereference: a runtime term with every bound variable replaced by its value (a term
    without variables is returned as it is)."""
    x = deref(x)
    if type(x) is tuple and has_var(x):
        return tuple([resolve(e) for e in x])
    if type(x) is Dotted:
        x = settle(x)
        if type(x) is tuple:
            return resolve(x)
        assert type(x) is Dotted
        return Dotted(tuple([resolve(e) for e in x.items]), x.tail)
    return x


def resolve_value(x: object) -> object:
    """Like resolve, but None when the result still contains an unbound variable."""
    r = resolve(x)
    return None if has_var(r) else r


def has_var(x: object) -> bool:
    """Does the runtime term contain a variable (bound or not)?"""
    if type(x) is not tuple:
        return type(x) is Var or type(x) is Dotted
    todo = [x]
    while todo:
        for e in todo.pop():
            te = type(e)
            if te is str:   # a symbol: most items of most lists, so the one test they take
                continue
            if te is tuple:
                if e:
                    todo.append(e)
            elif te is Var or te is Dotted:
                return True
    return False


def instantiate(t: object, env: Env) -> object:
    """A compiled template with its slots replaced by the environment's cells."""
    if type(t) is Slot:
        return env[t.i]
    if type(t) is Compound:
        items = tuple([instantiate(e, env) for e in t.items])
        if t.tail is None:
            return items
        tail = deref(instantiate(t.tail, env))
        if type(tail) is tuple:
            return items + tail
        if type(tail) is Var:
            return Dotted(items, tail)
        if type(tail) is Dotted:
            return settle(Dotted(items + tail.items, tail.tail))
        return items + (".", tail)
    return t


@final
class Dotted:
    """A list ``(a b . ?rest)`` whose tail was an unbound variable when it was built: a pattern
    that a list matches, and a list still being built (Prolog's partial list), whose tail a later
    unification binds, as an axiom that builds a path ``(?next . ?rest)`` does; :func:`settle`
    gives what it stands for now."""

    __slots__ = ("items", "tail")

    def __init__(self, items: tuple[object, ...], tail: Var) -> None:
        self.items, self.tail = items, tail


def settle(x: Dotted) -> object:
    """What a partial list stands for now: a tuple once its tail is bound to a list, a Dotted
    with the longest known prefix while the tail is still unbound, ``(a ... . atom)`` (the
    reader's improper list) when the tail is bound to an atom."""
    items = x.items
    tail = deref(x.tail)
    while type(tail) is Dotted:
        items = items + tail.items
        tail = deref(tail.tail)
    if type(tail) is tuple:
        return items + tail
    if type(tail) is Var:
        return x if items is x.items else Dotted(items, tail)
    return items + (".", tail)


# A clause environment: one cell per variable slot (a Var, or a value put in its place).
Env = list[object]
# The undo trail: variables bound, and facts added ("+", atom) or deleted ("-", atom).
TrailEntry = Union[Var, tuple[str, tuple[object, ...]]]
Trail = list[TrailEntry]


def _unify_partial(a: object, b: object, trail: Trail) -> bool:
    """Unification where one side (or both) is a partial list (:class:`Dotted`)."""
    a = settle(a) if type(a) is Dotted else a
    b = settle(b) if type(b) is Dotted else b
    if type(a) is not Dotted and type(b) is not Dotted:
        return unify(a, b, trail)
    if type(a) is not Dotted:
        a, b = b, a
    assert type(a) is Dotted
    if type(b) is Dotted:
        n = min(len(a.items), len(b.items))
        for x, y in zip(a.items[:n], b.items[:n]):
            if not unify(x, y, trail):
                return False
        if len(a.items) > n:
            return unify(b.tail, Dotted(a.items[n:], a.tail), trail)
        if len(b.items) > n:
            return unify(a.tail, Dotted(b.items[n:], b.tail), trail)
        return unify(a.tail, b.tail, trail)
    if type(b) is not tuple or len(b) < len(a.items):
        return False
    for x, y in zip(a.items, b):
        if not unify(x, y, trail):
            return False
    return unify(a.tail, b[len(a.items):], trail)


def new_env(n: int) -> Env:
    """A clause environment of ``n`` fresh variables."""
    return [Var() for _ in range(n)]


def bind(v: Var, x: object, trail: Trail) -> None:
    """Bind a variable, recording it on the trail (undone on backtracking)."""
    v.val = x
    trail.append(v)


def unify(a: object, b: object, trail: Trail) -> bool:
    """Unify two runtime terms, binding variables on the trail; False when they differ."""
    a = deref(a)
    b = deref(b)
    if a is b:
        return True
    if type(a) is Var:
        bind(a, b, trail)
        return True
    if type(b) is Var:
        bind(b, a, trail)
        return True
    if type(a) is Dotted or type(b) is Dotted:
        return _unify_partial(a, b, trail)
    if type(a) is tuple and type(b) is tuple:
        if len(a) != len(b):
            return False
        for x, y in zip(a, b):
            if not unify(x, y, trail):
                return False
        return True
    return a == b and type(a) is not tuple
