"""``plev find-plans`` as functions: SHOP2 domains and problems read, compiled and searched in SHOP3's
order.  Domain and problem files are paths or shipped names (``race_restaurant``, ``door``), as the CLI
takes them.  Imports the SHOP2 interpreter only (no numpy, no simulator)."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from fractions import Fraction
from pathlib import Path
from typing import Any, Union

from plev_cli import paths
from plev_cli.api.vocabulary import Which
from plev_cli.records import Frozen, setfield
from plev_cli.shop2 import hddl
from plev_cli.shop2.compiler import Program
from plev_cli.shop2.compiler import compile_domain as _compile
from plev_cli.shop2.extensions import ExtensionError, load_extensions
from plev_cli.shop2.loader import load_many
from plev_cli.shop2.model import Domain, Problem
from plev_cli.shop2.modes import ModeOptions
from plev_cli.shop2.modes import find_plans as _modes
from plev_cli.shop2.search import DEFAULT_DEPTH_LIMIT, Plan, SearchStats

# SHOP3's :optimize-cost: False (off), True (the least cost, by branch and bound) or a number (a bound)
Optimize = Union[bool, int, float, Fraction]
PlanTree = list[dict[str, Any]]   # one plan's tree in SHOP3's form (docs/find-plans.md)

DEFAULT_PLAN_LIMIT = 10_000  # plev find-plans --which all without --plan-limit (the output says it cut the list)

__all__ = ["DEFAULT_DEPTH_LIMIT", "DEFAULT_PLAN_LIMIT", "Domain", "ExtensionError", "Found", "Optimize", "Plan",
           "PlanTree", "Problem", "ProblemFiles", "Program", "SearchStats", "compile_domain", "extensions",
           "find_plans", "read_problems", "search", "spelling"]


class ProblemFiles(Frozen):
    """A domain file and a problem file, read: the problems asked for (one, or a ``def-problem-set``'s)."""

    __slots__ = ("domain_path", "problem_path", "domain", "problems", "set_name", "notes")
    domain_path: Path
    problem_path: Path
    domain: Domain
    problems: tuple[Problem, ...]
    set_name: str | None  # the def-problem-set's name, when the problem named one
    notes: tuple[str, ...]  # forms the reader ignored (``plev -v`` prints them)

    def __init__(self, domain_path: Path, problem_path: Path, domain: Domain, problems: tuple[Problem, ...],
                 set_name: str | None, notes: tuple[str, ...]) -> None:
        setfield(self, "domain_path", domain_path)
        setfield(self, "problem_path", problem_path)
        setfield(self, "domain", domain)
        setfield(self, "problems", problems)
        setfield(self, "set_name", set_name)
        setfield(self, "notes", notes)


class Found(Frozen):
    """One problem's search: its plans in SHOP3's order, the search's counters, the seconds it took, and
    with ``tree`` each plan's tree in SHOP3's form."""

    __slots__ = ("problem", "plans", "stats", "elapsed", "trees")
    problem: Problem
    plans: tuple[Plan, ...]
    stats: SearchStats
    elapsed: float
    trees: tuple[PlanTree, ...] | None

    def __init__(self, problem: Problem, plans: tuple[Plan, ...], stats: SearchStats, elapsed: float,
                 trees: tuple[PlanTree, ...] | None = None) -> None:
        setfield(self, "problem", problem)
        setfield(self, "plans", plans)
        setfield(self, "stats", stats)
        setfield(self, "elapsed", elapsed)
        setfield(self, "trees", trees)


def extensions(specs: Sequence[str] = ()) -> dict[str, Callable[..., object]]:
    """The Python functions a domain's Lisp may call (docs/lisp.md): the installed entry points of the
    group ``plev.extensions``, then each of ``specs`` (``FILE.py``, ``MODULE`` or ``MODULE:ATTR``).
    Raises :class:`ExtensionError`."""
    return dict(load_extensions(specs).functions)


def read_problems(domain_file: str | Path, problem_file: str | Path, problem: str | None = None) -> ProblemFiles:
    """Read a domain file and a problem file (the same file, or shipped names); ``problem`` picks a
    ``defproblem`` (needed when the file defines several) or names a ``def-problem-set``."""
    domain_path, problem_path = paths.resolve_domain(str(domain_file)), paths.resolve_problem(str(problem_file))
    domain, problems, set_name, notes = load_many(domain_path, problem_path, problem)
    return ProblemFiles(domain_path, problem_path, domain, tuple(problems), set_name, tuple(notes))


def spelling(files: ProblemFiles) -> Callable[[str, bool], str]:
    """How the files spell a name the reader folded to upper case (the IPC plan format prints it so)."""
    return hddl.spelling(files.domain_path, files.problem_path)


def compile_domain(domain: Domain, functions: Mapping[str, Callable[..., object]] | None = None) -> Program:
    """The domain compiled for the search; ``functions``: extensions (:func:`extensions`).  What the
    compiler noticed but accepted is ``Program.warnings``."""
    return _compile(domain, None if functions is None else dict(functions))


def search(program: Program, problem: Problem, *, which: Which = "first", optimize: Optimize = False,
           plan_limit: int | None = None, depth_limit: int = DEFAULT_DEPTH_LIMIT, time_limit: float | None = None,
           tree: bool = False) -> Found:
    """Search ``problem``'s plans as SHOP3's ``find-plans`` does: ``which`` its ``:which`` (the first plan,
    all of them, the shallowest, iterative deepening: docs/find-plans.md), ``optimize`` its
    ``:optimize-cost`` (True: branch and bound for the least cost; a number: plans costing at most that),
    ``tree`` its ``:plan-tree`` (``Found.trees``).  ``Found.stats.stopped`` says which limit ended the
    search, if one did."""
    stats = SearchStats()
    start = time.perf_counter()
    found = _modes(program, problem, ModeOptions(which=which, optimize=optimize, tree=tree, plan_limit=plan_limit,
                                                 depth_limit=depth_limit, time_limit=time_limit, stats=stats))
    return Found(problem, found.plans, stats, time.perf_counter() - start, found.trees)


def find_plans(domain_file: str | Path, problem_file: str | Path, problem: str | None = None, *,
               which: Which = "first", optimize: Optimize = False, stats: SearchStats | None = None,
               plan_limit: int | None = None, depth_limit: int = DEFAULT_DEPTH_LIMIT, time_limit: float | None = None,
               tree: bool = False) -> list[Plan]:
    """The plans of one SHOP2 problem, in SHOP3's order (``plev find-plans``).

    ``domain_file``/``problem_file``: paths or shipped names (``race_restaurant``, ``door``); ``problem``:
    which ``defproblem`` of ``problem_file`` (needed when it defines several); ``which``: SHOP3's
    ``:which`` (``"first"``, ``"all"``, ``"shallowest"``, ``"all-shallowest"``, ``"id-first"``,
    ``"id-all"``); ``optimize``: SHOP3's ``:optimize-cost`` (True or a bound); the limits as ``plev
    find-plans`` takes them (``time_limit`` in seconds); ``tree``: keep each plan's decomposition events
    (:func:`search` gives the trees); ``stats``: a ``SearchStats`` the search fills in (expansions, why it
    stopped).  Each plan has ``steps`` (tuples, upper-case symbols) and ``costs``."""
    files = read_problems(domain_file, problem_file, problem)
    program = compile_domain(files.domain)
    options = ModeOptions(which=which, optimize=optimize, tree=tree, plan_limit=plan_limit, depth_limit=depth_limit,
                          time_limit=time_limit, stats=stats)
    return [plan for one in files.problems for plan in _modes(program, one, options).plans]
