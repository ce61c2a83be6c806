"""The safe Lisp evaluator: Lisp forms compiled into closures ``node(env, frame, run)``.

Every function a form calls is resolved when the domain file is loaded: a function of the
whitelist (:mod:`plev_cli.shop2.lisp.whitelist`), a registered Python extension, a ``defun`` of the file
or a local ``flet``/``labels``/``lambda`` function.  A call of anything else is refused when it is
reached, as SHOP3 runs a call only then (:mod:`plev_cli.shop2.lisp.refusals`).  A special form is compiled by its handler in :data:`FORMS` (symbol name →
handler, looked up once, when the form is compiled), the handlers grouped by concern in
:mod:`~plev_cli.shop2.lisp.forms`, :mod:`~plev_cli.shop2.lisp.iteration`,
:mod:`~plev_cli.shop2.lisp.calls` and :mod:`~plev_cli.shop2.lisp.loop`; lambda lists are in
:mod:`plev_cli.shop2.lisp.lambdalist`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from types import MappingProxyType

from plev_cli.errors import DomainError, Loc, PlevError
from plev_cli.shop2.clause import Ctx, cterm, value
from plev_cli.shop2.lisp import calls, forms, iteration, loop, mvalues
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.compiling import FormHandler
from plev_cli.shop2.lisp.lambdalist import Scope
from plev_cli.shop2.lisp.nodes import (
    PYTHON_ERRORS,
    accepts,
    apply_function,
    apply_node,
    constant,
    error_text,
    frame_at,
    frame_ref,
    is_symbol,
)
from plev_cli.shop2.lisp.refusals import refused
from plev_cli.shop2.lisp.runtime import (
    WORK_PER_STEP,
    Env,
    EvalError,
    Frame,
    Library,
    Node,
    Run,
    Value,
    check_value,
    guarded,
    root_frame,
    shallow_work,
)
from plev_cli.shop2.reader import NIL, LispString, SList
from plev_cli.shop2.syntax import is_var
from plev_cli.shop2.terms import Compound, Slot, instantiate, resolve, resolve_value

__all__ = ["FORMS", "PYTHON_ERRORS", "LispCompiler", "error_text"]

FORMS: Mapping[str, FormHandler] = MappingProxyType({**forms.FORMS, **iteration.FORMS, **calls.FORMS, **loop.FORMS,
                                                    **mvalues.FORMS})
"""The special forms: symbol name → the handler that compiles the form."""

ClauseFunction = Callable[[Env], Value]
"""A clause expression as the prover calls it: ``f(env)``."""


class LispCompiler:
    """Compiles the forms of one clause (``ctx``: its ``?variables`` are the clause's) or of one
    function of the file (``ctx`` None: ``?x`` is an ordinary symbol there)."""

    def __init__(self, library: Library, ctx: Ctx | None, where: str):
        self.library = library
        self.ctx = ctx
        self.where = where

    # -- entry points -------------------------------------------------------------------
    def top(self, form: object, loc: Loc | None) -> ClauseFunction:
        """A clause expression as the closure ``f(env)`` the prover calls.  The commonest shapes
        (a variable, a whitelisted call of variables and constants) get a closure of their own:
        domains that use no more than that run as fast as before the evaluator."""
        node = self.compile(form, None, loc)
        fast = self.fast_top(form)
        root = root_frame()
        return fast if fast is not None else (lambda env: node(env, root, None))

    def fast_top(self, form: object) -> ClauseFunction | None:
        """A direct ``f(env)`` for ``?v`` and ``(f a b ...)`` with ``f`` whitelisted and each
        argument a clause variable or a number; None otherwise (``compile`` has checked it)."""
        ctx = self.ctx
        if ctx is None:
            return None
        if is_var(form):
            index, name = ctx.slot(str(form)).i, form

            def variable(env: Env) -> Value:
                bound = resolve_value(env[index])
                if bound is None:
                    raise EvalError(f"variable {name} is unbound")
                return bound
            return variable
        if not (isinstance(form, SList) and form and form.tail is None and isinstance(form[0], str)):
            return None
        fn = self.library.extensions.get(form[0]) or lisp.FUNCTIONS.get(form[0])
        if fn is None or form[0] in self.library.function_names or \
                not all(is_var(a) or lisp.is_number(a) for a in form[1:]):
            return None
        return _fast_call(form[0], fn, [ctx.slot(a).i if is_var(a) else None for a in form[1:]], list(form[1:]))

    def compile(self, form: object, scope: Scope | None, loc: Loc | None) -> Node:
        """One form as a node."""
        if isinstance(form, SList):
            return self.compile_list(form, scope, form.loc or loc)
        if isinstance(form, str) and not isinstance(form, LispString):
            return self.compile_symbol(form, scope, loc)
        return constant(form)

    def compile_body(self, forms: Sequence[object], scope: Scope | None, locs: Sequence[Loc | None],
                     loc: Loc | None) -> Node:
        """An implicit ``progn``."""
        nodes = [self.compile(f, scope, locs[i] if i < len(locs) else loc) for i, f in enumerate(forms)]
        if not nodes:
            return constant(())
        if len(nodes) == 1:
            return nodes[0]

        def progn(env: Env, frame: Frame, run: Run | None) -> Value:
            result: Value = ()
            for node in nodes:
                result = node(env, frame, run)
            return result
        return progn

    # -- atoms --------------------------------------------------------------------------
    def compile_symbol(self, name: str, scope: Scope | None, loc: Loc | None) -> Node:
        """A symbol's value: constant, lexical, clause variable or global."""
        if name == NIL:
            return constant(())
        if name == "T" or name.startswith(":"):
            return constant(name)
        found = scope.find(name) if scope is not None else None
        if found is not None:
            return frame_ref(*found)
        if is_var(name) and self.ctx is not None:
            return self.clause_variable(self.ctx, name)
        if name in self.library.global_names:
            return self.global_ref(name)
        message = f"symbol {name} has no value here (quote it: '{name.lower()})"
        if self.library.warnings is None:
            raise DomainError(message, loc)
        self.library.warnings.append(f"{loc}: warning: {message}; SHOP3 loads this and fails when it is evaluated")

        def unbound(env: Env, frame: Frame, run: Run | None) -> Value:
            raise EvalError(message)
        return unbound

    @staticmethod
    def clause_variable(ctx: Ctx, name: str) -> Node:
        """A ``?variable`` of the clause: its value, which must be bound by now."""
        index = ctx.slot(name).i

        def variable(env: Env, frame: Frame, run: Run | None) -> Value:
            bound = resolve_value(env[index])
            if bound is None:
                raise EvalError(f"variable {name} is unbound")
            return bound
        return variable

    def global_ref(self, name: str) -> Node:
        """A ``defparameter``/``defvar``/``defconstant`` of the file."""
        values = self.library.globals

        def global_value(env: Env, frame: Frame, run: Run | None) -> Value:
            if name not in values:
                raise EvalError(f"variable {name} is used before its definition has been evaluated")
            return values[name]
        return global_value

    def quoted(self, datum: object) -> Node:
        """``'x``: the datum; in a clause, ``'?v`` gives the variable's value (SHOP3 substitutes)."""
        if self.ctx is None:
            return constant(value(datum))
        term = cterm(datum, self.ctx)
        if isinstance(term, (Slot, Compound)):
            return lambda env, frame, run: resolve(instantiate(term, env))
        return constant(term)

    # -- calls --------------------------------------------------------------------------
    def compile_list(self, form: SList, scope: Scope | None, loc: Loc | None) -> Node:
        """A list form: empty, special form, or a call."""
        if not form:
            return constant(())
        head = form[0]
        special = FORMS.get(head) if isinstance(head, str) else None
        if special is not None:
            return special(self, form, scope, loc)
        if is_var(head) and self.ctx is not None and (scope is None or scope.find(head, functions=True) is None):
            return calls.substituted_call(self, self.ctx, form, loc)
        if is_symbol(head) and not self.known_function(str(head), scope):   # refused if reached; its
            return refused(self.library, str(head), loc)                    # arguments may be a macro's
        args = self.arguments(form, 1, scope, loc)
        if isinstance(head, SList) and head and head[0] == "LAMBDA":
            return apply_node(self.library, forms.lambda_node(self, head, scope, loc), args, "LAMBDA")
        if not is_symbol(head):
            raise DomainError(f"cannot call {lisp.fmt(value(head))} as a function", loc)
        return self.call_named(head, args, scope, loc)

    def arguments(self, form: SList, start: int, scope: Scope | None, loc: Loc | None) -> list[Node]:
        """The nodes of ``form[start:]``."""
        return [self.compile(a, scope, form.item_loc(start + i)) for i, a in enumerate(form[start:])]

    def arity(self, form: SList, least: int, most: int | None, loc: Loc | None) -> None:
        """A positioned error unless the form has between ``least`` and ``most`` arguments."""
        n = len(form) - 1
        if n < least or (most is not None and n > most):
            wanted = f"{least}" if least == most else f"at least {least}" if most is None else f"{least} to {most}"
            raise DomainError(f"{str(form[0]).lower()} takes {wanted} argument(s), got {n}", loc)

    def known_function(self, name: str, scope: Scope | None) -> bool:
        """Whether a call may name ``name``: local, of the file, an extension, whitelisted, printing."""
        return (scope is not None and scope.find(name, functions=True) is not None) or \
            name in self.library.function_names or self.library.function_value(name) is not None

    def call_named(self, name: str, args: list[Node], scope: Scope | None, loc: Loc | None) -> Node:
        """A call of a named function, resolved now (load time)."""
        local = scope.find(name, functions=True) if scope is not None else None
        if local is not None:
            up, slot = local
            return apply_node(self.library, lambda env, frame, run: frame_at(frame, up)[slot], args, name)
        if name in self.library.function_names:
            return self.defun_call(name, args)
        plain = self.library.extensions.get(name) or lisp.FUNCTIONS.get(name)
        higher = lisp.HIGHER_ORDER.get(name)   # (member x l) is plain; with keyword arguments, higher-order
        if plain is not None and (higher is None or accepts(plain, len(args))):
            if not accepts(plain, len(args)):
                raise DomainError(f"function {name} does not take {len(args)} argument(s)", loc)
            return _plain_call(name, plain, args)
        if higher is not None:
            return self.higher_call(name, higher, args)
        printer = self.library.printer(name)
        if printer is not None:
            return _plain_call(name, printer, args)
        return refused(self.library, name, loc)

    def defun_call(self, name: str, args: list[Node]) -> Node:
        """A function of the file, looked up when called (it may be defined later in the file)."""
        functions, library = self.library.functions, self.library

        def call(env: Env, frame: Frame, run: Run | None) -> Value:
            values = [a(env, frame, run) for a in args]
            function = functions[name]
            if run is None:
                return guarded(lambda: function.invoke(values, library.new_run()))
            return function.invoke(values, run)
        return call

    def higher_call(self, name: str, fn: Callable[..., Value], args: list[Node]) -> Node:
        """A whitelisted function that calls function arguments (mapcar, sort, reduce, ...)."""
        library = self.library

        def call(env: Env, frame: Frame, run: Run | None) -> Value:
            values = [a(env, frame, run) for a in args]
            budget = run if run is not None else library.new_run()

            def apply(function: Value, call_args: list[Value]) -> Value:
                return apply_function(library, function, call_args, budget)
            try:
                result = guarded(lambda: fn(apply, *values)) if run is None else fn(apply, *values)
            except PYTHON_ERRORS as e:
                raise EvalError(f"({name} {' '.join(lisp.fmt(v) for v in values)}): {e}") from None
            budget.charge(shallow_work(values, result), name.lower())
            return check_value(result, budget, name.lower())
        return call

    def eval_form(self, form: object, run: Run | None) -> Value:
        """Compile a form built at run time (its calls checked like any other) and evaluate it."""
        try:
            node = LispCompiler(self.library, None, self.where).compile(form, None, getattr(form, "loc", None)
                                                                        or Loc(self.where))
        except PlevError as e:
            raise EvalError(f"evaluating {lisp.fmt(value(form))}: {e.message}") from None
        return node([], root_frame(), run)


def _plain_call(name: str, fn: Callable[..., Value], args: list[Node]) -> Node:
    """A whitelisted or extension function: Python errors become evaluation errors."""
    where = name.lower()

    def call(env: Env, frame: Frame, run: Run | None) -> Value:
        values = [a(env, frame, run) for a in args]
        try:
            result = fn(*values)
        except PYTHON_ERRORS as e:
            raise EvalError(error_text(name, values, e)) from None
        if isinstance(result, (tuple, str)):
            if run is not None:
                run.charge(shallow_work(values, result), where)
            return check_value(result, run, where)
        if run is not None:   # inline: most calls take numbers and symbols (a symbol is a str, 1 step per 100)
            work = 0
            for v in values:
                if isinstance(v, (tuple, str)):
                    work += len(v)
            if work >= WORK_PER_STEP:
                run.charge(work, where)
        return result
    return call


def _fast_call(name: str, fn: Callable[..., Value], slots: list[int | None], constants: list[object]) \
        -> ClauseFunction:
    """``(f a b ...)`` at clause level, each argument a clause variable (its slot) or a constant."""
    where = name.lower()

    def call(env: Env) -> Value:
        values = []
        for slot, const in zip(slots, constants):
            if slot is None:
                values.append(const)
            else:
                bound = resolve_value(env[slot])
                if bound is None:
                    raise EvalError(f"variable {const} is unbound")
                values.append(bound)
        try:
            result = fn(*values)
        except PYTHON_ERRORS as e:
            raise EvalError(error_text(name, values, e)) from None
        return check_value(result, None, where) if isinstance(result, (tuple, str)) else result
    return call
