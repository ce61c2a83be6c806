"""``plev find-plans``: run a SHOP2 domain and problem, print the plans like SHOP3 does."""

from __future__ import annotations

import json
import re
import sys
import time
from collections.abc import Callable
from fractions import Fraction
from typing import get_args

import click

from plev_cli import api
from plev_cli.commands import common
from plev_cli.commands.options import plan_limit_option, stop_after, time_limit_option
from plev_cli.errors import LimitReached, Loc
from plev_cli.render import ipc
from plev_cli.render import plans as plans_doc

LOADING_GRACE = 1.0   # s past --time-limit before reading, loading or printing is stopped (the search stops itself)


def _optimize(text: str | None) -> api.Optimize:
    """``--optimize-cost``: alone the least cost (SHOP3's ``t``), or a bound (an integer, a ratio ``a/b``
    or a decimal number, read as Lisp reads it)."""
    if text is None:
        return False
    if text.lower() == "t":
        return True
    if re.fullmatch(r"[+-]?\d+", text):
        return int(text)
    if re.fullmatch(r"[+-]?\d+/\d+", text) and not text.endswith("/0"):
        return Fraction(text)
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if value != value or value in (float("inf"), float("-inf")):
        raise click.BadParameter(f"{text!r} is not a number (a bound) or t", param_hint="--optimize-cost")
    return value


def _extensions(specs: tuple[str, ...]) -> dict[str, Callable[..., object]]:
    try:
        return api.extensions(specs)
    except api.ExtensionError as e:
        raise click.BadParameter(e.message, param_hint="--extensions") from None


@click.command("find-plans")
@click.argument("domain_file", type=click.Path(dir_okay=False))
@click.argument("problem_file", type=click.Path(dir_okay=False))
@click.option("--problem", "problem_name", default=None, metavar="NAME",
              help="Which problem of PROBLEM_FILE (needed when the file defines several), or the name of a "
                   "def-problem-set to run each of its problems.")
@click.option("--which", type=click.Choice(get_args(api.Which)), default="first", show_default=True,
              help="SHOP3's :which: the first plan; every plan in SHOP3's order; the first shallowest plan; "
                   "every shallowest plan; iterative deepening: the plans of the first depth that has any, or "
                   "every plan, shallowest first (docs/find-plans.md).")
@click.option("--optimize-cost", "optimize_text", is_flag=False, flag_value="t", default=None, metavar="[BOUND]",
              help="SHOP3's :optimize-cost, branch and bound on the domain's costs: alone, the least cost; with "
                   "a BOUND, plans costing at most BOUND (with every --which, as SHOP3 combines them).")
@click.option("--format", "fmt", type=click.Choice(["text", "json", "ipc"]), default="text", show_default=True,
              help="text for people, json for scripts, ipc: the IPC 2020 HTN plan format with the decomposition "
                   "(the plans one after another).")
@click.option("--tree", is_flag=True, help="Each plan's decomposition tree, as SHOP3's :plan-tree gives it "
                                           "(tasks, methods, steps with costs), below the plan or in JSON.")
@plan_limit_option(None, f"Stop after this many plans (with --which all the default is {10_000:,}: the output then says "
                         f"the list is incomplete)")
@click.option("--depth-limit", type=click.IntRange(min=1), default=api.DEFAULT_DEPTH_LIMIT, show_default=True,
              help="Cut decompositions deeper than this (a domain that recurses forever ends here).")
@time_limit_option(None)
@click.option("--extensions", "extension_specs", multiple=True, metavar="FILE.py|MODULE[:ATTR]",
              help="Python functions the domain's Lisp may call (`plev docs lisp`); repeatable.  Installed "
                   "entry points of the group plev.extensions are loaded too.")
def find_plans(domain_file: str, problem_file: str, problem_name: str | None, which: api.Which,
               optimize_text: str | None, fmt: str, tree: bool, plan_limit: int | None, depth_limit: int,
               time_limit: float | None, extension_specs: tuple[str, ...]) -> None:
    """Find plans for a SHOP2 or HDDL problem with SHOP3's semantics and plan order.

    DOMAIN_FILE and PROBLEM_FILE are files, or the names of shipped ones (race_restaurant,
    door, ...).  HDDL files (DOMAIN.hddl PROBLEM.hddl) are recognised by their content
    (`plev docs hddl`).

    \b
    Examples:
      plev find-plans basic basic --which all
      plev find-plans race_restaurant door --which all --format json
      plev find-plans basic basic --format ipc
      plev find-plans race_restaurant door --which all-shallowest --tree
      plev find-plans race_restaurant door --optimize-cost
    """
    optimize = _optimize(optimize_text)
    with stop_after(time_limit, grace=LOADING_GRACE):   # reading and loading too: a 1M-fact file stops here
        _find_plans(domain_file, problem_file, problem_name, which, optimize, fmt, tree, plan_limit, depth_limit,
                    time_limit, extension_specs, time.perf_counter())


