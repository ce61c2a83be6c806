"""Iteration, blocks and assignment to local variables in the safe Lisp evaluator, as handlers
of the compiler's ``FORMS`` table (:mod:`plev_cli.shop2.lisp.compiling`): ``dolist dotimes
block return return-from setq setf incf decf push pop`` (of a ``gethash`` place:
:mod:`plev_cli.shop2.lisp.places`).  Only local variables may be assigned: the
definitions of the file stay constants, so no evaluation can change what a later one sees."""

from __future__ import annotations

from collections.abc import Iterable

from plev_cli.errors import DomainError, Loc
from plev_cli.shop2.lisp import places
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.compiling import Compiler, FormHandler
from plev_cli.shop2.lisp.lambdalist import Scope
from plev_cli.shop2.lisp.nodes import ReturnFrom, budget, constant, frame_at, new_frame
from plev_cli.shop2.lisp.runtime import Env, EvalError, Frame, Node, Run, Value
from plev_cli.shop2.reader import NIL, LispString, SList


def loop_header(c: Compiler, form: SList, loc: Loc | None) -> tuple[str, object, object]:
    """``(var source [result])`` of dolist/dotimes."""
    c.arity(form, 1, None, loc)
    header = form[1]
    if not isinstance(header, SList) or not 2 <= len(header) <= 3 or not isinstance(header[0], str):
        raise DomainError(f"{form[0].lower()}: expected ({form[0].lower()} (var form [result]) body...)",
                          form.item_loc(1))
    return header[0], header[1], header[2] if len(header) == 3 else NIL


