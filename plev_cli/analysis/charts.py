"""Gantt charts of evaluated plans (fig. 6.1) and the plan numbers that select them (``--plans``)."""

from __future__ import annotations

from plev_cli.analysis import gantt as gantt_mod
from plev_cli.analysis.plans import plan_label, plan_number
from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.evaluate import Evaluation
from plev_cli.evaluator.parallel import ResourceModel, structure_starts


def parse_plan_numbers(text: str, ev: Evaluation) -> list[int]:
    """``'1,#3'`` → the positions in ``ev.plans`` of the plans numbered 1 and 3; a number that names no
    listed plan is an error located in the option's text."""
    by_number = {plan_number(p): i for i, p in enumerate(ev.plans)}
    known = ", ".join(f"#{n}" for n in sorted(by_number)) or "none"
    out = []
    col = 1
    for part in text.split(","):
        token = part.strip().lstrip("#")
        if not token.isdigit() or int(token) not in by_number:
            raise DataError(f"plan {part.strip()!r} is not a listed plan number (as plev plan prints them: "
                            f"{known})" if len(by_number) <= 20 else
                            f"plan {part.strip()!r} is not a listed plan number (as plev plan prints them)",
                            Loc("--plans", 1, col))
        out.append(by_number[int(token)])
        col += len(part) + 1
    return out


def plan_chart(ev: Evaluation, index: int, model: ResourceModel, log_rows=None) -> gantt_mod.Chart:
    """The chart of plan ``ev.plans[index]``: one lane per resource, its predicted bars under the
    evaluation's schedule mode, and the measured ones from ``log_rows`` when given."""
    plan = ev.plans[index]
    acts = [(a.op, a.args, a.duration) for a in plan.actions]
    durations = [a.duration for a in plan.actions]
    if ev.settings.schedule == "earliest":
        starts = list(plan.earliest.starts)
    else:
        nested = structure_starts(plan.schedule, durations)
        starts = [nested[i] for i in range(len(durations))]
    measured = gantt_mod.measured_from_log(log_rows, acts, starts, f"plan {plan_label(plan)}") if log_rows else None
    title = (f"{ev.problem} plan {plan_label(plan)}: {len(acts)} steps, {plan.parallel(ev.settings.schedule):.1f} s "
             f"parallel ({plan.sequential:.1f} s sequential)")
    notes = ["unknown, costed 0" if not a.known else "estimated" if a.source in ("estimated", "estimate") else ""
             for a in plan.actions]
    return gantt_mod.build_chart(title, acts, starts, model.holds, model.resources, measured, notes)