def _find_plans(domain_file: str, problem_file: str, problem_name: str | None, which: api.Which,
                optimize: api.Optimize, fmt: str, tree: bool, plan_limit: int | None, depth_limit: int,
                time_limit: float | None, extension_specs: tuple[str, ...], start: float) -> None:
    extensions = _extensions(extension_specs)
    files = api.read_problems(domain_file, problem_file, problem_name)
    for note in files.notes:
        common.note(note)
    program = api.compile_domain(files.domain, extensions)
    for warning in program.warnings:
        common.warn(warning)
    results = []
    limit = plan_limit if plan_limit is not None else api.DEFAULT_PLAN_LIMIT if which == "all" else None
    for problem in files.problems:
        left = None if time_limit is None else max(time_limit - (time.perf_counter() - start), 1e-3)
        found = api.search(program, problem, which=which, optimize=optimize, plan_limit=limit,
                           depth_limit=depth_limit, time_limit=left, tree=tree or fmt == "ipc")
        trees = found.trees if tree else None
        stats = found.stats
        common.note(f"{problem.name}: {stats.expansions} search nodes expanded, {stats.reused} replayed from an "
                    f"equal node's finished subtree")
        if fmt == "json":
            stopped = stats.stopped or ("depth-limit" if stats.depth_cutoffs else None)
            results.append(plans_doc.result_json(files.domain, problem.name, found.plans, which, found.elapsed,
                                                 stopped, trees, optimize))
        elif fmt == "ipc":
            spell = api.spelling(files)
            for plan in found.plans:
                click.echo("\n".join(ipc.ipc_lines(plan, spell)))
        else:
            for line in plans_doc.report_lines(files.domain.name, problem.name, found.plans, found.elapsed, which,
                                               stats.expansions, optimize, trees):
                click.echo(common.escape(line))   # a BEL or ESC in a symbol never reaches the terminal raw
        _report_limits(stats, depth_limit, time_limit, limit, str(files.problem_path), problem, found.plans)
    if fmt == "json":
        out = results[0] if files.set_name is None else {"problem_set": files.set_name, "results": results}
        click.echo(json.dumps(out))
    _note_unrun(program)


def _note_unrun(program: api.Program) -> None:
    """With -v: the calls plev would refuse that planning loaded and never reached, and SHOP2's
    plan-found-hook, which plev does not call."""
    for (loc, _), why in program.library.refused.items():
        common.note(f"{loc}: note: {why}; loaded and not run (planning never reached this call)")
    for where, what in program.library.notes.items():
        common.note(f"{where}: note: {what}")
    if "PLAN-FOUND-HOOK" in program.library.function_names:
        common.note("plev: note: the domain file defines plan-found-hook; plev prints plans itself and does not "
                    "call it")


def _limit_reached(message: str, plans: tuple[api.Plan, ...], loc: Loc) -> None:
    if not plans:
        raise LimitReached(message + ": no plan found (does a method recurse forever?)", loc)
    common.warn(f"{loc}: note: {message}")


def _report_limits(stats: api.SearchStats, depth_limit: int, time_limit: float | None, plan_limit: int | None,
                   problem_file: str, problem: api.Problem, plans: tuple[api.Plan, ...]) -> None:
    """Every limit ends the same way: with plans, exit 0 and a line saying the list is incomplete
    (``limit`` in JSON); with no plan, one located error line and exit 2."""
    loc = problem.loc or Loc(str(problem_file))
    if stats.stopped == "time-limit":
        _limit_reached(f"stopped at the time limit of {time_limit} s after {len(plans)} plan(s); "
                       f"the list is incomplete", plans, loc)
    elif stats.stopped == "plan-limit" and plan_limit:
        common.warn(f"{loc}: note: stopped after {plan_limit} plan(s) (--plan-limit); the list may be incomplete")
    if stats.loop_cutoffs:
        message = (f"the search cut {stats.loop_cutoffs} decomposition(s) that repeat an earlier state and task "
                   f"network (SHOP3 would search them forever)")
        if stats.depth_cutoffs:   # the depth limit's report below decides the outcome
            common.warn(f"{loc}: note: {message}")
        else:
            _limit_reached(message, plans, loc)
    if stats.depth_cutoffs:
        _limit_reached(f"the search reached the depth limit of {depth_limit} {stats.depth_cutoffs} time(s); "
                       f"deeper decompositions were not explored (--depth-limit)", plans, loc)
    sys.stdout.flush()
