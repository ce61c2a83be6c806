"""Your own robot (``plev init``, ``plev check``): templates to declare it, and a check of what you
declared against your domain.  Domains and problems are shipped names or paths, as everywhere."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from plev_cli import paths
from plev_cli.analysis.robot import (
    OperatorCheck,
    RobotCheck,
    durations_template,
    operators,
    resources_template,
)
from plev_cli.analysis.robot import check as check_declared
from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.files import write_atomically
from plev_cli.evaluator.parallel.resources import load_resources
from plev_cli.shop2.loader import compile_program, load_domain, load_many
from plev_cli.shop2.search import SearchOptions
from plev_cli.shop2.search import find_plans as _search
from plev_cli.shop2.syntax import Domain

__all__ = ["Initialised", "OperatorCheck", "RobotCheck", "check_robot", "init_robot"]

PLAN_LIMIT = 1_000  # plans of --problem whose ground actions the templates and the check list


@dataclass(frozen=True, slots=True)
class Initialised:
    """What ``plev init`` wrote: the two templates, and the domain's operators they list."""

    domain: Path
    resources: Path
    durations: Path
    operators: int
    actions: int  # ground actions of the problem's plans in the durations template (0 without a problem)


def _domain(domain: str) -> tuple[Path, Domain]:
    path = paths.resolve_domain(domain)
    return path, load_domain(path)[0]


def _ground(domain: Path, problem: str | None) -> list[tuple[str, tuple[str, ...]]]:
    """The primitive actions of ``problem``'s plans (up to PLAN_LIMIT plans), internal ones left out."""
    if problem is None:
        return []
    loaded, problems, _, _ = load_many(domain, paths.resolve_problem(problem))
    from_problem: set[tuple[str, tuple[str, ...]]] = set()
    compiled = compile_program(loaded)
    for one in problems:
        for plan in _search(compiled, one, SearchOptions(which="all", plan_limit=PLAN_LIMIT)):
            for step in plan.steps:
                op = str(step[0]).upper()
                if not op.startswith("!!"):
                    from_problem.add((op, tuple(str(a).upper() for a in step[1:])))
    return sorted(from_problem)


def init_robot(domain: str, problem: str | None = None, *, resources: str = "resources.json",
         durations: str = "durations.csv", force: bool = False) -> Initialised:
    """Write a resource-model template (``resources``) and a durations CSV template (``durations``) for
    ``domain``'s operators (with ``problem``: a row per ground action of its plans).  An existing file
    is kept unless ``force``."""
    path, loaded = _domain(domain)
    ground = _ground(path, problem)
    targets = (Path(resources), Path(durations))
    for target in targets:
        if target.exists() and not force:
            raise DataError(f"{target} exists; pass --force to overwrite it", Loc("--force", 1, 1))
    _write(targets[0], resources_template(loaded, path.name))
    _write(targets[1], durations_template(loaded, ground))
    return Initialised(path, targets[0], targets[1], len(operators(loaded)), len(ground))


def _write(target: Path, text: str) -> None:
    def fill(stream: IO[Any]) -> None:
        stream.write(text)
    write_atomically(target, fill)


def check_robot(domain: str, problem: str | None = None, *, durations: str | None = None,
          resources: str | None = None) -> RobotCheck:
    """Check a durations CSV and a resource model (paths; None: not checked) against ``domain``'s
    operators and, with ``problem``, the ground actions of its plans (``plev check``)."""
    path, loaded = _domain(domain)
    model = load_resources(resources) if resources is not None else None
    return check_declared(loaded, Path(durations) if durations is not None else None, model, _ground(path, problem))
