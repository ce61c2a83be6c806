"""PDDL items of a SHOP3 ``pddl-domain`` as the SHOP2 forms they mean (SEMANTICS 21).

``(defdomain (NAME :type pddl-domain) ...)`` may hold ``:requirements``, ``:types``,
``:constants``, ``:predicates`` and ``:action`` items beside its methods.  SHOP3 4.3.1 reads them
into its own operators and axioms, and so does plev, into the model's :class:`Operator` and
axiom forms (one model: what plans a PDDL action is the operator it stands for):

- ``(:types a b - c d)``: the types a, b, d and the built-in ``object``; each ``(:- (c ?x) (a ?x))``,
  ``(:- (object ?x) (d ?x))`` an axiom, tried before the domain's own axioms of that predicate.
  ``either`` types are refused, as SHOP3 4.3.1 refuses them.
- ``(:constants k - t)``: the fact ``(t k)`` before every problem's initial facts.
- ``:requirements``, ``:predicates`` and ``(:static pred ...)``: declarations, not checked.
- ``(:action move :parameters (?a ?b - room) :precondition P :effect E [:cost C])``: operator
  ``(!move ?a ?b)``.  Each typed parameter is checked with ``(enforce (room ?a) ...)`` before P, so
  a task whose argument has not its type is an error, not a failure, and an unbound one is bound
  to each object of the type in turn, as in SHOP3.  In P, ``(forall (?x - t) C)`` and ``(exists
  ...)`` are SHOP's quantifiers over ``(t ?x)``; ``and``, ``or``, ``not``, ``imply`` are SHOP's.
  ``=`` holds of equal terms (an axiom ``(:- (= ?x ?x))`` of every PDDL domain).
- E's ``(not a)`` deletes, an atom adds, ``(and ...)`` groups, ``(forall (?x - t) e)`` and ``(when
  c e)`` become SHOP's ``(forall (?x) ((t ?x) c) (atoms))`` effects (a goal list, which proves
  c for each answer of ``(t ?x)`` in turn, as SHOP3 does), all read in the state
  before the action (PDDL's meaning); deletions are applied before additions, additions in the
  order written.  (SHOP3 takes a ``when`` condition's first satisfier, plev all of them: the
  same effects whenever the condition's variables are bound, as PDDL requires.)
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable

from plev_cli.errors import DomainError, Loc
from plev_cli.shop2.reader import NIL, LispString, SList

PDDL_ITEMS = (":REQUIREMENTS", ":TYPES", ":CONSTANTS", ":PREDICATES", ":STATIC", ":ACTION", ":PDDL-METHOD")
OBJECT = sys.intern("OBJECT")
ACTION_KEYS = (":PARAMETERS", ":PRECONDITION", ":EFFECT", ":COST")


def _sl(items: Iterable[object], loc: Loc) -> SList:
    items = list(items)
    return SList(items, loc, [loc] * len(items))


def _is_var(x: object) -> bool:
    return type(x) is str and x.startswith("?")


def typed_list(form: object, loc: Loc, what: str,
               either: Callable[[SList, Loc], str] | None = None) -> list[tuple[object, str]]:
    """PDDL's typed list ``a b - t c`` as (name, type) pairs; names without a type are objects.
    ``either``: what an ``(either t ...)`` type stands for (one type name); refused without it."""
    if is_empty(form):
        return []
    if not isinstance(form, SList):
        raise DomainError(f"{what}: expected a typed list (name ... - type ...), got {form!r}", loc)
    pairs: list[tuple[object, str]] = []
    pending: list[object] = []
    i = 0
    while i < len(form):
        x = form[i]
        if x == "-":
            if i + 1 >= len(form):
                raise DomainError(f"{what}: '-' needs a type after it", form.item_loc(i))
            kind = form[i + 1]
            if isinstance(kind, SList) and kind and kind[0] == "EITHER" and either is not None:
                kind = either(kind, form.item_loc(i + 1))
            elif isinstance(kind, SList) and kind and kind[0] == "EITHER":
                raise DomainError(f"{what}: (either ...) types are not supported (SHOP3 4.3.1 refuses them too)",
                                  form.item_loc(i + 1))
            if not isinstance(kind, str) or isinstance(kind, LispString):
                raise DomainError(f"{what}: a type must be a symbol, got {kind!r}", form.item_loc(i + 1))
            pairs.extend((name, kind) for name in pending)
            pending = []
            i += 2
            continue
        pending.append(x)
        i += 1
    return pairs + [(name, OBJECT) for name in pending]


def is_empty(x: object) -> bool:
    return x == NIL or (isinstance(x, list) and not x)


class PddlTypes:
    """The declared types of a PDDL domain and the axioms their hierarchy means."""

    def __init__(self) -> None:
        self.names: set[str] = {OBJECT}
        self.axioms: list[SList] = []

    either: Callable[[SList, Loc], str] | None = None   # (either ...) types are refused (SHOP3 4.3.1's)

    def declare(self, item: SList, loc: Loc) -> None:
        for j, x in enumerate(item[1:]):
            if isinstance(x, SList):
                raise DomainError(":types: a type must be a symbol (SHOP3 4.3.1 refuses (either ...) here)",
                                  item.item_loc(j + 1))
        for name, parent in typed_list(_sl(item[1:], loc), loc, ":types"):
            if not isinstance(name, str):
                raise DomainError(f":types: a type must be a symbol, got {name!r}", loc)
            self.names.add(name)
            self.axioms.append(_sl([":-", _sl([parent, "?X"], loc), _sl([_sl([name, "?X"], loc)], loc)], loc))

    def check(self, kind: str, loc: Loc, what: str) -> None:
        if kind not in self.names:
            raise DomainError(f"{what}: reference to undefined PDDL type {kind}", loc)


def equality_axiom(loc: Loc) -> SList:
    """``(:- (= ?x ?x))``: every PDDL domain's equality."""
    return _sl([":-", _sl(["=", "?X", "?X"], loc)], loc)