def form_dolist(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(dolist (var list [result]) body...)``: one step per element."""
    return counted_loop(c, form, scope, loc, over_list=True)


def form_dotimes(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(dotimes (var count [result]) body...)``: one step per iteration."""
    return counted_loop(c, form, scope, loc, over_list=False)


def counted_loop(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None, over_list: bool) -> Node:
    """dolist and dotimes: an implicit ``block nil`` around the iterations."""
    name, source_form, result_form = loop_header(c, form, loc)
    source = c.compile(source_form, scope, form.item_loc(1))
    inner = Scope(scope)
    slot = inner.add_variable(name)
    body = c.compile_body(list(form[2:]), inner, form.locs[2:], loc)
    result = c.compile(result_form, inner, form.item_loc(1))
    what = form[0].lower()
    where = f"{what} of {c.where}"

    def iterate(env: Env, frame: Frame, run: Run | None) -> Value:
        run = budget(run, c.library)
        items = source(env, frame, run)
        new = new_frame(frame, inner)
        if over_list:
            if not isinstance(items, tuple):
                raise EvalError(f"{what}: {lisp.fmt(items)} is not a list")
            sequence: Iterable[Value] = items
        else:
            if isinstance(items, bool) or not isinstance(items, int):
                raise EvalError(f"{what}: the count {lisp.fmt(items)} is not an integer")
            sequence = range(items)
        try:
            for item in sequence:
                run.step(where)
                new[slot] = item
                body(env, new, run)
        except ReturnFrom as leave:
            if leave.block != NIL:
                raise
            return leave.result
        new[slot] = () if over_list else max(items, 0)
        return result(env, new, run)
    return iterate


def block_node(name: str, body: Node) -> Node:
    """``body`` inside a block: ``return-from name`` leaves it."""
    def block(env: Env, frame: Frame, run: Run | None) -> Value:
        try:
            return body(env, frame, run)
        except ReturnFrom as leave:
            if leave.block != name:
                raise
            return leave.result
    return block


def form_block(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(block name body...)``."""
    c.arity(form, 1, None, loc)
    if not isinstance(form[1], str) or isinstance(form[1], LispString):
        raise DomainError("block: the name must be a symbol", form.item_loc(1))
    return block_node(form[1], c.compile_body(list(form[2:]), scope, form.locs[2:], loc))


def form_return(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(return [value])`` leaves ``block nil``; ``(return-from name [value])``."""
    if form[0] == "RETURN":
        c.arity(form, 0, 1, loc)
        name, value_forms = NIL, form[1:]
    else:
        c.arity(form, 1, 2, loc)
        name, value_forms = form[1], form[2:]
    result = c.compile(value_forms[0], scope, loc) if value_forms else constant(())

    def leave(env: Env, frame: Frame, run: Run | None) -> Value:
        raise ReturnFrom(name, result(env, frame, run))
    return leave


# -- assignment -----------------------------------------------------------------------

def local_place(place: object, scope: Scope | None, loc: Loc | None, what: str) -> tuple[int, int]:
    """(frames up, slot) of a local variable that may be assigned."""
    if not isinstance(place, str) or isinstance(place, LispString):
        raise DomainError(f"{what}: only a local variable can be assigned here (plev's places are local variables "
                          "and gethash: its lists are values, never changed in place)", loc)
    found = scope.find(place) if scope is not None else None
    if found is None:
        raise DomainError(f"{what}: {place} is not a local variable; the domain file's definitions are "
                          f"constants and clause variables are bound by the planner", loc)
    return found


def form_setq(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(setq var value ...)`` / ``(setf var value ...)`` on local variables."""
    hashed = places.assignment(c, form, scope, loc, local_place)
    if hashed is not None:
        return hashed
    if len(form) % 2 == 0:
        raise DomainError(f"{form[0].lower()} takes pairs of variable and value", loc)
    pairs = []
    for i in range(1, len(form), 2):
        place = local_place(form[i], scope, form.item_loc(i), form[0].lower())
        pairs.append((place, c.compile(form[i + 1], scope, form.item_loc(i + 1))))

    def assign(env: Env, frame: Frame, run: Run | None) -> Value:
        result: object = ()
        for (up, slot), value_node in pairs:
            result = value_node(env, frame, run)
            frame_at(frame, up)[slot] = result
        return result
    return assign


def form_incf(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(incf var [delta])`` / ``(decf var [delta])``."""
    hashed = places.assignment(c, form, scope, loc, local_place)
    if hashed is not None:
        return hashed
    c.arity(form, 1, 2, loc)
    up, slot = local_place(form[1], scope, form.item_loc(1), form[0].lower())
    delta = c.compile(form[2], scope, form.item_loc(2)) if len(form) == 3 else constant(1)
    combine = lisp.FUNCTIONS["+"] if form[0] == "INCF" else lisp.FUNCTIONS["-"]
    what = form[0]

    def change(env: Env, frame: Frame, run: Run | None) -> Value:
        target = frame_at(frame, up)
        amount = delta(env, frame, run)
        try:
            target[slot] = combine(target[slot], amount)
        except (TypeError, ValueError, ArithmeticError) as e:
            raise EvalError(f"({what} {form[1]}): {e}") from None
        return target[slot]
    return change


def form_push(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(push item var)``."""
    hashed = places.assignment(c, form, scope, loc, local_place)
    if hashed is not None:
        return hashed
    c.arity(form, 2, 2, loc)
    item = c.compile(form[1], scope, form.item_loc(1))
    up, slot = local_place(form[2], scope, form.item_loc(2), "push")

    def push(env: Env, frame: Frame, run: Run | None) -> Value:
        value = item(env, frame, run)
        target = frame_at(frame, up)
        old = target[slot]
        if old != () and not isinstance(old, tuple):
            raise EvalError(f"push: {lisp.fmt(old)} is not a list")
        target[slot] = (value,) + old
        return target[slot]
    return push


def form_pop(c: Compiler, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
    """``(pop var)``: the list's first element; the variable keeps the rest (CLHS: ``(prog1 (car
    var) (setq var (cdr var)))``, so NIL stays NIL and gives NIL)."""
    c.arity(form, 1, 1, loc)
    up, slot = local_place(form[1], scope, form.item_loc(1), "pop")
    first, rest = lisp.FUNCTIONS["CAR"], lisp.FUNCTIONS["CDR"]

    def pop(env: Env, frame: Frame, run: Run | None) -> Value:
        target = frame_at(frame, up)
        old = target[slot]
        try:
            head, target[slot] = first(old), rest(old)
        except TypeError as e:
            raise EvalError(f"pop: {e}") from None
        return head
    return pop


FORMS: dict[str, FormHandler] = {
    "DOLIST": form_dolist, "DOTIMES": form_dotimes, "BLOCK": form_block, "RETURN": form_return,
    "RETURN-FROM": form_return, "SETQ": form_setq, "SETF": form_setq, "INCF": form_incf, "DECF": form_incf,
    "PUSH": form_push, "POP": form_pop,
}
