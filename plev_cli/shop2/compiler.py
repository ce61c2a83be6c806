"""Compile the model's raw S-expressions into the interpreter's structures.

Variables become slots of a clause environment (one fresh cell per slot on every use, which
standardizes clauses apart); preconditions become trees of goal objects dispatched through the
``SOLVERS`` table of the prover; Lisp expressions become closures over the whitelist of
:mod:`plev_cli.lisp`.  Forbidden functions are rejected here, before anything runs.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field

from plev_cli.shop2 import lisp
from plev_cli.errors import DomainError, Loc
from plev_cli.shop2.model import Axiom, Domain, Method, Operator, is_var
from plev_cli.shop2.reader import FUNCTION, NIL, QUOTE, LispString, SList
from plev_cli.shop2.terms import Compound, Slot, instantiate, resolve, resolve_value

TASK, ORDERED, UNORDERED = sys.intern(":TASK"), sys.intern(":ORDERED"), sys.intern(":UNORDERED")
INOP = sys.intern("!!INOP")


class Ctx:
    """Variables of one clause (operator, method, axiom, problem)."""

    def __init__(self, where: str):
        self.where = where
        self.slots: dict[str, int] = {}

    def slot(self, name: str) -> Slot:
        i = self.slots.setdefault(name, len(self.slots))
        return Slot(i, name)

    def new_slot(self, name: str) -> int:
        i = len(self.slots)
        self.slots[f"{name}#{i}"] = i
        return i

    @property
    def nvars(self) -> int:
        return len(self.slots)


def to_form(v, loc: Loc):
    """A runtime value back into an S-expression (for conditions built at run time)."""
    if isinstance(v, tuple):
        return SList([to_form(e, loc) for e in v], loc)
    return v


def value(x):
    """A ground S-expression as a runtime value (NIL → (), lists → tuples)."""
    if isinstance(x, SList):
        v = tuple(value(e) for e in x)
        if x.tail is not None:
            t = value(x.tail)
            v = v + t if isinstance(t, tuple) else v + (".", t)
        return v
    if x == NIL:
        return ()
    return x


def cterm(x, ctx: Ctx):
    if is_var(x):
        return ctx.slot(x)
    if isinstance(x, SList):
        items = tuple(cterm(e, ctx) for e in x)
        tail = cterm(x.tail, ctx) if x.tail is not None else None
        if tail is None and not any(isinstance(e, (Slot, Compound)) for e in items):
            return items
        if tail is not None and not isinstance(tail, (Slot, Compound)) and not any(isinstance(e, (Slot, Compound)) for e in items):
            return items + tail if isinstance(tail, tuple) else items + (".", tail)
        return Compound(items, tail)
    if x == NIL:
        return ()
    return x


def term_vars(x, out: list[str]) -> list[str]:
    """Variables in order of first appearance, skipping FORALL subtrees (SHOP3's extract-variables)."""
    if is_var(x):
        if x not in out:
            out.append(x)
    elif isinstance(x, SList):
        if x and x[0] == "FORALL":
            return out
        for e in x:
            term_vars(e, out)
        if x.tail is not None:
            term_vars(x.tail, out)
    return out


# ---------------------------------------------------------------------------------------
# goals


@dataclass(frozen=True, slots=True)
class Goal:
    kind: str
    loc: Loc | None
    pred: str = ""
    args: tuple = ()
    sub: tuple = ()          # sub goal lists
    qv: tuple = ()           # query variable slots of sub-queries
    expr: object = None      # compiled expression
    slot: int = -1
    extra: object = None


@dataclass(frozen=True, slots=True)
class Pre:
    """A compiled precondition: plain goal list, ``:first`` or ``:sort-by``."""

    mode: str                # "plain" | "first" | "sort"
    goals: tuple
    qv: tuple                # slots of the query's variables
    key: object = None       # :sort-by key expression
    cmp: object = None       # :sort-by comparator callable (None → <)


def _loc(form, default):
    return getattr(form, "loc", None) or default


def goal_list(x, ctx: Ctx, loc: Loc) -> tuple:
    """A goal list: NIL, a list of goals, or a single goal form (SHOP3's reading)."""
    if x == NIL or (isinstance(x, SList) and not x):
        return ()
    if not isinstance(x, SList):
        raise DomainError(f"expected a list of conditions, got {lisp.fmt(value(x))}", loc)
    if isinstance(x[0], SList):
        return tuple(goal(e, ctx, x.item_loc(i)) for i, e in enumerate(x))
    return (goal(x, ctx, _loc(x, loc)),)


def _qv(x, ctx: Ctx) -> tuple:
    return tuple(ctx.slot(v).i for v in term_vars(x, []))


def goal(x, ctx: Ctx, loc: Loc) -> Goal:
    if is_var(x):  # a variable standing for a whole condition, bound at run time
        return Goal("META", loc, slot=ctx.slot(x).i)
    if not isinstance(x, SList) or not x:
        raise DomainError(f"a condition must be a list (predicate arg ...), got {lisp.fmt(value(x))}", loc)
    loc = _loc(x, loc)
    head = x[0]
    if isinstance(head, SList):
        gl = goal_list(x, ctx, loc)
        return Goal("AND", loc, sub=(gl,), qv=_qv(x, ctx))
    compile_fn = GOAL_COMPILERS.get(head)
    if compile_fn is not None:
        return compile_fn(x, ctx, loc)
    if not isinstance(head, str) or head.startswith(":"):
        raise DomainError(f"unknown condition keyword {head}", loc)
    return Goal("ATOM", loc, pred=head, args=tuple(cterm(a, ctx) for a in x[1:]))


def _arity(x, n: int, loc, what: str):
    if len(x) - 1 != n:
        raise DomainError(f"{what} takes {n} argument(s), got {len(x) - 1}", loc)


def _and(x, ctx, loc):
    args = SList(x[1:], loc, x.locs[1:])
    return Goal("AND", loc, sub=(tuple(goal(e, ctx, args.item_loc(i)) for i, e in enumerate(args)),), qv=_qv(args, ctx))


def _or(x, ctx, loc):
    subs, qvs = [], []
    for i, d in enumerate(x[1:]):
        dl = x.item_loc(i + 1)
        subs.append(goal_list(d, ctx, dl))
        qvs.append(_qv(d, ctx))
    return Goal("OR", loc, sub=tuple(subs), qv=tuple(qvs))


def _not(x, ctx, loc):
    _arity(x, 1, loc, "not")
    return Goal("NOT", loc, sub=((goal(x[1], ctx, x.item_loc(1)),),))


def _imply(x, ctx, loc):
    _arity(x, 2, loc, "imply")
    a = goal(x[1], ctx, x.item_loc(1))
    b = goal(x[2], ctx, x.item_loc(2))
    orgoal = Goal("OR", loc, sub=((Goal("NOT", loc, sub=((a,),)),), (b,)),
                  qv=(_qv(x[1], ctx), _qv(x[2], ctx)))
    return Goal("IMPLY", loc, sub=((orgoal,),), qv=_qv(SList(x[1:]), ctx), extra=tuple(_qv(x[1], ctx)))


def _quantifier(kind):
    def comp(x, ctx, loc):
        _arity(x, 3, loc, kind.lower())
        bounds, conds = x[2], x[3]
        return Goal(kind, loc, sub=(goal_list(bounds, ctx, x.item_loc(2)), goal_list(conds, ctx, x.item_loc(3))),
                    qv=_qv(bounds, ctx))
    return comp


def _eval(x, ctx, loc):
    _arity(x, 1, loc, "eval")
    return Goal("EVAL", loc, expr=expr(x[1], ctx, x.item_loc(1)))


def _call(x, ctx, loc):
    if len(x) < 2:
        raise DomainError("call needs a function name", loc)
    return Goal("EVAL", loc, expr=expr(SList(x[1:], loc, x.locs[1:]), ctx, loc))


def _assign(kind):
    def comp(x, ctx, loc):
        _arity(x, 2, loc, kind.lower())
        if not is_var(x[1]):
            raise DomainError(f"{kind.lower()}: the first argument must be a variable", x.item_loc(1))
        return Goal(kind, loc, slot=ctx.slot(x[1]).i, expr=expr(x[2], ctx, x.item_loc(2)))
    return comp


def _collect(kind):
    def comp(x, ctx, loc):
        _arity(x, 3, loc, kind.lower())
        if not is_var(x[3]):
            raise DomainError(f"{kind.lower()}: the result must be a variable", x.item_loc(3))
        bounds = x[2]
        return Goal(kind, loc, args=(cterm(x[1], ctx),), sub=(goal_list(SList([bounds], loc), ctx, x.item_loc(2)),),
                    qv=_qv(bounds, ctx), slot=ctx.slot(x[3]).i)
    return comp


def _enforce(x, ctx, loc):
    """``(enforce condition message args…)``: like the condition, but an error when it fails."""
    if len(x) < 2:
        raise DomainError("enforce needs a condition", loc)
    cond = x[1]
    message = " ".join(lisp.fmt(value(a)) if not isinstance(a, LispString) else str(a) for a in x[2:])
    return Goal("ENFORCE", loc, sub=(goal_list(SList([cond], loc), ctx, x.item_loc(1)),), qv=_qv(cond, ctx),
                extra=message or f"enforce failed: {lisp.fmt(value(cond))}")


def _external(x, ctx, loc):
    """``(:external condition…)``: SHOP3 asks an external source first; plev has none, so the
    condition is proved against the state, as SHOP3 does when the source gives no answer."""
    args = SList(x[1:], loc, x.locs[1:])
    return Goal("AND", loc, sub=(goal_list(args, ctx, loc),), qv=_qv(args, ctx))


GOAL_COMPILERS = {
    "ENFORCE": _enforce, ":EXTERNAL": _external,
    "AND": _and, "OR": _or, "NOT": _not, "IMPLY": _imply,
    "FORALL": _quantifier("FORALL"), "EXISTS": _quantifier("EXISTS"),
    "EVAL": _eval, "CALL": _call, "ASSIGN": _assign("ASSIGN"), "ASSIGN*": _assign("ASSIGN*"),
    "SETOF": _collect("SETOF"), "BAGOF": _collect("BAGOF"),
}


def precondition(x, ctx: Ctx, loc: Loc) -> Pre:
    if isinstance(x, SList) and x and x[0] == ":FIRST":
        rest = SList(x[1:], loc, x.locs[1:])
        goals = goal_list(rest, ctx, loc) if rest else ()
        return Pre("first", goals, _qv(rest, ctx))
    if isinstance(x, SList) and x and x[0] == ":SORT-BY":
        if len(x) not in (3, 4):
            raise DomainError(":sort-by takes (:sort-by key [comparator] conditions)", loc)
        key = expr(x[1], ctx, x.item_loc(1))
        cmp = expr(x[2], ctx, x.item_loc(2)) if len(x) == 4 else None
        body = x[-1]
        goals = goal_list(body, ctx, x.item_loc(len(x) - 1))
        return Pre("sort", goals, _qv(body, ctx), key, cmp)
    return Pre("plain", goal_list(x, ctx, loc), _qv(x, ctx))


# ---------------------------------------------------------------------------------------
# expressions


class FuncRef:
    """``#'f``: a whitelisted function used as a value (e.g. a :sort-by comparator)."""

    __slots__ = ("name", "fn")

    def __init__(self, name, fn):
        self.name, self.fn = name, fn


class EvalError(Exception):
    """Raised by compiled expressions at run time; the prover adds the location."""


_SPECIAL = {"IF", "WHEN", "UNLESS", "AND", "OR", "COND", "PROGN", QUOTE, FUNCTION}


def expr(x, ctx: Ctx, loc: Loc):
    """Compile a Lisp expression to a closure ``f(env) -> value``."""
    if is_var(x):
        s = ctx.slot(x)
        i, name = s.i, s.name

        def var(env):
            v = resolve_value(env[i])
            if v is None:
                raise EvalError(f"variable {name} is unbound")
            return v
        return var
    if isinstance(x, SList):
        if not x:
            return lambda env: ()
        head = x[0]
        loc = _loc(x, loc)
        if head == QUOTE:
            datum = cterm(x[1], ctx)
            if isinstance(datum, (Slot, Compound)):
                def quoted(env):
                    return resolve(instantiate(datum, env))
                return quoted
            return lambda env: datum
        if head == FUNCTION:
            return _funcref(x[1], x.item_loc(1))
        if isinstance(head, str) and head in _SPECIAL:
            return _special(head, x, ctx, loc)
        if not isinstance(head, str):
            raise DomainError(f"cannot call {lisp.fmt(value(head))} as a function", loc)
        fn = lisp.lookup(head)
        if fn is None:
            raise DomainError(f"function {head} is not allowed: it is neither in plev's Lisp whitelist nor a "
                              f"registered extension", loc)
        args = tuple(expr(a, ctx, x.item_loc(i + 1)) for i, a in enumerate(x[1:]))

        def call(env):
            vals = [a(env) for a in args]
            try:
                return fn(*vals)
            except (TypeError, ValueError, ZeroDivisionError, IndexError) as e:
                raise EvalError(f"({head} {' '.join(lisp.fmt(v) for v in vals)}): {e}") from None
        return call
    if x == NIL:
        return lambda env: ()
    if x == "T":
        return lambda env: "T"
    if isinstance(x, str) and not isinstance(x, LispString) and not x.startswith(":"):
        raise DomainError(f"symbol {x} has no value here (quote it: '{x.lower()})", loc)
    return lambda env: x


def _funcref(name, loc):
    fn = lisp.lookup(name) if isinstance(name, str) else None
    if fn is None:
        raise DomainError(f"function {name} is not allowed: it is neither in plev's Lisp whitelist nor a registered "
                          f"extension", loc)
    ref = FuncRef(name, fn)
    return lambda env: ref


def _special(head, x, ctx, loc):
    parts = [expr(a, ctx, x.item_loc(i + 1)) for i, a in enumerate(x[1:])] if head not in (QUOTE, "COND") else []
    t = lisp.truthy
    if head == "IF":
        if len(parts) not in (2, 3):
            raise DomainError("if takes a test, a then and an optional else form", loc)
        c, a = parts[0], parts[1]
        b = parts[2] if len(parts) == 3 else (lambda env: ())
        return lambda env: a(env) if t(c(env)) else b(env)
    if head in ("WHEN", "UNLESS"):
        c, body = parts[0], parts[1:]
        want = head == "WHEN"

        def when(env):
            if t(c(env)) == want:
                v = ()
                for f in body:
                    v = f(env)
                return v
            return ()
        return when
    if head == "PROGN":
        def progn(env):
            v = ()
            for f in parts:
                v = f(env)
            return v
        return progn
    if head == "AND":
        def land(env):
            v = "T"
            for f in parts:
                v = f(env)
                if not t(v):
                    return ()
            return v
        return land
    if head == "OR":
        def lor(env):
            for f in parts:
                v = f(env)
                if t(v):
                    return v
            return ()
        return lor
    if head == "COND":
        clauses = []
        for i, cl in enumerate(x[1:]):
            if not isinstance(cl, SList) or not cl:
                raise DomainError("cond clause must be a list (test form ...)", x.item_loc(i + 1))
            clauses.append([expr(a, ctx, cl.item_loc(j)) for j, a in enumerate(cl)])

        def cond(env):
            for cl in clauses:
                v = cl[0](env)
                if t(v):
                    for f in cl[1:]:
                        v = f(env)
                    return v
            return ()
        return cond
    raise DomainError(f"unsupported special form {head}", loc)


# ---------------------------------------------------------------------------------------
# effects, task lists, clauses


@dataclass(frozen=True, slots=True)
class Effects:
    var: object = None                      # a term standing for the whole list
    items: tuple = ()                        # ("ATOM", term) | ("PROT", term) | ("FORALL", qv, goals, terms)


def effects(x, ctx: Ctx, loc: Loc) -> Effects:
    if is_var(x):
        return Effects(var=ctx.slot(x))
    if x == NIL or (isinstance(x, SList) and not x):
        return Effects()
    if not isinstance(x, SList):
        raise DomainError(f"expected a list of effects, got {lisp.fmt(value(x))}", loc)
    items = []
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
            if len(e) != 2:
                raise DomainError("(:protection atom) takes one atom", el)
            items.append(("PROT", cterm(e[1], ctx)))
        elif isinstance(e, SList) and e and isinstance(e[0], str):
            items.append(("ATOM", cterm(e, ctx)))
        elif is_var(e):
            items.append(("ATOM", cterm(e, ctx)))
        else:
            raise DomainError(f"an effect must be an atom (predicate arg ...), got {lisp.fmt(value(e))}", el)
    return Effects(items=tuple(items))


@dataclass(frozen=True, slots=True)
class TaskT:
    """A task template: name, immediate flag, compiled arguments."""

    name: str
    imm: bool
    args: tuple
    loc: Loc | None


def tasklist(x, ctx: Ctx, loc: Loc, task_locs: dict):
    """SHOP3's process-task-list: NIL → (:ordered (!!inop)); lists get :ordered; tasks :task."""
    if x == NIL or (isinstance(x, SList) and not x):
        return (ORDERED, TaskT(INOP, False, (), loc))
    if not isinstance(x, SList):
        raise DomainError(f"expected a task list, got {lisp.fmt(value(x))}", loc)
    head = x[0]
    if head in (ORDERED, UNORDERED):
        kind = ORDERED if head == ORDERED else UNORDERED
        return (kind,) + tuple(tasklist(c, ctx, x.item_loc(i + 1), task_locs) for i, c in enumerate(x[1:]))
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
        return TaskT(name, imm, tuple(cterm(a, ctx) for a in body[1:]), _loc(x, loc))
    return (ORDERED,) + tuple(tasklist(c, ctx, x.item_loc(i), task_locs) for i, c in enumerate(x))


@dataclass(frozen=True, slots=True)
class COperator:
    name: str
    nvars: int
    head: tuple
    pre: Pre | None
    dels: Effects
    adds: Effects
    cost: object
    loc: Loc


@dataclass(frozen=True, slots=True)
class CBranch:
    label: str
    pre: Pre
    tail: object
    loc: Loc


@dataclass(frozen=True, slots=True)
class CMethod:
    name: str
    nvars: int
    head: tuple
    branches: tuple
    loc: Loc


@dataclass(frozen=True, slots=True)
class CAxBranch:
    label: str
    first: bool
    goals: tuple            # (branch goal, CUT)
    loc: Loc


@dataclass(frozen=True, slots=True)
class CAxiom:
    pred: str
    nvars: int
    cut_slot: int
    head: tuple
    branches: tuple
    loc: Loc


@dataclass(slots=True)
class Program:
    domain: Domain
    operators: dict = field(default_factory=dict)
    methods: dict = field(default_factory=dict)
    axioms: dict = field(default_factory=dict)
    task_locs: dict = field(default_factory=dict)


def _effect_vars(x, out: list) -> list:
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


def compile_operator(op: Operator) -> COperator:
    ctx = Ctx(op.name)
    head = tuple(cterm(a, ctx) for a in op.head[1:])
    pre = precondition(op.pre, ctx, op.loc) if op.pre != NIL and not (isinstance(op.pre, SList) and not op.pre) else None
    known = set(term_vars(op.head, [])) | _all_vars(op.pre)
    for part in (op.dels, op.adds):
        for v in _effect_vars(part, []):
            if v not in known:
                raise DomainError(f"operator {op.name.lower()}: variable {v.lower()} in its effects is bound neither "
                                  f"by the head nor by the precondition", _loc(part, op.loc))
    dels = effects(op.dels, ctx, op.loc)
    adds = effects(op.adds, ctx, op.loc)
    cost = expr(op.cost, ctx, op.loc) if op.cost is not None else None
    return COperator(op.name, ctx.nvars, head, pre, dels, adds, cost, op.loc)


def _all_vars(x) -> set:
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


def compile_method(m: Method, task_locs: dict) -> CMethod:
    ctx = Ctx(m.name)
    head = tuple(cterm(a, ctx) for a in m.head[1:])
    branches = tuple(CBranch(b.label, precondition(b.pre, ctx, b.loc), tasklist(b.tail, ctx, b.loc, task_locs), b.loc)
                     for b in m.branches)
    return CMethod(m.name, ctx.nvars, head, branches, m.loc)


def compile_axiom(ax: Axiom) -> CAxiom:
    ctx = Ctx(ax.pred)
    head = tuple(cterm(a, ctx) for a in ax.head[1:])
    branches = []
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
        branches.append(CAxBranch(b.label, first, (g,), b.loc))
    cut = ctx.new_slot("%cut")
    cut_goal = Goal("CUT", ax.loc, slot=cut)
    branches = tuple(CAxBranch(b.label, b.first, b.goals + (cut_goal,), b.loc) for b in branches)
    return CAxiom(ax.pred, ctx.nvars, cut, head, branches, ax.loc)


def compile_domain(domain: Domain) -> Program:
    prog = Program(domain)
    for name, op in domain.operators.items():
        prog.operators[name] = compile_operator(op)
    prog.operators.setdefault(INOP, COperator(INOP, 0, (), None, Effects(), Effects(), lambda env: 0, domain.loc))
    for name, ms in domain.methods.items():
        prog.methods[name] = tuple(compile_method(m, prog.task_locs) for m in ms)
    for pred, axs in domain.axioms.items():
        prog.axioms[pred] = tuple(compile_axiom(a) for a in axs)
    return prog
