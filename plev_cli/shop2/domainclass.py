"""SHOP3's domain classes: what ``(defdomain (NAME :type CLASS ...) ...)`` means for planning.

SHOP3 makes a domain an instance of CLASS, a CLOS class; files combine SHOP3's mixins into their
own class with ``(defclass pure-pddl-domain (pure-logic-domain-mixin pddl-domain) ())``.  plev
does not run CLOS: it knows what each SHOP3 class it reads contributes, and a class that the file
defines with ``defclass`` means the union of its superclasses' contributions, whatever its name:

- ``domain``: SHOP2's domain;
- ``pddl-domain``, ``adl-domain``: PDDL items (``:types``, ``:action``, ``:pddl-method``, ...,
  :mod:`plev_cli.shop2.pddl`);
- ``pure-logic-domain-mixin``: a method may not have if-then-else branches (SHOP3 refuses such a
  method at load; plev too).

A class naming any other superclass (``fluents-mixin``, a class of the file's own with slots or
methods plev cannot see) is refused at the defdomain, naming it: plev would not plan as SHOP3 does.
"""

from __future__ import annotations

from plev_cli.errors import DomainError, Loc
from plev_cli.records import Frozen, setfield
from plev_cli.shop2.reader import NIL, SList


class DomainKind(Frozen):
    """What a domain class contributes: ``domain`` (a subtype of SHOP3's DOMAIN, as ``:type``
    requires), ``pddl`` (PDDL items), ``pure_logic`` (no if-then-else methods)."""

    __slots__ = ("domain", "pddl", "pure_logic")
    domain: bool
    pddl: bool
    pure_logic: bool

    def __init__(self, domain: bool = False, pddl: bool = False, pure_logic: bool = False) -> None:
        setfield(self, "domain", domain)
        setfield(self, "pddl", pddl)
        setfield(self, "pure_logic", pure_logic)

    def merged(self, other: DomainKind) -> DomainKind:
        return DomainKind(self.domain or other.domain, self.pddl or other.pddl, self.pure_logic or other.pure_logic)


BUILT_IN = {
    "DOMAIN": DomainKind(domain=True),
    "PDDL-DOMAIN": DomainKind(domain=True, pddl=True),
    "ADL-DOMAIN": DomainKind(domain=True, pddl=True),
    "PURE-LOGIC-DOMAIN-MIXIN": DomainKind(pure_logic=True),
}
SHOP_DOMAIN = BUILT_IN["DOMAIN"]

# A file's own classes: name -> (superclass names, where the defclass is).
Classes = dict[str, tuple[tuple[str, ...], Loc]]


def read_defclass(form: SList, loc: Loc) -> tuple[str, tuple[str, ...]] | None:
    """``(defclass NAME (SUPER ...) () ...)`` as (NAME, supers); None when the form is not a class
    plev could read as a domain class (slots, or not that shape): it stays an ignored form."""
    if len(form) < 3 or not isinstance(form[1], str) or form[1] == NIL:
        return None
    supers = form[2]
    if supers == NIL:
        supers = SList([], loc)
    if not isinstance(supers, SList) or not all(isinstance(s, str) for s in supers):
        return None
    slots = form[3] if len(form) > 3 else NIL
    if not (slots == NIL or (isinstance(slots, SList) and not slots)):
        return None
    return form[1], tuple(str(s) for s in supers)


def resolve(kind: str, classes: Classes, loc: Loc) -> DomainKind:
    """What domain class ``kind`` means (see the module's docstring); a positioned error when plev
    does not read it."""
    result = _resolve(kind, classes, loc, ())
    if not result.domain:
        raise DomainError(f"defdomain: domain type {kind.lower()} is not a subclass of domain (SHOP3 refuses it too)",
                          loc)
    return result


def _resolve(kind: str, classes: Classes, loc: Loc, seen: tuple[str, ...]) -> DomainKind:
    if kind in BUILT_IN:
        return BUILT_IN[kind]
    if kind in classes and kind not in seen:
        supers, _ = classes[kind]
        out = DomainKind()
        for s in supers:
            out = out.merged(_resolve(s, classes, loc, seen + (kind,)))
        return out
    known = ", ".join(k.lower() for k in BUILT_IN)
    via = f" (a superclass of {seen[0].lower()})" if seen else ""
    raise DomainError(f"defdomain: domain type {kind.lower()}{via} is not supported (plev reads {known}, and "
                      f"classes a defclass in the file builds from them)", loc)
