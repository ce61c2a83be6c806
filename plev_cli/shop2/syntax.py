"""The model's data: SHOP2 domains and problems as frozen dataclasses that keep the raw
S-expressions (with their positions) for the compiler, and the small tests on raw forms they
share.  :mod:`plev_cli.shop2.items` builds domains, :mod:`plev_cli.shop2.model` finds the forms."""

from __future__ import annotations

from typing import TypeGuard

from plev_cli.errors import Loc
from plev_cli.records import Frozen, setfield
from plev_cli.shop2.reader import NIL, QUOTE, SList


def is_var(x: object) -> TypeGuard[str]:
    return type(x) is str and x.startswith("?")


def is_nil(x: object) -> bool:
    return x == NIL or (isinstance(x, list) and len(x) == 0 and getattr(x, "tail", None) is None)


class Operator(Frozen):
    __slots__ = ("name", "head", "pre", "dels", "adds", "cost", "loc", "in_order")
    name: str
    head: SList          # (!name ?p1 ?p2 ...)
    pre: object          # precondition expression (list of literals, or NIL)
    dels: object         # delete list (list, or a variable standing for a whole list)
    adds: object
    cost: object         # cost expression; None means SHOP's default 1.0
    loc: Loc
    in_order: bool   # additions applied in the order written (a PDDL action), not SHOP's reversed one

    def __init__(self, name: str, head: SList, pre: object, dels: object, adds: object, cost: object, loc: Loc,
                 in_order: bool = False) -> None:
        setfield(self, "name", name)
        setfield(self, "head", head)
        setfield(self, "pre", pre)
        setfield(self, "dels", dels)
        setfield(self, "adds", adds)
        setfield(self, "cost", cost)
        setfield(self, "loc", loc)
        setfield(self, "in_order", in_order)


class Branch(Frozen):
    __slots__ = ("label", "pre", "tail", "loc")
    label: str
    pre: object
    tail: object
    loc: Loc

    def __init__(self, label: str, pre: object, tail: object, loc: Loc) -> None:
        setfield(self, "label", label)
        setfield(self, "pre", pre)
        setfield(self, "tail", tail)
        setfield(self, "loc", loc)


class Method(Frozen):
    __slots__ = ("name", "head", "branches", "loc")
    name: str
    head: SList
    branches: tuple[Branch, ...]
    loc: Loc

    def __init__(self, name: str, head: SList, branches: tuple[Branch, ...], loc: Loc) -> None:
        setfield(self, "name", name)
        setfield(self, "head", head)
        setfield(self, "branches", branches)
        setfield(self, "loc", loc)


class AxiomBranch(Frozen):
    __slots__ = ("label", "body", "loc")
    label: str
    body: object
    loc: Loc

    def __init__(self, label: str, body: object, loc: Loc) -> None:
        setfield(self, "label", label)
        setfield(self, "body", body)
        setfield(self, "loc", loc)


class Axiom(Frozen):
    __slots__ = ("pred", "head", "branches", "loc")
    pred: str
    head: SList
    branches: tuple[AxiomBranch, ...]
    loc: Loc

    def __init__(self, pred: str, head: SList, branches: tuple[AxiomBranch, ...], loc: Loc) -> None:
        setfield(self, "pred", pred)
        setfield(self, "head", head)
        setfield(self, "branches", branches)
        setfield(self, "loc", loc)


class Domain(Frozen):
    __slots__ = ("name", "operators", "methods", "axioms", "loc", "notes", "definitions", "warnings", "constants",
                 "types")
    name: str
    operators: dict[str, Operator]
    methods: dict[str, tuple[Method, ...]]
    axioms: dict[str, tuple[Axiom, ...]]
    loc: Loc
    notes: tuple[str, ...]
    definitions: tuple[SList, ...]    # defun/defparameter/defvar/defconstant forms of the file
    warnings: tuple[str, ...]          # "file:line:col: warning: ..." lines (SHOP3 accepts it, plev warns)
    constants: tuple[SList, ...]       # facts a PDDL domain's :constants put before every initial state
    types: tuple[tuple[str, tuple[str, ...]], ...]   # an HDDL domain's types, each with its parents

    def __init__(self, name: str, operators: dict[str, Operator], methods: dict[str, tuple[Method, ...]],
                 axioms: dict[str, tuple[Axiom, ...]], loc: Loc, notes: tuple[str, ...] = (),
                 definitions: tuple[SList, ...] = (), warnings: tuple[str, ...] = (), constants: tuple[SList, ...] = (),
                 types: tuple[tuple[str, tuple[str, ...]], ...] = ()) -> None:
        setfield(self, "name", name)
        setfield(self, "operators", operators)
        setfield(self, "methods", methods)
        setfield(self, "axioms", axioms)
        setfield(self, "loc", loc)
        setfield(self, "notes", notes)
        setfield(self, "definitions", definitions)
        setfield(self, "warnings", warnings)
        setfield(self, "constants", constants)
        setfield(self, "types", types)


class Problem(Frozen):
    __slots__ = ("name", "domain_name", "state", "tasks", "loc")
    name: str
    domain_name: str | None
    state: tuple[SList, ...]   # raw fact expressions, in file order
    tasks: object           # raw task list expression
    loc: Loc

    def __init__(self, name: str, domain_name: str | None, state: tuple[SList, ...], tasks: object, loc: Loc) -> None:
        setfield(self, "name", name)
        setfield(self, "domain_name", domain_name)
        setfield(self, "state", state)
        setfield(self, "tasks", tasks)
        setfield(self, "loc", loc)


def unquote(x: object) -> object:
    while isinstance(x, SList) and len(x) == 2 and x[0] == QUOTE:
        x = x[1]
    return x
