"""Special forms of the safe Lisp evaluator, as handlers of the compiler's ``FORMS`` table
(:mod:`plev_cli.shop2.lisp.compiling`): functions as values (``function``, ``lambda``),
conditionals, ``and``/``or``/``progn``, local variables and local functions.  Every form is
checked and compiled when the file is loaded."""

from __future__ import annotations

from collections.abc import Sequence

from plev_cli.errors import DomainError, Loc
from plev_cli.shop2.clause import value
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.compiling import Compiler, FormHandler
from plev_cli.shop2.lisp.iteration import block_node
from plev_cli.shop2.lisp.lambdalist import Scope, compile_lambda_list
from plev_cli.shop2.lisp.nodes import budget, constant, frame_at, is_symbol, new_frame
from plev_cli.shop2.lisp.refusals import refused
from plev_cli.shop2.lisp.runtime import Closure, Env, EvalError, Frame, Lambda, Node, Run, Value
from plev_cli.shop2.lisp.typespecs import ATOMIC, TypeTest, type_test
from plev_cli.shop2.reader import FUNCTION, NIL, QUOTE, LispString, SList

truthy = lisp.truthy


def strip_declarations(body: Sequence[object], locs: Sequence[Loc | None]) \
        -> tuple[Sequence[object], Sequence[Loc | None]]:
    """A function body without its docstring and ``declare`` forms."""
    start = 0
    while start < len(body) - 1 or (start < len(body) and _is_declare(body[start])):
        item = body[start]
        if isinstance(item, LispString) and start < len(body) - 1 or _is_declare(item):
            start += 1
        else:
            break
    return body[start:], locs[start:]


def _is_declare(form: object) -> bool:
    return isinstance(form, SList) and bool(form) and form[0] == "DECLARE"


# -- functions as values ------------------------------------------------------------

