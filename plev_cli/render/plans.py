"""``plev find-plans``'s output: SHOP3's report of the plans (a totals line, then each plan as ``(step
cost step cost ...)``, with ``--tree`` each plan's tree below it), or the JSON document of the conformance
data's shape (with ``--tree`` a ``tree`` per plan: SHOP3's, see :mod:`plev_cli.shop2.trees`)."""

from __future__ import annotations

from typing import Any

from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.model import Domain
from plev_cli.shop2.search import Plan, cost_json, step_json

Json = dict[str, Any]


def step_text(step: tuple[object, ...]) -> str:
    return "(" + " ".join(lisp.fmt_readably(x) for x in step) + ")"


def cost_text(cost: object) -> str:
    return lisp.fmt(cost)


def report_lines(domain: str, problem: str, plans: tuple[Plan, ...], elapsed: float, which: str,
                 expansions: int, optimize: object = False, trees: tuple[list[Json], ...] | None = None) -> list[str]:
    """SHOP3's report: a totals line, then the plans, each as (step cost step cost ...) and with
    ``trees`` its tree below it."""
    costs: list[Any] = [p.total_cost for p in plans]  # numbers of any Lisp type (int, ratio, float)
    lo = cost_text(min(costs)) if costs else "-"
    hi = cost_text(max(costs)) if costs else "-"
    asked = f":WHICH = :{which.upper()}" + ("" if optimize is False else f", OPTIMIZE-COST = {_optimize_text(optimize)}")
    lines = [f"Problem {problem} in domain {domain} with {asked}",
             "Totals: Plans Mincost Maxcost Expansions  Real time",
             f"        {len(plans):5d} {lo:>7} {hi:>7} {expansions:10d} {elapsed:10.3f}",
             "Plans:" if plans else "No plan."]
    for n, p in enumerate(plans):
        body = " ".join(f"{step_text(s)} {cost_text(c)}" for s, c in zip(p.steps, p.costs))
        lines.append(f"({body})" if p.steps else "NIL")
        if trees is not None:
            lines.extend(tree_lines(trees[n]))
    return lines


def _optimize_text(optimize: object) -> str:
    return "T" if optimize is True else cost_text(optimize)


def tree_lines(forest: list[Json], indent: str = "  ") -> list[str]:
    """A plan's tree as an outline: a compound task with the method that reduced it (``method I
    branch J``, and the branch's name), its children indented below; a step with its cost and its
    position in the plan (``#0`` the first)."""
    lines: list[str] = []
    for node in forest:
        if "step" in node:
            lines.append(f"{indent}{_term_text(node['step'])} {cost_text(node['cost'])} #{node['position']}")
            continue
        method = node["method"]
        how = "" if method is None else \
            f"  method {method['method_index']} branch {method['branch_index']}" + \
            ("" if method["label"] is None else f" {method['label']}")
        lines.append(f"{indent}{_term_text(node['task'])}{how}")
        lines.extend(tree_lines(node["children"], indent + "  "))
    return lines


def _term_text(term: list[object]) -> str:
    return "(" + " ".join(_term_text(x) if isinstance(x, list) else str(x) for x in term) + ")"


def result_json(domain: Domain, problem: str, plans: tuple[Plan, ...], which: str, elapsed: float,
                stopped: str | None, trees: tuple[list[Json], ...] | None, optimize: object = False) -> Json:
    """One problem's plans (with ``trees``, each with its tree); ``stopped``: the limit that ended the
    search (the list is incomplete); ``optimize``: SHOP3's ``:optimize-cost``, when asked for."""
    out: Json = {
        "domain": domain.name, "problem": problem,
        "plans": [plan_json(p, None if trees is None else trees[n]) for n, p in enumerate(plans)],
        "plan_count": len(plans),
        "timing_s": {which: round(elapsed, 6)},
    }
    if optimize is not False:
        out["optimize_cost"] = optimize if optimize is True else cost_json(optimize)
    if stopped:
        out["stopped"] = stopped
        out["limit"] = stopped   # the list is incomplete: the limit that ended it
    return out


def plan_json(p: Plan, tree: list[Json] | None) -> Json:
    d: Json = {"steps": [step_json(s) for s in p.steps], "n_steps": p.n_steps, "costs": [cost_json(c) for c in p.costs],
               "total_cost": cost_json(p.total_cost)}
    if tree is not None:
        d["tree"] = tree
    return d
