"""Your own robot, declared and checked: the templates ``plev init`` writes (a resource model and a
durations CSV with every operator of a domain) and what ``plev check`` finds (per operator: a duration?
resources? and every mismatch between the domain, the durations and the resource model)."""

from __future__ import annotations

import difflib
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from plev_cli.evaluator.durations.sources import DURATION_COLUMNS, load_csv
from plev_cli.evaluator.durations.table import WILDCARD, parse_arguments, parse_operator
from plev_cli.evaluator.files import read_csv_rows
from plev_cli.evaluator.parallel.resources import ResourceModel
from plev_cli.shop2.syntax import Domain

PLACEHOLDER_RESOURCES = ("base", "left_arm", "right_arm")  # the template's, for the user to replace


@dataclass(frozen=True, slots=True)
class Operator:
    """A primitive operator of the domain: its name (upper case) and how many arguments it takes."""

    name: str
    arity: int
    parameters: tuple[str, ...]  # as the domain names them, e.g. ?to


def operators(domain: Domain) -> tuple[Operator, ...]:
    """The domain's primitive operators, internal ones (``!!op``) left out, sorted by name."""
    found = []
    for op in domain.operators.values():
        name = str(op.name).upper()
        if name.startswith("!!"):
            continue
        params = tuple(str(p) for p in list(op.head)[1:])
        found.append(Operator(name, len(params), params))
    return tuple(sorted(found, key=lambda o: o.name))


# --------------------------------------------------------------------------- the templates


def resources_template(domain: Domain, source: str) -> str:
    """A resource model with every operator holding every resource, for the user to narrow down."""
    ops = {o.name: {"uses": "all", "comment": f"({' '.join((o.name,) + o.parameters)}): list the resources "
                    f"it holds while it runs, from 'resources'"} for o in operators(domain)}
    model = {"comment": f"The resource model of the robot that runs {domain.name} ({source}), written by plev "
             "init. List your robot's resources, then what each operator holds while it runs: two actions "
             "that hold a common resource never run side by side; 'all' = every resource (docs/plev.md).",
             "resources": list(PLACEHOLDER_RESOURCES), "default": "all", "operators": ops}
    return json.dumps(model, indent=2) + "\n"


def durations_template(domain: Domain, ground: Iterable[tuple[str, tuple[str, ...]]] = ()) -> str:
    """A durations CSV: a row per ground action of ``ground`` (a problem's plans), and a wildcard row
    (every argument ``*``) per operator none of them uses; the means left empty for the user."""
    lines = [",".join(DURATION_COLUMNS)]
    seen = sorted(set(ground))
    used = {op for op, _ in seen}
    lines += [f"{op},{' '.join(args)},,," for op, args in seen]
    lines += [f"{o.name},{' '.join(WILDCARD for _ in range(o.arity))},,," for o in operators(domain)
              if o.name not in used]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- the check


@dataclass(frozen=True, slots=True)
class OperatorCheck:
    operator: Operator
    durations: int  # rows with a mean for it (exact and wildcard)
    unfilled: int  # its rows whose mean is still empty
    resources: str | None  # what it holds, as text ("all", "base, torso", "by argument 2"); None: not declared

    @property
    def missing(self) -> tuple[str, ...]:
        return tuple(what for what, ok in (("duration", self.durations > 0), ("resources", self.resources is not None))
                     if not ok)


@dataclass(frozen=True, slots=True)
class RobotCheck:
    """What ``plev check`` found: per operator, and the mismatches (``file:line:col: …`` where there is one)."""

    domain: str
    operators: tuple[OperatorCheck, ...]
    mismatches: tuple[str, ...]
    unpriced: tuple[str, ...]  # ground actions of the problem's plans without a duration

    @property
    def ok(self) -> bool:
        return not self.mismatches and not self.unpriced and all(not c.missing for c in self.operators)


def check(domain: Domain, durations: Path | None, model: ResourceModel | None,
          ground: Sequence[tuple[str, tuple[str, ...]]] = ()) -> RobotCheck:
    """Check ``durations`` (a CSV) and ``model`` against ``domain``'s operators (and the ground actions of
    a problem's plans).  A malformed file is a DataError, as when evaluating with it."""
    ops = {o.name: o for o in operators(domain)}
    mismatches: list[str] = []
    filled: dict[str, int] = {}
    unfilled: dict[str, int] = {}
    keys: set[tuple[str, tuple[str, ...]]] = set()
    if durations is not None:
        complete = True
        for row in read_csv_rows(durations, DURATION_COLUMNS):
            cell = row.cells["operator"]
            op, args = parse_operator(cell), parse_arguments(row.cells["arguments"])
            if op not in ops:
                mismatches.append(f"{cell.loc}: {op} is not an operator of {domain.name}{_did_you_mean(op, ops)}")
                continue
            if len(args) != ops[op].arity:
                mismatches.append(f"{row.cells['arguments'].loc}: {op} takes {ops[op].arity} argument(s) in "
                                  f"{domain.name}, this row gives {len(args)}")
                continue
            if row.cells["mean"].value:
                filled[op] = filled.get(op, 0) + 1
                keys.add((op, args))
            else:
                unfilled[op] = unfilled.get(op, 0) + 1
                complete = False
        if complete:
            load_csv(durations)  # the numbers, checked as evaluate reads them
    if model is not None:
        for name, entry in model.operators.items():
            where = f"{entry.loc}: " if entry.loc is not None else ""
            if name not in ops and not name.startswith("!!"):
                mismatches.append(f"{where}{name} is not an operator of {domain.name}{_did_you_mean(name, ops)}")
            elif name in ops and entry.arg is not None and entry.arg > ops[name].arity:
                mismatches.append(f"{where}{name} selects its resources by argument {entry.arg}, but it takes "
                                  f"{ops[name].arity} argument(s)")
    checks = tuple(OperatorCheck(o, filled.get(o.name, 0), unfilled.get(o.name, 0), _holds(model, o.name))
                   for o in ops.values())
    unpriced = tuple(sorted({" ".join((op,) + args) for op, args in ground
                             if op in ops and (op, args) not in keys and (op, (WILDCARD,) * len(args)) not in keys}))
    return RobotCheck(domain.name, checks, tuple(mismatches), unpriced if durations is not None else ())


def _holds(model: ResourceModel | None, op: str) -> str | None:
    if model is None:
        return None
    entry = model.operators.get(op)
    if entry is None:
        return None if model.default == frozenset(model.resources) else "default: " + _names(model.default, model)
    if entry.arg is not None:
        return f"{_names(entry.uses, model) or 'nothing'} + by argument {entry.arg}"
    return _names(entry.uses, model)


def _names(held: frozenset[str], model: ResourceModel) -> str:
    if held == frozenset(model.resources):
        return "all"
    return ", ".join(r for r in model.resources if r in held)


def _did_you_mean(name: str, known: Iterable[str]) -> str:
    close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    return f" (did you mean {close[0]}?)" if close else ""