def form_quote(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``'x``."""
    c.arity(form, 1, 1, loc)
    return c.quoted(form[1])


def form_function(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``#'f``."""
    c.arity(form, 1, 1, loc)
    return function_node(c, form[1], scope, form.item_loc(1))


def form_lambda(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(lambda params body...)`` as a value."""
    return lambda_node(c, form, scope, loc)


def lambda_node(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """A node making a closure over the current frame."""
    if len(form) < 2:
        raise DomainError("lambda needs a parameter list", loc)
    lam = make_lambda(c, "LAMBDA", form[1], list(form[2:]), form.locs[2:], scope, loc)
    return lambda env, frame, run: Closure("LAMBDA", lam, frame, env)


def function_node(c: Compiler, designator: object, scope: Scope | None, loc: Loc | None) -> Node:
    """``#'f`` / ``(function f)``: the function value, resolved now."""
    if isinstance(designator, SList) and designator and designator[0] == "LAMBDA":
        return lambda_node(c, designator, scope, loc)
    if not is_symbol(designator):
        raise DomainError(f"function: expected a function name or a lambda, got {lisp.fmt(value(designator))}",
                          loc)
    name = str(designator)
    local = scope.find(name, functions=True) if scope is not None else None
    if local is not None:
        up, slot = local
        return lambda env, frame, run: frame_at(frame, up)[slot]
    if name in c.library.function_names:
        functions = c.library.functions
        return lambda env, frame, run: functions[name]
    function = c.library.function_value(name)
    if function is None:
        return refused(c.library, name, loc)
    return constant(function)


def make_lambda(c: Compiler, name: str, params: object, body: Sequence[object], locs: Sequence[Loc | None],
                scope: Scope | None, loc: Loc | None, block: str | None = None) -> Lambda:
    """Compile a lambda list and body (an implicit block ``block`` around the body)."""
    inner = Scope(scope)
    what = f"function {name.lower()}" if name != "LAMBDA" else "lambda"
    binder, _ = compile_lambda_list(params, inner, c.compile, loc, what)
    body, locs = strip_declarations(body, locs)
    node = c.compile_body(body, inner, locs, loc)
    if block is not None:
        node = block_node(block, node)
    return Lambda(name, inner.size, binder, (node,))


# -- conditionals ---------------------------------------------------------------------

def form_if(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(if test then [else])``."""
    c.arity(form, 2, 3, loc)
    test, then = c.arguments(form, 1, scope, loc)[:2]
    other = c.compile(form[3], scope, form.item_loc(3)) if len(form) == 4 else None
    if other is None:
        return lambda env, frame, run: then(env, frame, run) if truthy(test(env, frame, run)) else ()
    return lambda env, frame, run: then(env, frame, run) if truthy(test(env, frame, run)) else \
        other(env, frame, run)


def form_when(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(when test body...)``."""
    c.arity(form, 1, None, loc)
    test = c.compile(form[1], scope, form.item_loc(1))
    body = c.compile_body(list(form[2:]), scope, form.locs[2:], loc)
    return lambda env, frame, run: body(env, frame, run) if truthy(test(env, frame, run)) else ()


def form_unless(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(unless test body...)``."""
    c.arity(form, 1, None, loc)
    test = c.compile(form[1], scope, form.item_loc(1))
    body = c.compile_body(list(form[2:]), scope, form.locs[2:], loc)
    return lambda env, frame, run: () if truthy(test(env, frame, run)) else body(env, frame, run)


def form_cond(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(cond (test body...)...)``: a clause without body gives its test's value."""
    clauses = []
    for i, clause in enumerate(form[1:]):
        if not isinstance(clause, SList) or not clause:
            raise DomainError("a cond clause must be a list (test form ...)", form.item_loc(i + 1))
        test = c.compile(clause[0], scope, clause.item_loc(0))
        body = c.compile_body(list(clause[1:]), scope, clause.locs[1:], loc) if len(clause) > 1 else None
        clauses.append((test, body))

    def cond(env: Env, frame: Frame, run: Run | None) -> Value:
        for test, body in clauses:
            result = test(env, frame, run)
            if truthy(result):
                return body(env, frame, run) if body is not None else result
        return ()
    return cond


def form_case(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(case key ((k...) body...) (k body...) (otherwise body...))``, compared with eql."""
    c.arity(form, 1, None, loc)
    key = c.compile(form[1], scope, form.item_loc(1))
    clauses: list[tuple[tuple[Value, ...] | None, Node]] = []
    for i, clause in enumerate(form[2:]):
        if not isinstance(clause, SList) or not clause:
            raise DomainError("a case clause must be a list (keys form ...)", form.item_loc(i + 2))
        keys = clause[0]
        body = c.compile_body(list(clause[1:]), scope, clause.locs[1:], loc)
        if keys in ("T", "OTHERWISE"):
            clauses.append((None, body))
        else:
            listed = tuple(keys) if isinstance(keys, SList) else (keys,)
            clauses.append((tuple(() if k == NIL else k for k in listed), body))
    exhaustive = form[0] == "ECASE"

    def case(env: Env, frame: Frame, run: Run | None) -> Value:
        value = key(env, frame, run)
        for keys, body in clauses:
            if keys is None or any(lisp.eql(value, k) for k in keys):
                return body(env, frame, run)
        if exhaustive:
            raise EvalError(f"ecase: {lisp.fmt(value)} matches no clause")
        return ()
    return case


def form_typecase(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(typecase key (type body...)... [(otherwise body...)])``: the body of the first clause
    whose type the key's value is of (CLHS 5.3 typecase; types: :mod:`~plev_cli.shop2.lisp.typespecs`);
    ``etypecase`` has no otherwise clause and signals an error when no type matches."""
    c.arity(form, 1, None, loc)
    what = str(form[0]).lower()
    key = c.compile(form[1], scope, form.item_loc(1))
    exhaustive = form[0] == "ETYPECASE"
    clauses: list[tuple[TypeTest, Node]] = []
    for i, clause in enumerate(form[2:]):
        clause_loc = form.item_loc(i + 2)
        if not isinstance(clause, SList) or not clause:
            raise DomainError(f"a {what} clause must be a list (type form ...)", clause_loc)
        body = c.compile_body(list(clause[1:]), scope, clause.locs[1:], loc)
        if clause[0] == "OTHERWISE" and not exhaustive:
            if i != len(form) - 3:
                raise DomainError(f"{what}: the otherwise clause must be the last", clause_loc)
            clauses.append((ATOMIC["T"], body))
        else:
            clauses.append((type_test(clause[0], clause.item_loc(0), what), body))

    def typecase(env: Env, frame: Frame, run: Run | None) -> Value:
        value = key(env, frame, run)
        for test, body in clauses:
            if test(value):
                return body(env, frame, run)
        if exhaustive:
            raise EvalError(f"etypecase: {lisp.fmt(value)} is of none of the clauses' types")
        return ()
    return typecase


def form_and(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(and form...)``: the last value, or NIL at the first false one."""
    parts = c.arguments(form, 1, scope, loc)

    def land(env: Env, frame: Frame, run: Run | None) -> Value:
        result: object = "T"
        for part in parts:
            result = part(env, frame, run)
            if not truthy(result):
                return ()
        return result
    return land


def form_or(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(or form...)``: the first true value, or NIL."""
    parts = c.arguments(form, 1, scope, loc)

    def lor(env: Env, frame: Frame, run: Run | None) -> Value:
        for part in parts:
            result = part(env, frame, run)
            if truthy(result):
                return result
        return ()
    return lor


def form_progn(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(progn form...)``."""
    return c.compile_body(list(form[1:]), scope, form.locs[1:], loc)


# -- local variables and functions --------------------------------------------------

def form_let(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(let ((var init)...) body...)``; ``let*`` binds one after the other."""
    c.arity(form, 1, None, loc)
    bindings = form[1] if form[1] != NIL else SList([], loc)
    if not isinstance(bindings, SList):
        raise DomainError(f"{form[0].lower()}: expected a list of bindings", form.item_loc(1))
    inner = Scope(scope)
    sequential = form[0] == "LET*"
    slots_inits = []
    for j, binding in enumerate(bindings):
        bloc = bindings.item_loc(j)
        name, init_form = local_binding(binding, bloc, form[0])
        init = c.compile(init_form, inner if sequential else scope, bloc)
        slots_inits.append((inner.add_variable(name), init))
    body = c.compile_body(list(form[2:]), inner, form.locs[2:], loc)

    def let(env: Env, frame: Frame, run: Run | None) -> Value:
        new = new_frame(frame, inner)
        for slot, init in slots_inits:
            new[slot] = init(env, new if sequential else frame, run)
        return body(env, new, run)
    return let


def local_binding(binding: object, loc: Loc | None, what: str) -> tuple[str, object]:
    """``var``, ``(var)`` or ``(var init)``."""
    if isinstance(binding, str) and not isinstance(binding, LispString):
        return binding, NIL
    if isinstance(binding, SList) and 1 <= len(binding) <= 2 and isinstance(binding[0], str):
        return binding[0], binding[1] if len(binding) == 2 else NIL
    raise DomainError(f"{what.lower()}: a binding must be var or (var init)", loc)


def form_flet(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(flet ((name params body...)...) body...)``; in ``labels`` the functions see
    each other and themselves (recursion)."""
    c.arity(form, 1, None, loc)
    definitions = form[1] if form[1] != NIL else SList([], loc)
    if not isinstance(definitions, SList):
        raise DomainError(f"{form[0].lower()}: expected a list of function definitions", form.item_loc(1))
    inner = Scope(scope)
    recursive = form[0] == "LABELS"
    names = []
    for j, definition in enumerate(definitions):
        if not isinstance(definition, SList) or len(definition) < 2 or not isinstance(definition[0], str):
            raise DomainError(f"{form[0].lower()}: a definition is (name params body...)", definitions.item_loc(j))
        names.append(definition[0])
    slots = [inner.add_function(n) for n in names] if recursive else []
    lambdas = [make_lambda(c, d[0], d[1], list(d[2:]), d.locs[2:], inner if recursive else scope,
                           definitions.item_loc(j), block=d[0]) for j, d in enumerate(definitions)]
    if not recursive:
        slots = [inner.add_function(n) for n in names]
    body = c.compile_body(list(form[2:]), inner, form.locs[2:], loc)

    def flet(env: Env, frame: Frame, run: Run | None) -> Value:
        new = new_frame(frame, inner)
        for name, slot, lam in zip(names, slots, lambdas):
            new[slot] = Closure(name, lam, new if recursive else frame, env)
        return body(env, new, run)
    return flet


def form_destructuring_bind(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(destructuring-bind pattern list body...)``."""
    c.arity(form, 2, None, loc)
    inner = Scope(scope)
    binder, _ = compile_lambda_list(form[1], inner, c.compile, form.item_loc(1), "destructuring-bind",
                                    patterns=True)
    source = c.compile(form[2], scope, form.item_loc(2))
    body = c.compile_body(list(form[3:]), inner, form.locs[3:], loc)

    def destructure(env: Env, frame: Frame, run: Run | None) -> Value:
        data = source(env, frame, run)
        if data != () and not isinstance(data, tuple):
            raise EvalError(f"destructuring-bind: {lisp.fmt(data)} is not a list")
        new = new_frame(frame, inner)
        binder(env, new, list(data), budget(run, c.library))
        return body(env, new, run)
    return destructure


FORMS: dict[str, FormHandler] = {
    QUOTE: form_quote, FUNCTION: form_function, "LAMBDA": form_lambda, "IF": form_if, "WHEN": form_when,
    "UNLESS": form_unless, "COND": form_cond, "CASE": form_case, "ECASE": form_case, "TYPECASE": form_typecase,
    "ETYPECASE": form_typecase, "AND": form_and, "OR": form_or, "PROGN": form_progn, "LET": form_let,
    "LET*": form_let, "FLET": form_flet, "LABELS": form_flet, "DESTRUCTURING-BIND": form_destructuring_bind,
}
