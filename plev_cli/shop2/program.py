"""Operators, methods and axioms compiled into the structures the search runs: effects, task
lists, clauses, and the :class:`Program` of a domain (with the Lisp definitions of its file).

SHOP3's leniency: an operator whose effects are malformed (an add list that is one atom, a
variable no part of the operator binds) still loads, with a warning; it is an error only when
the search applies it, as in SHOP3.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping
from typing import Any

from plev_cli.errors import DomainError, Loc
from plev_cli.records import Frozen, Record, setfield
from plev_cli.shop2.clause import Ctx, cterm, term_vars, value
from plev_cli.shop2.goals import Goal, Pre, _loc, _qv, expr, goal_list, precondition
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.defs import build_library
from plev_cli.shop2.lisp.runtime import EvalError, Library
from plev_cli.shop2.lisp.values import fmt_readably
from plev_cli.shop2.model import Axiom, Domain, Method, Operator, is_var
from plev_cli.shop2.reader import NIL, SList
from plev_cli.shop2.terms import Slot

TASK, ORDERED, UNORDERED = sys.intern(":TASK"), sys.intern(":ORDERED"), sys.intern(":UNORDERED")
INOP = sys.intern("!!INOP")


EffectItem = tuple[Any, ...]            # ("ATOM", term) | ("PROT", term) | ("FORALL", qv, goals, terms)
Call = tuple[int, object, Loc]          # a task list's call term: (slot, form, loc)


class Effects(Frozen):
    __slots__ = ("var", "items", "in_order")
    var: object                      # a term standing for the whole list
    items: tuple[EffectItem, ...]      # ("ATOM", term) | ("PROT", term) | ("FORALL", qv, goals, terms)
    in_order: bool                   # applied in the order written (a PDDL action's), not SHOP's reverse

    def __init__(self, var: object = None, items: tuple[EffectItem, ...] = (), in_order: bool = False) -> None:
        setfield(self, "var", var)
        setfield(self, "items", items)
        setfield(self, "in_order", in_order)


def effects(x: object, ctx: Ctx, loc: Loc, in_order: bool = False) -> Effects:
    """A delete or add list: atoms, ``(:protection atom)``, ``(forall ...)``, or one variable;
    ``in_order``: its atoms are applied in the order written (SHOP3's PDDL actions), where a SHOP
    operator's are applied last first."""
    if is_var(x):
        return Effects(var=ctx.slot(x))
    if x == NIL or (isinstance(x, SList) and not x):
        return Effects()
    if not isinstance(x, SList):
        raise DomainError(f"expected a list of effects, got {lisp.fmt(value(x))}", loc)
    items: list[EffectItem] = []
    for i, e in enumerate(x):
        el = x.item_loc(i)
        if isinstance(e, SList) and e and e[0] == "FORALL":
            if len(e) != 4:
                raise DomainError("forall in effects takes (forall (?vars) conditions effects)", el)
            bounds, effs = e[2], e[3]
            if not isinstance(effs, SList):
                raise DomainError("forall effects must be a list of atoms", el)
            items.append(("FORALL", _qv(bounds, ctx), goal_list(bounds, ctx, e.item_loc(2)),
                          tuple(cterm(a, ctx) for a in effs)))
        elif isinstance(e, SList) and e and e[0] == ":PROTECTION":
            if len(e) != 2 or not (is_var(e[1]) or (isinstance(e[1], SList) and e[1] and isinstance(e[1][0], str))):
                raise DomainError("(:protection atom) takes one atom (predicate arg ...)", el)
            items.append(("PROT", cterm(e[1], ctx)))
        elif (isinstance(e, SList) and e and isinstance(e[0], str)) or is_var(e):
            items.append(("ATOM", cterm(e, ctx)))
        else:
            raise DomainError(f"an effect must be an atom (predicate arg ...), got {lisp.fmt(value(e))}", el)
    return Effects(items=tuple(items), in_order=in_order)


class TaskT(Frozen):
    """A task template: name, immediate flag, compiled arguments."""

    __slots__ = ("name", "imm", "args", "loc")
    name: str
    imm: bool
    args: tuple[object, ...]
    loc: Loc | None

    def __init__(self, name: str, imm: bool, args: tuple[object, ...], loc: Loc | None) -> None:
        setfield(self, "name", name)
        setfield(self, "imm", imm)
        setfield(self, "args", args)
        setfield(self, "loc", loc)


Template = TaskT | tuple[object, ...]   # a compiled task list: a task, or (:ordered|:unordered template ...)

def tasklist(x: object, ctx: Ctx, loc: Loc, task_locs: dict[str, Loc], calls: list[Call] | None = None) -> Template:
    """SHOP3's process-task-list: NIL → (:ordered (!!inop)); lists get :ordered; tasks :task.
    With ``calls``, a task argument ``(call f ...)`` (a call term, which SHOP3's manual lets a
    method's task list hold) becomes a fresh variable, and ``(slot, form, loc)`` is appended to
    ``calls`` for the method to assign after its precondition."""
    if x == NIL or (isinstance(x, SList) and not x):
        return (ORDERED, TaskT(INOP, False, (), loc))
    if not isinstance(x, SList):
        raise DomainError(f"expected a task list, got {lisp.fmt(value(x))}", loc)
    head = x[0]
    if head in (ORDERED, UNORDERED):
        kind = ORDERED if head == ORDERED else UNORDERED
        return (kind,) + tuple(tasklist(c, ctx, x.item_loc(i + 1), task_locs, calls) for i, c in enumerate(x[1:]))
    if head == TASK or head == ":IMMEDIATE" or isinstance(head, str):
        body = list(x[1:]) if head == TASK else list(x)
        locs = x.locs[1:] if head == TASK else x.locs
        imm = False
        if body and body[0] == ":IMMEDIATE":
            imm = True
            body, locs = body[1:], locs[1:]
        if not body or not isinstance(body[0], str):
            raise DomainError("a task must be (name arg ...)", _loc(x, loc))
        name = body[0]
        task_locs.setdefault(name, _loc(x, loc))
        args = tuple(_task_argument(a, ctx, locs[j + 1] if j + 1 < len(locs) else loc, calls)
                     for j, a in enumerate(body[1:]))
        return TaskT(name, imm, args, _loc(x, loc))
    return (ORDERED,) + tuple(tasklist(c, ctx, x.item_loc(i), task_locs, calls) for i, c in enumerate(x))


def _task_argument(arg: object, ctx: Ctx, loc: Loc, calls: list[Call] | None) -> object:
    if calls is not None and isinstance(arg, SList) and arg and arg[0] == "CALL":
        slot = ctx.new_slot("%call")
        calls.append((slot, arg, loc))
        return Slot(slot, "%call")
    return cterm(arg, ctx)


class COperator(Frozen):
    __slots__ = ("name", "nvars", "head", "pre", "dels", "adds", "cost", "loc")
    name: str
    nvars: int
    head: tuple[object, ...]
    pre: Pre | None
    dels: Effects
    adds: Effects
    cost: object
    loc: Loc

    def __init__(self, name: str, nvars: int, head: tuple[object, ...], pre: Pre | None, dels: Effects, adds: Effects,
                 cost: object, loc: Loc) -> None:
        setfield(self, "name", name)
        setfield(self, "nvars", nvars)
        setfield(self, "head", head)
        setfield(self, "pre", pre)
        setfield(self, "dels", dels)
        setfield(self, "adds", adds)
        setfield(self, "cost", cost)
        setfield(self, "loc", loc)


class CBranch(Frozen):
    __slots__ = ("label", "pre", "tail", "loc")
    label: str
    pre: Pre
    tail: Template
    loc: Loc

    def __init__(self, label: str, pre: Pre, tail: Template, loc: Loc) -> None:
        setfield(self, "label", label)
        setfield(self, "pre", pre)
        setfield(self, "tail", tail)
        setfield(self, "loc", loc)


class CMethod(Frozen):
    __slots__ = ("name", "nvars", "head", "branches", "loc")
    name: str
    nvars: int
    head: tuple[object, ...]
    branches: tuple[CBranch, ...]
    loc: Loc

    def __init__(self, name: str, nvars: int, head: tuple[object, ...], branches: tuple[CBranch, ...],
                 loc: Loc) -> None:
        setfield(self, "name", name)
        setfield(self, "nvars", nvars)
        setfield(self, "head", head)
        setfield(self, "branches", branches)
        setfield(self, "loc", loc)


class CAxBranch(Frozen):
    __slots__ = ("label", "first", "goals", "loc")
    label: str
    first: bool
    goals: tuple[Goal, ...]  # (branch goal, CUT)
    loc: Loc

    def __init__(self, label: str, first: bool, goals: tuple[Goal, ...], loc: Loc) -> None:
        setfield(self, "label", label)
        setfield(self, "first", first)
        setfield(self, "goals", goals)
        setfield(self, "loc", loc)


class CAxiom(Frozen):
    __slots__ = ("pred", "nvars", "cut_slot", "head", "branches", "loc")
    pred: str
    nvars: int
    cut_slot: int
    head: tuple[object, ...]
    branches: tuple[CAxBranch, ...]
    loc: Loc

    def __init__(self, pred: str, nvars: int, cut_slot: int, head: tuple[object, ...], branches: tuple[CAxBranch, ...],
                 loc: Loc) -> None:
        setfield(self, "pred", pred)
        setfield(self, "nvars", nvars)
        setfield(self, "cut_slot", cut_slot)
        setfield(self, "head", head)
        setfield(self, "branches", branches)
        setfield(self, "loc", loc)


class Program(Record):
    """A compiled domain: its clauses by name, the Lisp definitions of its file (``library``)
    and the warnings about what SHOP3 accepts but is probably a mistake."""

    __slots__ = ("domain", "operators", "methods", "axioms", "task_locs", "library", "warnings")
    domain: Domain
    operators: dict[str, COperator]
    methods: dict[str, tuple[CMethod, ...]]
    axioms: dict[str, tuple[CAxiom, ...]]
    task_locs: dict[str, Loc]
    library: Library
    warnings: list[str]

    def __init__(self, domain: Domain, operators: dict[str, COperator] | None = None,
                 methods: dict[str, tuple[CMethod, ...]] | None = None,
                 axioms: dict[str, tuple[CAxiom, ...]] | None = None, task_locs: dict[str, Loc] | None = None,
                 library: Library | None = None, warnings: list[str] | None = None) -> None:
        self.domain = domain
        self.operators = dict() if operators is None else operators
        self.methods = dict() if methods is None else methods
        self.axioms = dict() if axioms is None else axioms
        self.task_locs = dict() if task_locs is None else task_locs
        self.library = Library() if library is None else library
        self.warnings = list() if warnings is None else warnings


def _effect_vars(x: object, out: list[str]) -> list[str]:
    """Variables of an effect list that must be bound before it applies (forall-local ones excluded)."""
    if is_var(x):
        out.append(x)
    elif isinstance(x, SList):
        if x and x[0] == "FORALL" and len(x) == 4:
            local = set(term_vars(x[1], [])) | set(term_vars(x[2], []))
            out.extend(v for v in _effect_vars(x[3], []) if v not in local)
            return out
        for e in x:
            _effect_vars(e, out)
    return out


def compile_operator(op: Operator, library: Library | None = None, warnings: list[str] | None = None) -> COperator:
    """An operator; malformed effects become a warning and an error when it is applied."""
    ctx = Ctx(op.name, library)
    head = tuple(cterm(a, ctx) for a in op.head[1:])
    pre = precondition(op.pre, ctx, op.loc) if op.pre != NIL and not (isinstance(op.pre, SList) and not op.pre) else None
    try:
        _check_effect_vars(op)
        dels = effects(op.dels, ctx, op.loc)
        adds = effects(op.adds, ctx, op.loc, op.in_order)
    except DomainError as e:
        if warnings is not None:
            warnings.append(f"{e.loc}: warning: {e.message}; SHOP3 loads this and fails when the operator is applied")
        pre = _failing(pre, e)
        dels = adds = Effects()
    cost = expr(op.cost, ctx, op.loc) if op.cost is not None else None
    if cost is not None and library is not None:
        cost = _noting_cost(cost, library, op)
    return COperator(op.name, ctx.nvars, head, pre, dels, adds, cost, op.loc)


def _noting_cost(cost: Callable[[Any], object], library: Library, op: Operator) -> Callable[[Any], object]:
    """The cost expression, noting (for -v) the first value of it that is not a number: SHOP3 then counts
    the step's cost as 1 (operators._cost does the same), silently."""
    name = op.name.lower()

    def noted(env: Any) -> object:
        value = cost(env)
        if not lisp.is_number(value) and op.loc not in library.notes:
            text = fmt_readably(value)
            text = text if len(text) <= 60 else text[:57] + "..."
            library.notes[op.loc] = f"the cost of operator {name} is {text}, not a number: counted as 1, as SHOP3 counts it"

        return value
    return noted


def _check_effect_vars(op: Operator) -> None:
    known = set(term_vars(op.head, [])) | _all_vars(op.pre)
    for part in (op.dels, op.adds):
        for v in _effect_vars(part, []):
            if v not in known:
                raise DomainError(f"operator {op.name.lower()}: variable {v.lower()} in its effects is bound neither "
                                  f"by the head nor by the precondition", _loc(part, op.loc))


def _failing(pre: Pre | None, error: DomainError) -> Pre:
    """``pre`` followed by a goal that raises ``error``: reached only when the precondition
    holds, that is when the search applies the operator."""
    message = error.message

    def fail(env: list[object]) -> object:
        raise EvalError(message)
    goal = Goal("EVAL", error.loc, expr=fail)
    if pre is None:
        return Pre("plain", (goal,), ())
    return Pre(pre.mode, pre.goals + (goal,), pre.qv, pre.key, pre.cmp)


def _all_vars(x: object) -> set[str]:
    if is_var(x):
        return {x}
    if isinstance(x, SList):
        out = set()
        for e in x:
            out |= _all_vars(e)
        if x.tail is not None:
            out |= _all_vars(x.tail)
        return out
    return set()


def compile_method(m: Method, task_locs: dict[str, Loc], library: Library | None = None) -> CMethod:
    """A method: its branches' preconditions and task lists."""
    ctx = Ctx(m.name, library)
    head = tuple(cterm(a, ctx) for a in m.head[1:])
    branches = []
    for b in m.branches:
        pre = precondition(b.pre, ctx, b.loc)
        calls: list[Call] = []
        tail = tasklist(b.tail, ctx, b.loc, task_locs, calls)
        branches.append(CBranch(b.label, _with_calls(pre, calls, ctx), tail, b.loc))
    return CMethod(m.name, ctx.nvars, head, tuple(branches), m.loc)


def _with_calls(pre: Pre, calls: list[Call], ctx: Ctx) -> Pre:
    """The precondition followed by an assign of each call term of the task list."""
    if not calls:
        return pre
    goals = tuple(Goal("ASSIGN", loc, slot=slot, expr=expr(form, ctx, loc)) for slot, form, loc in calls)
    return Pre(pre.mode, pre.goals + goals, pre.qv + tuple(slot for slot, _, _ in calls), pre.key, pre.cmp)


def compile_axiom(ax: Axiom, library: Library | None = None) -> CAxiom:
    """An axiom: each branch ends in a cut (axiom branches commit, SEMANTICS 5)."""
    ctx = Ctx(ax.pred, library)
    head = tuple(cterm(a, ctx) for a in ax.head[1:])
    compiled: list[CAxBranch] = []
    for b in ax.branches:
        body = b.body
        first = False
        if isinstance(body, SList) and body and body[0] == ":FIRST":
            first = True
            body = SList(body[1:], b.loc, body.locs[1:])
        gl = goal_list(body, ctx, b.loc)
        if len(gl) == 1:
            g = gl[0]
        else:
            g = Goal("AND", b.loc, sub=(gl,), qv=_qv(body, ctx))
        compiled.append(CAxBranch(b.label, first, (g,), b.loc))
    cut = ctx.new_slot("%cut")
    cut_goal = Goal("CUT", ax.loc, slot=cut)
    branches = tuple(CAxBranch(c.label, c.first, c.goals + (cut_goal,), c.loc) for c in compiled)
    return CAxiom(ax.pred, ctx.nvars, cut, head, branches, ax.loc)


def compile_domain(domain: Domain, extensions: Mapping[str, Callable[..., object]] | None = None) -> Program:
    """Compile a domain and the Lisp definitions of its file; ``extensions`` are the Python
    functions the user registered (name → callable)."""
    library = build_library(domain.definitions, extensions)
    prog = Program(domain, library=library, warnings=list(domain.warnings))
    for name, op in domain.operators.items():
        prog.operators[name] = compile_operator(op, library, prog.warnings)
    prog.operators.setdefault(INOP, COperator(INOP, 0, (), None, Effects(), Effects(), lambda env: 0, domain.loc))
    for name, ms in domain.methods.items():
        prog.methods[name] = tuple(compile_method(m, prog.task_locs, library) for m in ms)
    for pred, axs in domain.axioms.items():
        prog.axioms[pred] = tuple(compile_axiom(a, library) for a in axs)
    prog.warnings[:] = sorted(dict.fromkeys(prog.warnings + list(library.warnings or ())), key=_position)
    return prog


def _position(line: str) -> tuple[object, ...]:
    """Sort key of a ``file:line:col: ...`` line: file, then line and column as numbers."""
    file, _, rest = line.partition(":")
    parts = rest.split(":", 2)
    numbers = tuple(int(p) if p.isdigit() else 0 for p in parts[:2])
    return (file,) + numbers