def constant_facts(item: SList, loc: Loc) -> list[SList]:
    """``(:constants k - t ...)``: the facts ``(t k)``, in order."""
    return [_sl([kind, name], loc) for name, kind in typed_list(_sl(item[1:], loc), loc, ":constants")]


# ---------------------------------------------------------------------------------------
# actions


def action_parts(item: SList, types: PddlTypes, enforce: bool = True
                 ) -> tuple[str, SList, object, SList, SList, object]:
    """``(:action name :parameters ... :precondition ... :effect ... [:cost c])`` as the parts of
    a SHOP operator: (name, head, precondition, delete list, add list, cost or None).  ``enforce``:
    a parameter not of its type is an error (SHOP3's pddl-domain); without it the action does not
    apply (HDDL's meaning, where the type facts are the state's)."""
    loc = item.loc or Loc("<pddl>")
    if len(item) < 2 or not isinstance(item[1], str) or isinstance(item[1], LispString):
        raise DomainError(":action needs a name", loc)
    base = item[1]
    name = sys.intern(base if base.startswith("!") else "!" + base)
    keys = _action_keys(item, base.lower())
    params = typed_list(keys.get(":PARAMETERS", NIL), loc, f"action {base.lower()}: :parameters", types.either)
    for var, kind in params:
        if not _is_var(var):
            raise DomainError(f"action {base.lower()}: parameter {var!r} is not a variable", loc)
        types.check(kind, loc, f"action {base.lower()}")
    head = _sl([name] + [v for v, _ in params], loc)
    checks: list[object] = [_sl(["ENFORCE", _sl([kind, var], loc),
                                 LispString(f"action {base.lower()}: parameter {str(var).lower()} is unbound or not "
                                            f"of type {kind.lower()}")], loc) if enforce else _sl([kind, var], loc)
                            for var, kind in params if enforce or kind != OBJECT]
    conditions: list[object] = [_sl(["AND"] + checks, loc)]
    precondition = keys.get(":PRECONDITION", NIL)
    if not is_empty(precondition):
        conditions.append(_quantifiers(precondition, ("FORALL", "EXISTS"), types, loc))
    pre = _sl(["AND"] + conditions, loc)   # SHOP3's nesting: its AND's answer order depends on it
    dels, adds = _effects(keys.get(":EFFECT", NIL), types, loc)
    return name, head, pre, dels, adds, keys.get(":COST")


def translated_precondition(precondition: object, types: PddlTypes, loc: Loc) -> object:
    """A PDDL precondition (a :pddl-method's) in SHOP's terms: ``forall``/``exists`` over typed
    variables as SHOP's quantifiers over the type facts; ``()`` stays the empty precondition."""
    if is_empty(precondition):
        return NIL
    return _quantifiers(precondition, ("FORALL", "EXISTS"), types, loc)


def _action_keys(item: SList, name: str) -> dict[str, object]:
    keys: dict[str, object] = {}
    i = 2
    while i < len(item):
        key = item[i]
        if key not in ACTION_KEYS:
            raise DomainError(f"action {name}: expected one of :parameters :precondition :effect :cost, got {key!r}",
                              item.item_loc(i))
        if i + 1 >= len(item):
            raise DomainError(f"action {name}: {str(key).lower()} needs a value", item.item_loc(i))
        keys.setdefault(str(key), item[i + 1])
        i += 2
    return keys


