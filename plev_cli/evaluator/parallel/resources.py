"""The robot's resource model (``durations/resources.json``): which resources (base, torso, arms, tray)
each operator holds while it runs.  Data, not code; every mistake in the file is a DataError at its
file:line:col."""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from plev_cli import paths
from plev_cli.errors import DataError, Loc
from plev_cli.shop2.inputs import InputRefused, read_input_text

Step = tuple[object, ...]  # a plan step as the planner returns it: (operator, argument, ...)


@dataclass(frozen=True, slots=True)
class OperatorResources:
    """Resources one operator holds: ``uses`` always, plus ``by_arg[value]`` of its argument ``arg``."""

    uses: frozenset[str]
    arg: int | None = None  # 1-based argument position whose value selects extra resources
    by_arg: Mapping[str, frozenset[str]] = field(default_factory=dict)
    loc: Loc | None = None


@dataclass(frozen=True, slots=True)
class ResourceModel:
    """The robot's resources and which operator holds which (data, not code)."""

    resources: tuple[str, ...]
    operators: Mapping[str, OperatorResources]
    default: frozenset[str]  # what an operator the model does not list holds
    bookkeeping: frozenset[str] = frozenset()  # predicates that are no dependency (upper case)
    internal_holds: frozenset[str] = frozenset()  # what an internal operator (!!op) holds
    source: str = "resources.json"

    def holds(self, step: Step) -> frozenset[str]:
        """The resources a plan step (``("!OP", arg, ...)``) holds while it runs."""
        op = str(step[0]).upper()
        entry = self.operators.get(op)
        if entry is None:
            return self.internal_holds if op.startswith("!!") else self.default
        if entry.arg is None:
            return entry.uses
        args = step[1:]
        if entry.arg > len(args):
            raise DataError(f"{op} selects resources by argument {entry.arg}, but the step {_show(step)} "
                            f"has {len(args)} argument(s)", entry.loc)
        value = str(args[entry.arg - 1]).upper()
        if value not in entry.by_arg:
            raise DataError(f"{op}: no resources listed for argument {entry.arg} = {value} "
                            f"(by_arg knows {', '.join(sorted(entry.by_arg)) or 'nothing'})", entry.loc)
        return entry.uses | entry.by_arg[value]


def unlisted(model: ResourceModel, operators: Iterable[str]) -> tuple[str, ...]:
    """The operators (of ``operators``) that hold every resource only because the model does not list
    them and its ``default`` is every resource: nothing runs beside them.  Internal operators (``!!op``)
    and operators the model lists, even as ``"all"``, are not among them.  Sorted, upper case."""
    if model.default != frozenset(model.resources):
        return ()
    return tuple(sorted({op.upper() for op in operators}
                        - set(model.operators) - {op.upper() for op in operators if op.startswith("!!")}))


def fallback_warning(model: ResourceModel, operators: Iterable[str]) -> str | None:
    """The one-line warning for :func:`unlisted` operators (None: there are none)."""
    missing = unlisted(model, operators)
    if not missing:
        return None
    shown = ", ".join(missing[:8]) + (f" and {len(missing) - 8} more" if len(missing) > 8 else "")
    return (f"plev: warning: {len(missing)} operator(s) not in the resource model {model.source} hold every "
            f"resource, so nothing runs beside them: {shown} (declare them there; plev init writes a template)")


def _show(step: Step) -> str:
    return "(" + " ".join(str(s) for s in step) + ")"


def load_resources(path: str | Path | None = None) -> ResourceModel:
    """Read and validate a resource model; every problem is a DataError at its file:line:col."""
    path = Path(path) if path is not None else paths.DEFAULT_RESOURCES
    name = str(path)
    try:
        text = read_input_text(path, universal_newlines=True)
    except FileNotFoundError:
        raise DataError("no such resource model file", Loc(name)) from None
    except InputRefused as e:
        raise DataError(f"cannot read the resource model: {e}", Loc(name)) from None
    except (OSError, UnicodeDecodeError) as e:
        raise DataError(f"cannot read the resource model: {e}", Loc(name)) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise DataError(f"not valid JSON: {e.msg}", Loc(name, e.lineno, e.colno)) from None
    return parse_resources(data, _Locator(name, text))


