"""Calls through values and data in the safe Lisp evaluator, as handlers of the compiler's
``FORMS`` table (:mod:`plev_cli.shop2.lisp.compiling`): ``funcall apply call eval format intern
make-symbol`` and backquote.

What is refused, at load time: ``funcall``/``apply`` of a function computed by a call (name it
with ``#'f``, ``'f``, a lambda, or pass it in a variable), ``eval`` of a string (plev never reads
code at run time), ``intern`` into a package; when evaluated, ``format`` to anything but ``nil``,
``t`` or a standard stream.  At run time a
symbol used as a function must name a function the load-time check allows."""

from __future__ import annotations

from plev_cli.errors import DomainError, Loc
from plev_cli.shop2.clause import Ctx
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.compiling import Compiler, FormHandler
from plev_cli.shop2.lisp.forms import function_node, lambda_node
from plev_cli.shop2.lisp.lambdalist import Scope
from plev_cli.shop2.lisp.nodes import apply_node, to_slist
from plev_cli.shop2.lisp.output import check_stream
from plev_cli.shop2.lisp.runtime import Env, EvalError, Frame, Node, Run, Value, check_value, guarded
from plev_cli.shop2.reader import FUNCTION, QUASIQUOTE, QUOTE, UNQUOTE, UNQUOTE_SPLICING, LispString, SList
from plev_cli.shop2.syntax import is_var
from plev_cli.shop2.terms import resolve_value


def function_argument(c: Compiler, form: object, scope: Scope | None, loc: Loc | None, what: str) -> Node:
    """The function argument of funcall/apply/call, checked now."""
    if isinstance(form, SList) and form and form[0] in (FUNCTION, QUOTE) and len(form) == 2:
        return function_node(c, form[1], scope, loc)
    if isinstance(form, SList) and form and form[0] == "LAMBDA":
        return lambda_node(c, form, scope, loc)
    if isinstance(form, str) and not isinstance(form, LispString):
        return c.compile(form, scope, loc)
    raise DomainError(f"{what} of a function computed at run time is not allowed: name it with #'f or 'f, "
                      f"write a lambda, or pass it in a variable", loc)


