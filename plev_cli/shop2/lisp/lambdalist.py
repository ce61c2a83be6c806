"""Lambda lists of the safe Lisp evaluator: required parameters, ``&optional`` with defaults
and supplied-p variables, ``&rest``/``&body``, ``&key`` (with ``(:keyword var)`` names and
``&allow-other-keys``) and ``&aux``; a required parameter may itself be a list, a nested
pattern, as ``destructuring-bind`` takes it.

:func:`compile_lambda_list` allocates the parameters' slots in a :class:`Scope` (one frame)
and returns the binder ``bind(env, frame, args, run)`` that fills them from a Python list of
argument values, evaluating defaults in order so a default may use earlier parameters.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeAlias, TypeGuard

from plev_cli.errors import DomainError, Loc
from plev_cli.records import Record
from plev_cli.shop2.lisp.runtime import Env, EvalError, Frame, Node, Run, Value
from plev_cli.shop2.reader import NIL, SList

Binder: TypeAlias = Callable[[Env, Frame, list[Value], Run], None]
CompileForm: TypeAlias = Callable[[object, "Scope", "Loc | None"], Node]
LAMBDA_KEYWORDS = ("&OPTIONAL", "&REST", "&BODY", "&KEY", "&AUX", "&ALLOW-OTHER-KEYS")


class Scope(Record):
    """The compile-time view of one lexical frame: variable and local-function names mapped to
    their slot in the frame (slot 0 holds the parent frame), and the enclosing scope."""

    __slots__ = ("parent", "variables", "functions", "size")
    parent: Scope | None
    variables: dict[str, int]
    functions: dict[str, int]
    size: int

    def __init__(self, parent: Scope | None = None, variables: dict[str, int] | None = None,
                 functions: dict[str, int] | None = None, size: int = 0) -> None:
        self.parent = parent
        self.variables = dict() if variables is None else variables
        self.functions = dict() if functions is None else functions
        self.size = size

    def add_variable(self, name: str) -> int:
        """A new slot for a variable (a later binding of the same name shadows the earlier)."""
        self.size += 1
        self.variables[name] = self.size
        return self.size

    def add_function(self, name: str) -> int:
        """A new slot for an ``flet``/``labels`` function."""
        self.size += 1
        self.functions[name] = self.size
        return self.size

    def find(self, name: str, functions: bool = False) -> tuple[int, int] | None:
        """(frames up, slot) of the innermost binding of ``name``, or None."""
        scope: Scope | None = self
        up = 0
        while scope is not None:
            table = scope.functions if functions else scope.variables
            if name in table:
                return up, table[name]
            scope, up = scope.parent, up + 1
        return None


class _Optional(Record):
    __slots__ = ("slot", "default", "supplied")
    slot: int
    default: Node | None
    supplied: int | None

    def __init__(self, slot: int, default: Node | None, supplied: int | None) -> None:
        self.slot = slot
        self.default = default
        self.supplied = supplied


class _Key(Record):
    __slots__ = ("keyword", "slot", "default", "supplied")
    keyword: str
    slot: int
    default: Node | None
    supplied: int | None

    def __init__(self, keyword: str, slot: int, default: Node | None, supplied: int | None) -> None:
        self.keyword = keyword
        self.slot = slot
        self.default = default
        self.supplied = supplied


class _Spec(Record):
    """What a lambda list declares, in order."""

    __slots__ = ("required", "optional", "rest", "takes_keys", "keys", "other_keys", "aux")
    required: list[int | Binder]     # slot numbers or nested binders
    optional: list[_Optional]
    rest: int | None
    takes_keys: bool           # &key was given (perhaps with no keys after it)
    keys: list[_Key]
    other_keys: bool
    aux: list[tuple[int, Node | None]]

    def __init__(self, required: list[int | Binder] | None = None, optional: list[_Optional] | None = None,
                 rest: int | None = None, takes_keys: bool = False, keys: list[_Key] | None = None,
                 other_keys: bool = False, aux: list[tuple[int, Node | None]] | None = None) -> None:
        self.required = list() if required is None else required
        self.optional = list() if optional is None else optional
        self.rest = rest
        self.takes_keys = takes_keys
        self.keys = list() if keys is None else keys
        self.other_keys = other_keys
        self.aux = list() if aux is None else aux


def compile_lambda_list(params: object, scope: Scope, compile_form: CompileForm, loc: Loc | None, what: str,
                        patterns: bool = False) -> tuple[Binder, int]:
    """The binder of a lambda list and its number of required arguments."""
    if params == NIL:
        params = SList([], loc)
    if not isinstance(params, SList):
        raise DomainError(f"{what}: the parameter list must be a list", loc)
    spec = _parse(params, scope, compile_form, loc, what, patterns)
    if params.tail is not None:   # (a b . rest) means (a b &rest rest)
        if not _is_symbol(params.tail):
            raise DomainError(f"{what}: a dotted parameter list must end in a symbol", loc)
        spec.rest = scope.add_variable(params.tail)
    return _binder(spec, what), len(spec.required)


def _is_symbol(x: object) -> TypeGuard[str]:
    return isinstance(x, str) and type(x) is str and x not in ("T", NIL) and not x.startswith(":") \
        and x not in LAMBDA_KEYWORDS


def _parse(params: SList, scope: Scope, compile_form: CompileForm, loc: Loc | None, what: str,
           patterns: bool) -> _Spec:
    spec = _Spec()
    mode = "&REQUIRED"
    for i, item in enumerate(params):
        item_loc = params.item_loc(i)
        if item in LAMBDA_KEYWORDS:
            mode = _next_mode(spec, mode, item, what, item_loc)
            continue
        if mode == "&REQUIRED":
            spec.required.append(_required(item, scope, compile_form, item_loc, what, patterns))
        elif mode == "&OPTIONAL":
            var, default, supplied = _with_default(item, scope, compile_form, item_loc, what)
            spec.optional.append(_Optional(var, default, supplied))
        elif mode == "&REST":
            if spec.rest is not None or not _is_symbol(item):
                raise DomainError(f"{what}: &rest takes exactly one variable", item_loc)
            spec.rest = scope.add_variable(item)
        elif mode == "&KEY":
            spec.keys.append(_key(item, scope, compile_form, item_loc, what))
        elif mode == "&AUX":
            var, default, _ = _with_default(item, scope, compile_form, item_loc, what, supplied_ok=False)
            spec.aux.append((var, default))
        else:
            raise DomainError(f"{what}: nothing may follow &allow-other-keys but &aux", item_loc)
    return spec


def _next_mode(spec: _Spec, mode: str, keyword: str, what: str, loc: Loc | None) -> str:
    order = ["&REQUIRED", "&OPTIONAL", "&REST", "&KEY", "&ALLOW-OTHER-KEYS", "&AUX"]
    new = "&REST" if keyword == "&BODY" else keyword
    if order.index(new) <= order.index(mode):
        raise DomainError(f"{what}: {keyword.lower()} is out of place in the parameter list", loc)
    if new == "&KEY":
        spec.takes_keys = True
    if new == "&ALLOW-OTHER-KEYS":
        if not spec.takes_keys:
            raise DomainError(f"{what}: &allow-other-keys needs &key before it", loc)
        spec.other_keys = True
    return new


def _required(item: object, scope: Scope, compile_form: CompileForm, loc: Loc | None, what: str,
              patterns: bool) -> int | Binder:
    if isinstance(item, SList) and patterns:
        binder, _ = compile_lambda_list(item, scope, compile_form, loc, what, patterns=True)
        return binder
    if not _is_symbol(item):
        raise DomainError(f"{what}: a parameter must be a symbol, got {item!r}", loc)
    return scope.add_variable(item)


def _with_default(item: object, scope: Scope, compile_form: CompileForm, loc: Loc | None, what: str,
                  supplied_ok: bool = True) -> tuple[int, Node | None, int | None]:
    """``var`` or ``(var [default [supplied-p]])``: the default is compiled in the scope so
    far, so it sees the parameters before it (and not itself)."""
    if _is_symbol(item):
        return scope.add_variable(item), None, None
    if not isinstance(item, SList) or not item or not _is_symbol(item[0]) or len(item) > (3 if supplied_ok else 2):
        raise DomainError(f"{what}: expected var or (var default{' supplied-p' if supplied_ok else ''}), got "
                          f"{item!r}", loc)
    default = compile_form(item[1], scope, item.item_loc(1)) if len(item) > 1 else None
    slot = scope.add_variable(item[0])
    supplied = scope.add_variable(item[2]) if len(item) == 3 else None
    return slot, default, supplied


def _key(item: object, scope: Scope, compile_form: CompileForm, loc: Loc | None, what: str) -> _Key:
    if isinstance(item, SList) and item and isinstance(item[0], SList):
        names = item[0]
        if len(names) != 2 or not isinstance(names[0], str) or not _is_symbol(names[1]):
            raise DomainError(f"{what}: expected ((:keyword var) default), got {item!r}", loc)
        keyword = names[0] if names[0].startswith(":") else ":" + names[0]
        renamed = SList([names[1]] + list(item[1:]), item.loc, [item.loc] + item.locs[1:])
        slot, default, supplied = _with_default(renamed, scope, compile_form, loc, what)
        return _Key(keyword, slot, default, supplied)
    slot, default, supplied = _with_default(item, scope, compile_form, loc, what)
    name = str(item[0] if isinstance(item, SList) else item)   # _with_default has checked the shape
    return _Key(":" + name, slot, default, supplied)


def _binder(spec: _Spec, what: str) -> Binder:
    n_required = len(spec.required)
    n_positional = n_required + len(spec.optional)
    takes_more = spec.rest is not None or spec.takes_keys

    def bind(env: Env, frame: Frame, args: list[Value], run: Run) -> None:
        if len(args) < n_required or (len(args) > n_positional and not takes_more):
            expected = f"{n_required}" if n_positional == n_required and not takes_more else \
                f"at least {n_required}" if takes_more else f"{n_required} to {n_positional}"
            raise EvalError(f"{what} takes {expected} argument(s), got {len(args)}")
        for target, value in zip(spec.required, args):
            if isinstance(target, int):
                frame[target] = value
            else:
                target(env, frame, _as_list(value, what), run)
        for k, opt in enumerate(spec.optional):
            given = n_required + k < len(args)
            frame[opt.slot] = args[n_required + k] if given else _default(opt.default, env, frame, run)
            if opt.supplied is not None:
                frame[opt.supplied] = "T" if given else ()
        rest = args[n_positional:]
        if spec.rest is not None:
            frame[spec.rest] = tuple(rest)
        if spec.takes_keys:
            _bind_keys(spec, rest, env, frame, run, what)
        for slot, default in spec.aux:
            frame[slot] = _default(default, env, frame, run)
    return bind


def _default(default: Node | None, env: Env, frame: Frame, run: Run) -> Value:
    return () if default is None else default(env, frame, run)


def _as_list(value: Value, what: str) -> list[Value]:
    if value == () or value == NIL:
        return []
    if not isinstance(value, tuple):
        raise EvalError(f"{what}: cannot destructure {value!r}: it is not a list")
    return list(value)


def _bind_keys(spec: _Spec, rest: list[Value], env: Env, frame: Frame, run: Run, what: str) -> None:
    if len(rest) % 2:
        raise EvalError(f"{what}: odd number of keyword arguments")
    given: dict[str, object] = {}
    for name, value in zip(rest[::2], rest[1::2]):
        if not isinstance(name, str) or not name.startswith(":"):
            raise EvalError(f"{what}: {name!r} is not a keyword")
        given.setdefault(name, value)
    known = {k.keyword for k in spec.keys}
    unknown = [k for k in given if k not in known]
    if unknown and not spec.other_keys and given.get(":ALLOW-OTHER-KEYS", ()) == ():
        raise EvalError(f"{what}: unknown keyword argument {unknown[0]}")
    for key in spec.keys:
        present = key.keyword in given
        frame[key.slot] = given[key.keyword] if present else _default(key.default, env, frame, run)
        if key.supplied is not None:
            frame[key.supplied] = "T" if present else ()
