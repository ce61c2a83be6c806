"""Terms of one clause (operator, method, axiom, problem) at compile time: the clause's
variables (:class:`Ctx`), S-expressions as compiled terms (:func:`cterm`) or as run-time
values (:func:`value`), and back (:func:`to_form`).  The compiler and the Lisp evaluator share
these; :mod:`plev_cli.shop2.compiler` re-exports them."""

from __future__ import annotations

from plev_cli.errors import Loc
from plev_cli.shop2.lisp.runtime import Library
from plev_cli.shop2.reader import NIL, SList
from plev_cli.shop2.syntax import is_var
from plev_cli.shop2.terms import Compound, Slot


class Ctx:
    """Variables of one clause (operator, method, axiom, problem), and the Lisp definitions of
    the domain file its expressions may call (``library``; None: the whitelist only)."""

    def __init__(self, where: str, library: Library | None = None):
        self.where = where
        self.slots: dict[str, int] = {}
        self.library = library

    def slot(self, name: str) -> Slot:
        """The slot of variable ``name`` (a new one on first use)."""
        index = self.slots.setdefault(name, len(self.slots))
        return Slot(index, name)

    def new_slot(self, name: str) -> int:
        """A fresh slot no source variable can name (e.g. an axiom's cut)."""
        index = len(self.slots)
        self.slots[f"{name}#{index}"] = index
        return index

    @property
    def nvars(self) -> int:
        """How many cells an environment of this clause needs."""
        return len(self.slots)


def to_form(runtime_value: object, loc: Loc) -> object:
    """A runtime value back into an S-expression (for conditions built at run time)."""
    if isinstance(runtime_value, tuple):
        return SList([to_form(e, loc) for e in runtime_value], loc)
    return runtime_value


def value(form: object) -> object:
    """A ground S-expression as a runtime value (NIL → (), lists → tuples)."""
    if isinstance(form, SList):
        items = tuple(value(e) for e in form)
        if form.tail is not None:
            tail = value(form.tail)
            items = items + tail if isinstance(tail, tuple) else items + (".", tail)
        return items
    if form == NIL:
        return ()
    return form


def _has_slot(items: tuple[object, ...]) -> bool:
    return any(isinstance(e, (Slot, Compound)) for e in items)


def cterm(form: object, ctx: Ctx) -> object:
    """An S-expression as a compiled term: variables become slots, ground lists tuples."""
    if is_var(form):
        if form.startswith("?_"):   # an anonymous variable: every occurrence is a new one
            return Slot(ctx.new_slot(form), form)
        return ctx.slot(form)
    if isinstance(form, SList):
        items = tuple(cterm(e, ctx) for e in form)
        tail = cterm(form.tail, ctx) if form.tail is not None else None
        if tail is None and not _has_slot(items):
            return items
        if tail is not None and not isinstance(tail, (Slot, Compound)) and not _has_slot(items):
            return items + tail if isinstance(tail, tuple) else items + (".", tail)
        return Compound(items, tail)
    if form == NIL:
        return ()
    return form


def term_vars(form: object, out: list[str]) -> list[str]:
    """Variables in order of first appearance, skipping FORALL subtrees (SHOP3's extract-variables)
    and anonymous ``?_`` variables (nothing can refer to them)."""
    if is_var(form):
        if form not in out and not form.startswith("?_"):
            out.append(form)
    elif isinstance(form, SList):
        if form and form[0] == "FORALL":
            return out
        for e in form:
            term_vars(e, out)
        if form.tail is not None:
            term_vars(form.tail, out)
    return out