def form_funcall(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(funcall f args...)`` / ``(apply f args... list)``."""
    spread = form[0] == "APPLY"
    c.arity(form, 2 if spread else 1, None, loc)
    function = function_argument(c, form[1], scope, form.item_loc(1), form[0].lower())
    return apply_node(c.library, function, c.arguments(form, 2, scope, loc), form[0], spread=spread)


def form_call(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """SHOP's ``(call f args...)``: ``f`` applied to the arguments."""
    c.arity(form, 1, None, loc)
    head = form[1]
    args = c.arguments(form, 2, scope, loc)
    if isinstance(head, str) and not isinstance(head, LispString) and not (
            scope is not None and scope.find(head) is not None) and not head.startswith("?"):
        return c.call_named(head, args, scope, form.item_loc(1))
    function = function_argument(c, head, scope, form.item_loc(1), "call")
    return apply_node(c.library, function, args, "CALL")


def form_eval(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(eval x)`` inside an expression: x's value, evaluated again when it is a form."""
    c.arity(form, 1, 1, loc)
    if isinstance(form[1], LispString):
        raise DomainError("eval of a string is not allowed: plev never reads code at run time", loc)
    argument = c.compile(form[1], scope, form.item_loc(1))

    def evaluate(env: Env, frame: Frame, run: Run | None) -> Value:
        if run is None:
            fresh = c.library.new_run()
            return guarded(lambda: eval_value(c, argument(env, frame, fresh), fresh))
        return eval_value(c, argument(env, frame, run), run)
    return evaluate


def form_format(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(format nil control args...)``: a new string; ``(format t ...)`` (or a standard
    stream): the text written to the library's output (never a file), NIL."""
    c.arity(form, 2, None, loc)
    control = form[2]
    if isinstance(control, LispString):
        try:
            lisp.check_format(control)
        except ValueError as e:
            raise DomainError(f"format: {e}", form.item_loc(2)) from None
    destination = c.compile(form[1], scope, form.item_loc(1))
    control_node = c.compile(control, scope, form.item_loc(2))
    args = c.arguments(form, 3, scope, loc)
    output = c.library.output

    def format_node(env: Env, frame: Frame, run: Run | None) -> Value:
        where = destination(env, frame, run)
        text = control_node(env, frame, run)
        if not isinstance(text, LispString):
            raise EvalError(f"format: the control {lisp.fmt(text)} is not a string")
        try:
            if where == ():
                return lisp.format_nil(text, [a(env, frame, run) for a in args])
            check_stream(where, "FORMAT")
            output.write(lisp.format_nil(text, [a(env, frame, run) for a in args], output.at_line_start))
            return ()
        except (TypeError, ValueError) as e:
            raise EvalError(f"format: {e}") from None
    return format_node


def form_intern(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(intern string)`` / ``(make-symbol string)``: a symbol of that name (plev has no
    packages, a symbol is data and nothing more)."""
    if len(form) > 2 and form[0] == "INTERN":
        raise DomainError("intern into a package is not allowed: plev has no packages; write (intern name)", loc)
    c.arity(form, 1, 1, loc)
    name = c.compile(form[1], scope, form.item_loc(1))

    def make_symbol(env: Env, frame: Frame, run: Run | None) -> Value:
        text = name(env, frame, run)
        if not isinstance(text, LispString):
            raise EvalError(f"{form[0].lower()}: {lisp.fmt(text)} is not a string")
        return lisp.symbol_from_string(text)
    return make_symbol


# -- backquote ------------------------------------------------------------------------

def form_quasiquote(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """```template``: the template as data, with ``,x`` evaluated and ``,@x`` spliced in; a
    clause variable inside is its value (SHOP3 substitutes before evaluating)."""
    c.arity(form, 1, 1, loc)
    return template(c, form[1], scope, form.item_loc(1))


def template(c: Compiler, part: object, scope: Scope | None, loc: Loc | None) -> Node:
    """One part of a backquote template."""
    if isinstance(part, SList) and part and part[0] == UNQUOTE and len(part) == 2:
        return c.compile(part[1], scope, part.item_loc(1))
    if isinstance(part, SList) and part and part[0] in (QUASIQUOTE, UNQUOTE_SPLICING):
        raise DomainError("nested backquotes and ,@ outside a list are not supported", loc)
    if not isinstance(part, SList):
        return c.quoted(part)
    pieces = []
    for i, item in enumerate(part):
        item_loc = part.item_loc(i)
        if isinstance(item, SList) and item and item[0] == UNQUOTE_SPLICING and len(item) == 2:
            pieces.append((True, c.compile(item[1], scope, item.item_loc(1))))
        else:
            pieces.append((False, template(c, item, scope, item_loc)))
    tail = template(c, part.tail, scope, loc) if part.tail is not None else None

    def build(env: Env, frame: Frame, run: Run | None) -> Value:
        out: list[Value] = []
        for splice, node in pieces:
            value = node(env, frame, run)
            if splice:
                if not isinstance(value, tuple):
                    raise EvalError(f",@ of {lisp.fmt(value)}, which is not a list")
                out.extend(value)
            else:
                out.append(value)
        if tail is not None:
            end = tail(env, frame, run)
            return check_value(tuple(out) + (end if isinstance(end, tuple) else (".", end)), run, "a backquote")
        return check_value(tuple(out), run, "a backquote")
    return build


# -- a clause variable as the function (SHOP3 substitutes, then evaluates) -----------------
def substituted_call(c: Compiler, ctx: Ctx, form: SList, loc: Loc | None) -> Node:
    """``(?f args...)`` in a clause (``ctx``): the form with the clause variables' values put in,
    compiled and checked when it is evaluated (its function is known only then)."""
    slots: dict[str, int] = {}

    def allocate(part: object) -> None:   # at compile time: every variable of the form gets its slot
        if isinstance(part, str) and is_var(part):
            slots[part] = ctx.slot(part).i
        elif isinstance(part, SList):
            for e in part:
                allocate(e)
            if part.tail is not None:
                allocate(part.tail)
    allocate(form)

    def substitute(part: object, env: Env) -> object:
        if isinstance(part, str) and is_var(part):
            value = resolve_value(env[slots[part]])
            if value is None:
                raise EvalError(f"variable {part} is unbound")
            return to_slist(value, loc)
        if isinstance(part, SList):
            return SList([substitute(e, env) for e in part], part.loc, part.locs,
                         substitute(part.tail, env) if part.tail is not None else None)
        return part

    def call(env: Env, frame: Frame, run: Run | None) -> Value:
        return c.eval_form(substitute(form, env), run)
    return call


def eval_value(c: Compiler, datum: Value, run: Run | None) -> Value:
    """The second evaluation of ``(eval x)``: a form built at run time is compiled (and its
    calls checked) like any other; numbers, strings, keywords stay themselves."""
    if not isinstance(datum, (tuple, str)) or isinstance(datum, LispString) or datum == ():
        return datum
    if run is None:
        return c.eval_form(to_slist(datum, Loc(c.where)), run)
    run.enter("eval")   # an eval of a form that evals itself nests without end
    value = c.eval_form(to_slist(datum, Loc(c.where)), run)
    run.depth -= 1
    return value


FORMS: dict[str, FormHandler] = {
    "FUNCALL": form_funcall, "APPLY": form_funcall, "CALL": form_call, "EVAL": form_eval, "FORMAT": form_format,
    "INTERN": form_intern, "MAKE-SYMBOL": form_intern, QUASIQUOTE: form_quasiquote,
}
