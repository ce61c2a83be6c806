"""``plev evaluate --explain``: the explanation of :mod:`plev_cli.analysis.critical` as text and JSON.

Text: the chosen plan's critical path (start, duration, where the duration came from, step, action) and its
sum, then per rival the actions only one of the two plans has and the critical-path arithmetic that gives the
difference in parallel duration.  Durations with two decimals (the listing keeps the thesis's 12 digits).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from plev_cli.analysis.critical import Contrast, Explanation, Step, explain
from plev_cli.evaluator.choice.metrics import parse_metric
from plev_cli.evaluator.choice.stochastic import StochasticChoice
from plev_cli.render.json import plan_fields


def _s(x: float) -> str:
    return f"{x:.2f}"


def _step_line(step: Step, critical: bool = False) -> str:
    mark = " *" if critical else ""
    return f"  {_s(step.start):>8} {_s(step.duration):>8}  {step.source:<9} {step.index + 1:>3}  {step.action}{mark}"


def _contrast_lines(ex: Explanation, c: Contrast) -> list[str]:
    how = (f"{_s(c.gap)} s longer" if c.gap > 0 else f"{_s(-c.gap)} s less" if c.gap < 0 else "as long")
    lines = [f"Plan #{c.number} ({' and '.join(c.roles)}: {c.n_steps} steps, {_s(c.parallel)} s parallel, "
             f"{_s(c.sequential)} s sequential) takes {how} in parallel."]
    paths = ((ex.number, c.only_chosen, c.path_only_chosen), (c.number, c.only_rival, c.path_only_rival))
    for number, steps, path in paths:
        on_path = {s.index for s in path}
        lines.append(f"  only in plan #{number}:" + ("" if steps else " nothing"))
        lines += ["  " + _step_line(s, s.index in on_path) for s in steps]
    for number, steps, path in paths:
        shared = [s for s in path if s.index not in {t.index for t in steps}]
        if shared:
            lines.append(f"  in both plans, on plan #{number}'s critical path only:")
            lines += ["  " + _step_line(s, True) for s in shared]
    lines.append(f"  on one critical path only: plan #{c.number}'s {_sum(c.path_only_rival)} − plan #{ex.number}'s "
                 f"{_sum(c.path_only_chosen)} = {_s(c.path_gap)} s (the actions on both paths cancel)")
    return lines


def _sum(steps: Sequence[Step]) -> str:
    return f"{_s(sum(s.duration for s in steps))} s ({len(steps)} action{'s' if len(steps) != 1 else ''})"


def explanation_lines(ex: Explanation) -> list[str]:
    """The explanation as plain text lines."""
    label = parse_metric(ex.metric).label
    lines = [f"Why {label} chooses plan #{ex.number}: {ex.n_steps} steps, {_s(ex.parallel)} s parallel "
             f"({_s(ex.sequential)} s sequential, {ex.mode} schedule).",
             "Critical path, the chain of actions that fixes the parallel duration:",
             f"  {'start':>8} {'duration':>8}  {'source':<9} {'#':>3}  action"]
    lines += [_step_line(s) for s in ex.critical_path]
    lines.append(f"  {'':>8} {_s(ex.path_total):>8}  = the plan's parallel duration")
    if ex.contrasts:
        lines.append("Actions that make the difference (* = on that plan's critical path):")
    for c in ex.contrasts:
        lines += _contrast_lines(ex, c)
    if not ex.contrasts:
        lines.append("No other plan to compare with.")
    if not ex.m1_known:
        lines.append("M1's choice is not known: the search was pruned for another metric (--prune).")
    return lines


def explain_text(ev: Any, metric: str, choice: StochasticChoice | None = None) -> str:
    """Why the metric's choice wins, as text ("" when no plan is eligible)."""
    ex = explain(ev, metric, choice)
    return "" if ex is None else "\n".join(explanation_lines(ex))


def _step_json(s: Step) -> dict:
    return {"step": s.index + 1, "action": s.action, "duration": s.duration, "source": s.source, "start": s.start}


def _plan_fields(ev: Any, x: Explanation | Contrast) -> dict:
    """The plan's JSON names as every plan has them (``plan_fields``: steps, n_steps, sequential, parallel
    (nested), parallel_earliest); a plan without a number (a branch-and-bound search's) only its count and
    sequential duration."""
    plan = None if x.number is None else ev.by_number(x.number)
    return {"n_steps": x.n_steps, "sequential": x.sequential} if plan is None else plan_fields(plan)


def _contrast_json(ev: Any, c: Contrast) -> dict:
    return {"plan": c.number, "roles": list(c.roles), **_plan_fields(ev, c), "gap": c.gap,
            "only_chosen": [_step_json(s) for s in c.only_chosen], "only_rival": [_step_json(s) for s in c.only_rival],
            "critical_path_only_chosen": [_step_json(s) for s in c.path_only_chosen],
            "critical_path_only_rival": [_step_json(s) for s in c.path_only_rival]}


def explain_json(ev: Any, metric: str, choice: StochasticChoice | None = None) -> dict | None:
    """The explanation as JSON (None when no plan is eligible); plan and step numbers count from 1."""
    ex = explain(ev, metric, choice)
    if ex is None:
        return None
    return {"metric": ex.metric, "schedule": ex.mode, "plan": ex.number, **_plan_fields(ev, ex),
            "critical_path": [_step_json(s) for s in ex.critical_path], "critical_path_total": ex.path_total,
            "contrasts": [_contrast_json(ev, c) for c in ex.contrasts], "m1_known": ex.m1_known}