def _quantifiers(x: object, kinds: tuple[str, ...], types: PddlTypes, loc: Loc) -> object:
    """PDDL's ``(forall (?x - t) body)`` (and ``exists``) anywhere in ``x`` as SHOP's
    ``(forall (?x) (t ?x) body)``."""
    if not isinstance(x, SList):
        return x
    here = x.loc or loc
    if x and x[0] in kinds:
        if len(x) != 3:
            raise DomainError(f"{str(x[0]).lower()} takes (vars) and one condition", here)
        variables, bounds = _typed_vars(x[1], types, here, str(x[0]).lower())
        return SList([x[0], _sl(variables, here), bounds, _quantifiers(x[2], kinds, types, here)], here,
                     [here, x.item_loc(1), x.item_loc(1), x.item_loc(2)])
    return SList([_quantifiers(e, kinds, types, here) for e in x], here, x.locs, x.tail)


def _typed_vars(form: object, types: PddlTypes, loc: Loc, what: str) -> tuple[list[object], SList]:
    """The variables of a quantifier's typed list and the condition that they have their types."""
    pairs = typed_list(form, loc, what, types.either)
    for var, kind in pairs:
        if not _is_var(var):
            raise DomainError(f"{what}: {var!r} is not a variable", loc)
        types.check(kind, loc, what)
    facts = [_sl([kind, var], loc) for var, kind in pairs]
    return [v for v, _ in pairs], (facts[0] if len(facts) == 1 else _sl(["AND"] + facts, loc))


Emitted = tuple[bool, tuple[object, ...], tuple[object, ...], object]   # (a deletion?, forall variables,
# conditions, atom)


def _effects(effect: object, types: PddlTypes, loc: Loc) -> tuple[SList, SList]:
    """A PDDL effect as a SHOP delete list and add list."""
    emitted: list[Emitted] = []
    _emit(effect, (), (), types, loc, emitted)
    return _grouped([e for e in emitted if e[0]], loc), _grouped([e for e in emitted if not e[0]], loc)


def _emit(x: object, variables: tuple[object, ...], conditions: tuple[object, ...], types: PddlTypes, loc: Loc,
          out: list[Emitted]) -> None:
    if is_empty(x):
        return
    if not isinstance(x, SList) or not isinstance(x[0], str):
        raise DomainError(f"an effect must be an atom, (not atom), (and ...), (forall ...) or (when ...), got {x!r}",
                          loc)
    here = x.loc or loc
    head = x[0]
    if head == "AND":
        for e in x[1:]:
            _emit(e, variables, conditions, types, here, out)
    elif head == "NOT":
        if len(x) != 2 or not isinstance(x[1], SList):
            raise DomainError("(not atom) in an effect takes one atom", here)
        out.append((True, variables, conditions, x[1]))
    elif head == "FORALL":
        if len(x) != 3:
            raise DomainError("forall in a PDDL effect takes (forall (vars) effect)", here)
        new, bounds = _typed_vars(x[1], types, here, "forall")
        _emit(x[2], variables + tuple(new), conditions + (bounds,), types, here, out)
    elif head == "WHEN":
        if len(x) != 3:
            raise DomainError("when takes (when condition effect)", here)
        condition = _quantifiers(x[1], ("FORALL", "EXISTS"), types, here)
        _emit(x[2], variables, conditions + (condition,), types, here, out)
    else:
        out.append((False, variables, conditions, x))


def _grouped(emitted: list[Emitted], loc: Loc) -> SList:
    """Unconditional atoms as they are; the atoms of one (forall, when) context, in a row, as one
    SHOP forall effect."""
    items: list[object] = []
    j = 0
    while j < len(emitted):
        _, variables, conditions, atom = emitted[j]
        if not conditions:
            items.append(atom)
            j += 1
            continue
        atoms = []
        while j < len(emitted) and emitted[j][1:3] == (variables, conditions):
            atoms.append(emitted[j][3])
            j += 1
        bounds = conditions[0] if len(conditions) == 1 else _sl(conditions, loc)   # a goal list, not (and ...):
        # SHOP3 proves a when's condition for each answer of its forall's in turn, which a goal list does
        items.append(_sl(["FORALL", _sl(variables, loc), bounds, _sl(atoms, loc)], loc))
    return _sl(items, loc)
