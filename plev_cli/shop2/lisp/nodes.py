"""Building blocks of compiled forms, shared by the compiler (:mod:`plev_cli.shop2.lisp.compile`)
and its form handlers: constant and frame nodes, the ``block``/``return`` signal, calls of
function values, and Python errors of whitelisted functions said in Lisp terms."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Sequence
from typing import TypeGuard

from plev_cli.errors import Loc
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.lambdalist import Scope
from plev_cli.shop2.lisp.runtime import (
    Closure,
    Env,
    EvalError,
    Frame,
    FuncRef,
    HigherRef,
    Library,
    Node,
    Run,
    Value,
    check_value,
    guarded,
    shallow_work,
)
from plev_cli.shop2.reader import NIL, LispString, SList

PYTHON_ERRORS = (TypeError, ValueError, ZeroDivisionError, IndexError, ArithmeticError, KeyError)


class ReturnFrom(Exception):
    """``return``/``return-from``: leaves the innermost ``block`` of that name."""

    def __init__(self, block: str, result: Value):
        super().__init__(block)
        self.block, self.result = block, result


def constant(datum: Value) -> Node:
    """A node that always gives ``datum``."""
    return lambda env, frame, run: datum


def frame_ref(up: int, slot: int) -> Node:
    """A node reading a lexical variable ``up`` frames out."""
    if up == 0:
        return lambda env, frame, run: frame[slot]
    if up == 1:
        return lambda env, frame, run: frame[0][slot]

    def deeper(env: Env, frame: Frame, run: Run | None) -> Value:
        for _ in range(up):
            frame = frame[0]
        return frame[slot]
    return deeper


def frame_at(frame: Frame, up: int) -> Frame:
    """The frame ``up`` levels out of ``frame``."""
    for _ in range(up):
        frame = frame[0]
    return frame


def new_frame(parent: Frame, scope: Scope) -> Frame:
    """A run-time frame for ``scope`` (slot 0 is the parent frame)."""
    return [parent] + [None] * scope.size


def budget(run: Run | None, library: Library) -> Run:
    """The run's budget, or a fresh one when a loop starts outside any (at clause level)."""
    return run if run is not None else library.new_run()


def is_symbol(x: object) -> TypeGuard[str]:
    """A symbol of the source (a ``str`` that is not a string literal)."""
    return isinstance(x, str) and not isinstance(x, LispString)


def accepts(fn: Callable[..., object], count: int) -> bool:
    """Whether a Python function of the whitelist takes ``count`` positional arguments."""
    try:
        inspect.signature(fn).bind(*([None] * count))
    except TypeError:
        return False
    except ValueError:   # no signature to inspect: let the call decide
        return True
    return True


def error_text(name: str, values: Sequence[Value], error: Exception) -> str:
    """A Python error of a whitelisted function, said in Lisp terms."""
    if isinstance(error, TypeError) and "argument" in str(error) and not accepts_quietly(error):
        return f"({name} {' '.join(lisp.fmt(v) for v in values)}): wrong number of arguments ({len(values)})"
    return f"({name} {' '.join(lisp.fmt(v) for v in values)}): {error}"


def accepts_quietly(error: Exception) -> bool:
    """A TypeError raised by plev's own argument checks (``CAR: x is not a list``), not by Python."""
    return ":" in str(error).split(" ")[0]


def as_list(datum: Value, what: str) -> tuple[Value, ...]:
    """A Lisp list as a tuple (NIL is the empty list)."""
    if datum == () or datum == NIL:
        return ()
    if not isinstance(datum, tuple):
        raise EvalError(f"{what}: {lisp.fmt(datum)} is not a list")
    return datum


def to_slist(datum: Value, loc: Loc | None) -> object:
    """A run-time value as a form (lists become SLists, NIL the symbol NIL)."""
    if isinstance(datum, tuple):
        return SList([to_slist(e, loc) for e in datum], loc) if datum else NIL
    return datum


def apply_node(library: Library, function: Node, args: list[Node], name: str, spread: bool = False) -> Node:
    """Call the function value ``function`` gives (``spread``: the last argument is a list
    of further arguments, as for ``apply``)."""
    def call(env: Env, frame: Frame, run: Run | None) -> Value:
        target = function(env, frame, run)
        values = [a(env, frame, run) for a in args]
        if spread:
            values = values[:-1] + list(as_list(values[-1], name))
        if run is None:
            return guarded(lambda: apply_function(library, target, values, library.new_run()))
        return apply_function(library, target, values, run)
    return call


def apply_function(library: Library, function: Value, args: list[Value], run: Run) -> Value:
    """Call a function value: a file function, a whitelisted one, or a symbol naming either
    (only functions that the load-time check allows can be named)."""
    if isinstance(function, Closure):
        return function.invoke(args, run)
    if isinstance(function, str) and not isinstance(function, LispString):
        resolved = library.function_value(function)
        if resolved is None:
            raise EvalError(lisp.refusal(function))
        return apply_function(library, resolved, args, run)
    if isinstance(function, HigherRef):
        try:
            result = function.higher(lambda f, a: apply_function(library, f, a, run), *args)
        except PYTHON_ERRORS as e:
            raise EvalError(error_text(function.name, args, e)) from None
        run.charge(shallow_work(args, result), function.name.lower())
        return check_value(result, run, function.name.lower())
    if isinstance(function, FuncRef):
        try:
            result = function.fn(*args)
        except PYTHON_ERRORS as e:
            raise EvalError(error_text(function.name, args, e)) from None
        run.charge(shallow_work(args, result), function.name.lower())
        return check_value(result, run, function.name.lower())
    raise EvalError(f"{lisp.fmt(function)} is not a function")
