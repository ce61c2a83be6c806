"""The model's data: SHOP2 domains and problems as frozen dataclasses that keep the raw
S-expressions (with their positions) for the compiler, and the small tests on raw forms they
share.  :mod:`plev_cli.shop2.items` builds domains, :mod:`plev_cli.shop2.model` finds the forms."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypeGuard

from plev_cli.errors import Loc
from plev_cli.shop2.reader import NIL, QUOTE, SList


def is_var(x: object) -> TypeGuard[str]:
    return type(x) is str and x.startswith("?")


def is_nil(x: object) -> bool:
    return x == NIL or (isinstance(x, list) and len(x) == 0 and getattr(x, "tail", None) is None)


@dataclass(frozen=True, slots=True)
class Operator:
    name: str
    head: SList          # (!name ?p1 ?p2 ...)
    pre: object          # precondition expression (list of literals, or NIL)
    dels: object         # delete list (list, or a variable standing for a whole list)
    adds: object
    cost: object         # cost expression; None means SHOP's default 1.0
    loc: Loc
    in_order: bool = False   # additions applied in the order written (a PDDL action), not SHOP's reversed one


@dataclass(frozen=True, slots=True)
class Branch:
    label: str
    pre: object
    tail: object
    loc: Loc


@dataclass(frozen=True, slots=True)
class Method:
    name: str
    head: SList
    branches: tuple[Branch, ...]
    loc: Loc


@dataclass(frozen=True, slots=True)
class AxiomBranch:
    label: str
    body: object
    loc: Loc


@dataclass(frozen=True, slots=True)
class Axiom:
    pred: str
    head: SList
    branches: tuple[AxiomBranch, ...]
    loc: Loc


@dataclass(frozen=True, slots=True)
class Domain:
    name: str
    operators: dict[str, Operator]
    methods: dict[str, tuple[Method, ...]]
    axioms: dict[str, tuple[Axiom, ...]]
    loc: Loc
    notes: tuple[str, ...] = ()
    definitions: tuple[SList, ...] = ()    # defun/defparameter/defvar/defconstant forms of the file
    warnings: tuple[str, ...] = ()          # "file:line:col: warning: ..." lines (SHOP3 accepts it, plev warns)
    constants: tuple[SList, ...] = ()       # facts a PDDL domain's :constants put before every initial state
    types: tuple[tuple[str, tuple[str, ...]], ...] = ()   # an HDDL domain's types, each with its parents


@dataclass(frozen=True, slots=True)
class Problem:
    name: str
    domain_name: str | None
    state: tuple[SList, ...]   # raw fact expressions, in file order
    tasks: object           # raw task list expression
    loc: Loc


def unquote(x: object) -> object:
    while isinstance(x, SList) and len(x) == 2 and x[0] == QUOTE:
        x = x[1]
    return x
