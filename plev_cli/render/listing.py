"""The thesis's plan listing (thesis-results.md §2), plan numbers and duration sources in text.

Listing format::

    Plan with 48.2 (58.9) cost and 4 steps:
    (
      -!MOVE_BASE_BLIND PREMANIPULATIONAREAEASTCOUNTER1 MANIPULATIONAREAEASTCOUNTER1- 11.6365
      (
        [
          -!MOVE_TORSO TORSODOWNPOSTURE- 19.0144878049
          -!TUCK_ARMS ARMTUCKEDPOSTURE ARMTUCKEDPOSTURE- 10.7535128205
        ]
        -!MOVE_BASE_PARAM PREMANIPULATIONAREASOUTHTABLE4 FAST PREMANIPULATIONAREAEASTCOUNTER1- 17.5291590909
      )
    )

Header: parallel duration, sequential duration in brackets (one decimal), number of steps; ``( )`` a
sequential list, ``[ ]`` a parallel list, two spaces of indentation per level; an action is ``-OP ARGS-``,
a space and its duration as ``%.12g`` (Python 2's ``str(float)``, as the thesis printed it).  The CLI
names the plan's number in the header (``Plan #2 with …``); the thesis's own form has none.
A duration that did not come from the durations CSV says where it came from after it: `` (store)``
(learned, the TXX store), `` (estimated)`` (``--estimate-unknown``) or `` (unknown)`` (costed 0); the
header counts the unknown and estimated ones.
"""

from __future__ import annotations

from plev_cli.analysis.views import plan_label as plan_label  # the label commands print plans by
from plev_cli.evaluator.choice.evaluation import Action, PlanResult
from plev_cli.evaluator.choice.metrics import ScheduleMode
from plev_cli.evaluator.durations.table import ESTIMATE
from plev_cli.evaluator.parallel.schedule import Node, Seq

INDENT = "  "
# Action.source → the compact mark after a duration in text; the CSV prior is the unmarked default
SOURCE_MARKS = {"store": "store", "estimate": "estimated", "unknown": "unknown"}


def seconds(x: float) -> str:
    """An action's duration as the thesis printed it (12 significant digits)."""
    return f"{x:.12g}"


def one_decimal(x: float) -> str:
    return f"{x:.1f}"


def is_estimated(a: Action) -> bool:
    return a.source == ESTIMATE


def source_mark(a: Action) -> str:
    """`` (store)``, `` (estimated)``, `` (unknown)``, or nothing for a CSV duration."""
    mark = "unknown" if not a.known else SOURCE_MARKS.get(a.source, "")
    return f" ({mark})" if mark else ""


def action_text(a: Action) -> str:
    words = " ".join((a.op,) + a.args)
    return f"-{words}- {seconds(a.duration)}{source_mark(a)}"


def plural(n: int, word: str) -> str:
    return f"{n} {word}{'s' if n != 1 else ''}"


def header(plan: PlanResult, mode: ScheduleMode = "nested", numbered: bool = False) -> str:
    unknown = len(plan.unknown_actions)
    estimated = sum(is_estimated(a) for a in plan.actions)
    notes = ([f"{plural(unknown, 'unknown action')} costed 0"] if unknown else []) + \
        ([f"{plural(estimated, 'estimated duration')}"] if estimated else [])
    note = f" ({'; '.join(notes)})" if notes else ""
    name = f"Plan {plan_label(plan)}" if numbered else "Plan"
    return (f"{name} with {one_decimal(plan.parallel_in(mode))} ({one_decimal(plan.sequential)}) cost "
            f"and {plan.n_steps} steps{note}:")


def listing_lines(plan: PlanResult, mode: ScheduleMode = "nested", numbered: bool = False) -> list[str]:
    """The thesis's listing of one plan, one line per list bracket or action."""
    lines = [header(plan, mode, numbered)]
    _node_lines(plan.schedule, plan.actions, 0, lines)
    return lines


def listing(plan: PlanResult, mode: ScheduleMode = "nested", numbered: bool = False) -> str:
    return "\n".join(listing_lines(plan, mode, numbered))


def _node_lines(node: Node, actions, depth: int, out: list[str]) -> None:
    pad = INDENT * depth
    if isinstance(node, int):
        out.append(pad + action_text(actions[node]))
        return
    opening, closing = ("(", ")") if isinstance(node, Seq) else ("[", "]")
    out.append(pad + opening)
    for child in node.children:
        _node_lines(child, actions, depth + 1, out)
    out.append(pad + closing)


def difference_note(plan: PlanResult) -> str | None:
    """One line when the earliest-start schedule is shorter than the nested structure, else None."""
    c = plan.comparison
    if not c.differ:
        return None
    delayed = ", ".join(f"step {i + 1} at {one_decimal(e)} s instead of {one_decimal(n)} s"
                        for i, n, e in c.delayed)
    return (f"Earliest-start schedule: {one_decimal(c.earliest)} s instead of {one_decimal(c.nested)} s "
            f"(critical path: steps {' '.join(str(i + 1) for i in plan.earliest.critical_path)}; "
            f"starts earlier: {delayed})")


def sources_note(plans) -> str | None:
    """One line saying where the listed durations came from, when any did not come from the CSV."""
    counts: dict[str, int] = {}
    for plan in plans:
        for a in plan.actions:
            mark = source_mark(a).strip(" ()") or "csv"
            counts[mark] = counts.get(mark, 0) + 1
    if set(counts) <= {"csv"}:
        return None
    parts = ", ".join(f"{mark} {n}" for mark, n in sorted(counts.items()))
    return f"Duration sources (actions listed): {parts}; unmarked durations come from the durations CSV."