@dataclass(frozen=True, slots=True)
class _Locator:
    """Finds where a key appears in the JSON text, so errors can point at it."""

    name: str
    text: str

    def at(self, *keys: str) -> Loc:
        pos = 0
        for key in keys:
            found = self.text.find(json.dumps(key), pos)
            if found < 0:
                break
            pos = found
        line = self.text.count("\n", 0, pos) + 1
        col = pos - (self.text.rfind("\n", 0, pos) + 1) + 1
        return Loc(self.name, line, col)


_TOP_KEYS = {"resources", "operators", "default", "bookkeeping", "internal", "comment"}
_OP_KEYS = {"uses", "arg", "by_arg", "comment"}


def parse_resources(data: object, where: _Locator) -> ResourceModel:
    if not isinstance(data, dict):
        raise DataError("the resource model must be a JSON object", where.at())
    for key in data:
        if key not in _TOP_KEYS:
            raise DataError(f"unknown key {key!r}; expected one of {', '.join(sorted(_TOP_KEYS))}", where.at(key))
    for key in ("resources", "operators", "default"):
        if key not in data:
            raise DataError(f"missing key {key!r}", where.at())
    resources = data["resources"]
    if (not isinstance(resources, list) or not resources
            or not all(isinstance(r, str) and r for r in resources) or len(set(resources)) != len(resources)):
        raise DataError("'resources' must be a non-empty list of distinct names", where.at("resources"))
    names = tuple(resources)
    default = _resource_set(data["default"], names, where, ("default",))
    internal = _resource_set(data.get("internal", []), names, where, ("internal",))
    bookkeeping = data.get("bookkeeping", [])
    if not isinstance(bookkeeping, list) or not all(isinstance(p, str) and p for p in bookkeeping):
        raise DataError("'bookkeeping' must be a list of predicate names", where.at("bookkeeping"))
    ops = data["operators"]
    if not isinstance(ops, dict):
        raise DataError("'operators' must be an object: operator name → its resources", where.at("operators"))
    operators = {}
    for op, spec in ops.items():
        if not op.startswith("!"):
            raise DataError(f"operator {op!r} must start with '!'", where.at("operators", op))
        operators[op.upper()] = _operator(op, spec, names, where)
    return ResourceModel(names, MappingProxyType(operators), default,
                         frozenset(p.upper() for p in bookkeeping), internal, where.name)


def _operator(op: str, spec: object, names: tuple[str, ...], where: _Locator) -> OperatorResources:
    loc = where.at("operators", op)
    if not isinstance(spec, dict):
        raise DataError(f"{op}: expected an object with 'uses' (and optionally 'arg', 'by_arg')", loc)
    for key in spec:
        if key not in _OP_KEYS:
            raise DataError(f"{op}: unknown key {key!r}; expected one of {', '.join(sorted(_OP_KEYS))}",
                            where.at("operators", op, key))
    uses = _resource_set(spec.get("uses", []), names, where, ("operators", op, "uses"))
    arg = spec.get("arg")
    by_arg_spec = spec.get("by_arg")
    if (arg is None) != (by_arg_spec is None):
        raise DataError(f"{op}: 'arg' and 'by_arg' go together", loc)
    if arg is None:
        if not uses:
            raise DataError(f"{op}: holds no resource; list at least one in 'uses'", loc)
        return OperatorResources(uses, loc=loc)
    if not isinstance(arg, int) or isinstance(arg, bool) or arg < 1:
        raise DataError(f"{op}: 'arg' must be a 1-based argument position", where.at("operators", op, "arg"))
    if not isinstance(by_arg_spec, dict) or not by_arg_spec:
        raise DataError(f"{op}: 'by_arg' must map argument values to resources",
                        where.at("operators", op, "by_arg"))
    by_arg = {value.upper(): _resource_set(rs, names, where, ("operators", op, "by_arg", value))
              for value, rs in by_arg_spec.items()}
    return OperatorResources(uses, arg, MappingProxyType(by_arg), loc)


def _resource_set(value: object, names: tuple[str, ...], where: _Locator, keys: tuple[str, ...]) -> frozenset[str]:
    if value == "all":
        return frozenset(names)
    if not isinstance(value, list) or not all(isinstance(r, str) for r in value):
        raise DataError(f"'{keys[-1]}' must be \"all\" or a list of resource names", where.at(*keys))
    for r in value:
        if r not in names:
            raise DataError(f"unknown resource {r!r}; the model declares {', '.join(names)}", where.at(*keys))
    return frozenset(value)
