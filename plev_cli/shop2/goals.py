"""Preconditions compiled into trees of goal objects, dispatched through the prover's
``SOLVERS`` table, and Lisp expressions compiled into closures ``f(env)`` by the safe
evaluator (:mod:`plev_cli.shop2.lisp.compile`).  Forbidden functions are rejected here, before
anything runs."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from plev_cli.errors import DomainError, Loc, PlanningError
from plev_cli.records import Frozen, setfield
from plev_cli.shop2.clause import Ctx, cterm, term_vars, value
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.compile import PYTHON_ERRORS, LispCompiler, error_text
from plev_cli.shop2.lisp.runtime import Closure, EvalError, FuncRef, Library, Run, guarded
from plev_cli.shop2.model import is_var
from plev_cli.shop2.reader import FUNCTION, NIL, QUOTE, LispString, SList

Expr = Callable[[list[object]], object]
GoalCompiler = Callable[[SList, Ctx, Loc], "Goal"]


class Goal(Frozen):
    """One compiled condition: ``kind`` picks the prover's solver; the other fields are what
    that solver reads."""

    __slots__ = ("kind", "loc", "pred", "args", "sub", "qv", "expr", "slot", "extra")
    kind: str
    loc: Loc | None
    pred: str
    args: tuple[Any, ...]
    sub: tuple[tuple[Goal, ...], ...]   # sub goal lists
    qv: tuple[Any, ...]                 # query variable slots of sub-queries (tuples of them for OR)
    expr: object      # compiled expression
    slot: int
    extra: object

    def __init__(self, kind: str, loc: Loc | None, pred: str = "", args: tuple[Any, ...] = (),
                 sub: tuple[tuple[Goal, ...], ...] = (), qv: tuple[Any, ...] = (), expr: object = None, slot: int = -1,
                 extra: object = None) -> None:
        setfield(self, "kind", kind)
        setfield(self, "loc", loc)
        setfield(self, "pred", pred)
        setfield(self, "args", args)
        setfield(self, "sub", sub)
        setfield(self, "qv", qv)
        setfield(self, "expr", expr)
        setfield(self, "slot", slot)
        setfield(self, "extra", extra)


class Pre(Frozen):
    """A compiled precondition: plain goal list, ``:first`` or ``:sort-by``."""

    __slots__ = ("mode", "goals", "qv", "key", "cmp")
    mode: str                # "plain" | "first" | "sort"
    goals: tuple[Goal, ...]
    qv: tuple[int, ...]      # slots of the query's variables
    key: object       # :sort-by key expression
    cmp: object       # :sort-by comparator callable (None → <)

    def __init__(self, mode: str, goals: tuple[Goal, ...], qv: tuple[int, ...], key: object = None,
                 cmp: object = None) -> None:
        setfield(self, "mode", mode)
        setfield(self, "goals", goals)
        setfield(self, "qv", qv)
        setfield(self, "key", key)
        setfield(self, "cmp", cmp)


def _loc(form: object, default: Loc) -> Loc:
    return getattr(form, "loc", None) or default


def goal_list(x: object, ctx: Ctx, loc: Loc) -> tuple[Goal, ...]:
    """A goal list: NIL, a list of goals, or a single goal form (SHOP3's reading)."""
    if x == NIL or (isinstance(x, SList) and not x):
        return ()
    if not isinstance(x, SList):
        raise DomainError(f"expected a list of conditions, got {lisp.fmt(value(x))}", loc)
    if isinstance(x[0], SList):
        return conjunction(x, ctx, loc)
    return (goal(x, ctx, _loc(x, loc)),)


def conjunction(x: SList, ctx: Ctx, loc: Loc) -> tuple[Goal, ...]:
    """The goals of a list proved one element at a time, as SHOP3's prover walks it: each list
    element is a goal, and once the rest of the list starts with a symbol, that rest is one atom
    (``((different ?a ?b) hoist ?h)`` is ``(different ?a ?b)`` and ``(hoist ?h)``).  A variable
    element stands for a whole condition, and an empty one, ``()``, is true (SHOP3's ``(and)``)."""
    out: list[Goal] = []
    for i, e in enumerate(x):
        if e == NIL or (isinstance(e, SList) and not e):
            continue
        if isinstance(e, SList) or is_var(e):
            out.append(goal(e, ctx, x.item_loc(i)))
            continue
        rest = SList(x[i:], x.item_loc(i), x.locs[i:])
        out.append(goal(rest, ctx, x.item_loc(i)))
        break
    return tuple(out)


def reached_error(message: str, loc: Loc) -> Goal:
    """A condition SHOP3 loads but cannot prove: an error when planning reaches it."""
    return Goal("ERROR", loc, extra=message)


def _qv(x: object, ctx: Ctx) -> tuple[int, ...]:
    return tuple(ctx.slot(v).i for v in term_vars(x, []))


def goal(x: object, ctx: Ctx, loc: Loc) -> Goal:
    """One condition form as a goal."""
    if is_var(x):  # a variable standing for a whole condition, bound at run time
        return Goal("META", loc, slot=ctx.slot(x).i)
    if not isinstance(x, SList) or not x:
        raise DomainError(f"a condition must be a list (predicate arg ...), got {lisp.fmt(value(x))}", loc)
    loc = _loc(x, loc)
    head = x[0]
    if isinstance(head, SList):
        gl = goal_list(x, ctx, loc)
        return Goal("AND", loc, sub=(gl,), qv=_qv(x, ctx))
    compile_fn = GOAL_COMPILERS.get(head) if isinstance(head, str) else None
    if compile_fn is not None:
        return compile_fn(x, ctx, loc)
    if not isinstance(head, str) or isinstance(head, LispString):   # a number or a string: no fact or axiom has it
        return Goal("OR", loc)
    # any other symbol, a keyword such as :protection or :immediate included, is a predicate: SHOP3
    # proves it from the facts and axioms of that name (there are usually none, so it fails)
    return Goal("ATOM", loc, pred=head, args=tuple(cterm(a, ctx) for a in x[1:]))


def _arity(x: SList, n: int, loc: Loc, what: str) -> None:
    if len(x) - 1 != n:
        raise DomainError(f"{what} takes {n} argument(s), got {len(x) - 1}", loc)


def _and(x: SList, ctx: Ctx, loc: Loc) -> Goal:
    """``(and g ...)``: its arguments read as a goal list (``(and hoist ?h)`` is ``(hoist ?h)``)."""
    args = SList(x[1:], loc, x.locs[1:])
    return Goal("AND", loc, sub=(conjunction(args, ctx, loc),), qv=_qv(args, ctx))


def _or(x: SList, ctx: Ctx, loc: Loc) -> Goal:
    """``(or d ...)``: each disjunct a goal list; one that is not a list is SHOP3's type error when
    the disjunction reaches it."""
    subs: list[tuple[Goal, ...]] = []
    qvs = []
    for i, d in enumerate(x[1:]):
        dl = x.item_loc(i + 1)
        if isinstance(d, SList) or d == NIL or is_var(d):
            subs.append(goal_list(d, ctx, dl))
        else:
            subs.append((reached_error(f"or: the disjunct {lisp.fmt(value(d))} is not a list of conditions", dl),))
        qvs.append(_qv(d, ctx))
    return Goal("OR", loc, sub=tuple(subs), qv=tuple(qvs))


def _not(x: SList, ctx: Ctx, loc: Loc) -> Goal:
    """``(not g)``; ``(not p a)`` is SHOP3's arity error when planning reaches it, and a symbol
    argument, ``(not p)``, is the atom ``(p)``."""
    if len(x) != 2:
        return reached_error(f"not takes 1 argument, got {len(x) - 1}: {lisp.fmt(value(x))}", loc)
    return Goal("NOT", loc, sub=(conjunction(SList(x[1:], loc, x.locs[1:]), ctx, loc),))


def _imply(x: SList, ctx: Ctx, loc: Loc) -> Goal:
    _arity(x, 2, loc, "imply")
    a = goal(x[1], ctx, x.item_loc(1))
    b = goal(x[2], ctx, x.item_loc(2))
    orgoal = Goal("OR", loc, sub=((Goal("NOT", loc, sub=((a,),)),), (b,)),
                  qv=(_qv(x[1], ctx), _qv(x[2], ctx)))
    return Goal("IMPLY", loc, sub=((orgoal,),), qv=_qv(SList(x[1:]), ctx), extra=tuple(_qv(x[1], ctx)))


def _quantifier(kind: str) -> GoalCompiler:
    def comp(x: SList, ctx: Ctx, loc: Loc) -> Goal:
        _arity(x, 3, loc, kind.lower())
        bounds, conds = x[2], x[3]
        return Goal(kind, loc, sub=(goal_list(bounds, ctx, x.item_loc(2)), goal_list(conds, ctx, x.item_loc(3))),
                    qv=_qv(bounds, ctx))
    return comp


def _eval(x: SList, ctx: Ctx, loc: Loc) -> Goal:
    """``(eval expr)``; with another number of arguments SHOP3's assertion fails when planning
    reaches it (an axiom's unreachable ``(eval error "...")`` branch loads)."""
    if len(x) != 2:
        return reached_error(f"eval takes 1 argument, got {len(x) - 1}: {lisp.fmt(value(x))}", loc)
    return Goal("EVAL", loc, expr=expr(x[1], ctx, x.item_loc(1)))


def _call(x: SList, ctx: Ctx, loc: Loc) -> Goal:
    if len(x) < 2:
        raise DomainError("call needs a function name", loc)
    return Goal("EVAL", loc, expr=expr(x, ctx, loc))


def _assign(kind: str) -> GoalCompiler:
    """``(assign ?v expr)``, ``(assign* ?v expr)``.  As SHOP3 reads them, arguments after the
    expression are ignored and a missing expression is NIL; ``(assign constant expr)`` holds when
    the value is EQUALP to the constant."""
    def comp(x: SList, ctx: Ctx, loc: Loc) -> Goal:
        if len(x) < 2:
            raise DomainError(f"{kind.lower()} needs a variable and an expression", loc)
        value_form = x[2] if len(x) > 2 else NIL
        value_expr = expr(value_form, ctx, x.item_loc(2) if len(x) > 2 else loc)
        if not is_var(x[1]) and not term_vars(x[1], []):
            test = _equal_to if kind == "ASSIGN" else _member_of
            return Goal("EVAL", loc, expr=test(value(x[1]), value_expr))
        if not is_var(x[1]):
            raise DomainError(f"{kind.lower()}: the first argument must be a variable", x.item_loc(1))
        return Goal(kind, loc, slot=ctx.slot(x[1]).i, expr=value_expr)
    return comp


def _equal_to(constant: object, value_expr: Expr) -> Expr:
    return lambda env: lisp.lbool(lisp.equalp(constant, value_expr(env)))


def _member_of(constant: object, value_expr: Expr) -> Expr:
    """``(assign* constant expr)``: SHOP3 tries each value and keeps those EQUALP to the constant;
    the answers being the same, it holds once when any is."""
    def test(env: list[object]) -> object:
        values = value_expr(env)
        if not isinstance(values, tuple):
            raise EvalError("assign*: the expression must give a list")
        return lisp.lbool(any(lisp.equalp(constant, v) for v in values))
    return test


def _collect(kind: str) -> GoalCompiler:
    def comp(x: SList, ctx: Ctx, loc: Loc) -> Goal:
        if len(x) != 4:   # SHOP3 destructures (term condition variable) when it proves the goal
            return reached_error(f"{kind.lower()} takes 3 arguments (term condition variable), got {len(x) - 1}",
                                 loc)
        if not is_var(x[3]):
            raise DomainError(f"{kind.lower()}: the result must be a variable", x.item_loc(3))
        bounds = x[2]
        return Goal(kind, loc, args=(cterm(x[1], ctx),), sub=(goal_list(SList([bounds], loc), ctx, x.item_loc(2)),),
                    qv=_qv(bounds, ctx), slot=ctx.slot(x[3]).i)
    return comp


def _enforce(x: SList, ctx: Ctx, loc: Loc) -> Goal:
    """``(enforce condition message args…)``: like the condition, but an error when it fails."""
    if len(x) < 2:   # SHOP3 destructures (enforce condition . message) when it proves the goal
        return reached_error("enforce needs a condition", loc)
    cond = x[1]
    message = " ".join(lisp.fmt(value(a)) if not isinstance(a, LispString) else str(a) for a in x[2:])
    return Goal("ENFORCE", loc, sub=(goal_list(SList([cond], loc), ctx, x.item_loc(1)),), qv=_qv(cond, ctx),
                extra=message or f"enforce failed: {lisp.fmt(value(cond))}")


def _external(x: SList, ctx: Ctx, loc: Loc) -> Goal:
    """``(:external condition…)``: SHOP3 asks an external source first; plev has none, so the
    condition is proved against the state, as SHOP3 does when the source gives no answer."""
    args = SList(x[1:], loc, x.locs[1:])
    return Goal("AND", loc, sub=(goal_list(args, ctx, loc),), qv=_qv(args, ctx))


GOAL_COMPILERS: dict[str, GoalCompiler] = {
    "ENFORCE": _enforce, ":EXTERNAL": _external,
    "AND": _and, "OR": _or, "NOT": _not, "IMPLY": _imply,
    "FORALL": _quantifier("FORALL"), "EXISTS": _quantifier("EXISTS"),
    "EVAL": _eval, "CALL": _call, "ASSIGN": _assign("ASSIGN"), "ASSIGN*": _assign("ASSIGN*"),
    "SETOF": _collect("SETOF"), "BAGOF": _collect("BAGOF"),
}


def precondition(x: object, ctx: Ctx, loc: Loc) -> Pre:
    """A precondition: plain, ``(:first ...)`` or ``(:sort-by key [comparator] ...)``."""
    if isinstance(x, SList) and x and x[0] == ":FIRST":
        rest = SList(x[1:], loc, x.locs[1:])
        goals = goal_list(rest, ctx, loc) if rest else ()
        return Pre("first", goals, _qv(rest, ctx))
    if isinstance(x, SList) and x and x[0] == ":SORT-BY":
        if len(x) not in (3, 4):
            raise DomainError(":sort-by takes (:sort-by key [comparator] conditions)", loc)
        numeric = len(x) == 3 or _names_function(x[2], NUMERIC_ORDERS)
        key = _sort_key(expr(x[1], ctx, x.item_loc(1)), x.item_loc(1), numeric)
        cmp = _comparator(expr(x[2], ctx, x.item_loc(2)), x.item_loc(2)) if len(x) == 4 else None
        body = x[-1]
        goals = goal_list(body, ctx, x.item_loc(len(x) - 1))
        return Pre("sort", goals, _qv(body, ctx), key, cmp)
    return Pre("plain", goal_list(x, ctx, loc), _qv(x, ctx))


NUMERIC_ORDERS = ("<", "<=", ">", ">=")


def _names_function(form: object, names: tuple[str, ...]) -> bool:
    """``#'f`` or ``'f`` for one of ``names``."""
    return isinstance(form, SList) and len(form) == 2 and form[0] in (FUNCTION, QUOTE) and form[1] in names


def _sort_key(key: Expr, loc: Loc, numeric: bool) -> Expr:
    """The :sort-by key, positioned on error; with a numeric order (the default <) the key must
    be a real number, as Lisp's < demands."""
    def checked(env: list[object]) -> object:
        try:
            value = key(env)
        except EvalError as e:
            raise PlanningError(f":sort-by key: {e}", loc) from None
        if numeric and not lisp.is_number(value):
            raise PlanningError(f":sort-by key {lisp.fmt(value)} is not a number, which the order < or > "
                                f"needs", loc)
        return value
    return checked


def _comparator(comparator: Expr, loc: Loc) -> Expr:
    """The :sort-by comparator: a function value whose errors are positioned."""
    def checked(env: list[object]) -> object:
        try:
            function = comparator(env)
        except EvalError as e:
            raise PlanningError(f":sort-by comparator: {e}", loc) from None
        if not isinstance(function, FuncRef):
            raise PlanningError(f":sort-by comparator {lisp.fmt(function)} is not a function (write #'f)", loc)
        if function.name in NUMERIC_ORDERS:
            return function
        return FuncRef(function.name, _positioned(function, loc))
    return checked


def _positioned(function: FuncRef, loc: Loc) -> Callable[..., object]:
    """The comparator of one sort: every comparison shares one budget (a file's function runs under
    it; a built-in's work is bounded by its arguments)."""
    run = Run()

    def call(*args: object) -> object:
        try:
            if isinstance(function, Closure):
                return guarded(lambda: function.invoke(list(args), run))
            return function.fn(*args)
        except EvalError as e:
            raise PlanningError(f":sort-by comparator: {e}", loc) from None
        except PYTHON_ERRORS as e:
            raise PlanningError(f":sort-by comparator {error_text(function.name, list(args), e)}", loc) from None
    return call


# ---------------------------------------------------------------------------------------
# expressions


def expr(x: object, ctx: Ctx, loc: Loc) -> Expr:
    """Compile a Lisp expression of a clause to a closure ``f(env) -> value``."""
    library = ctx.library if ctx.library is not None else Library()
    return LispCompiler(library, ctx, ctx.where).top(x, loc)
