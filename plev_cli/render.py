"""Output: the thesis's listing format, rich tables for people, JSON for scripts (docs/plev.md).

Listing format (thesis-results.md §2)::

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
a space and its duration as ``%.12g`` (Python 2's ``str(float)``, as the thesis printed it).
An action without a known duration gets `` (unknown)`` after its duration, and the header says how many.
"""

from __future__ import annotations

from rich import box
from rich.table import Table

from .evaluate import METRIC_NAMES, METRICS, Action, Evaluation, PlanResult
from .schedule import Node, Seq, to_json

INDENT = "  "


def seconds(x: float) -> str:
    """An action's duration as the thesis printed it (12 significant digits)."""
    return "%.12g" % x


def one_decimal(x: float) -> str:
    return "%.1f" % x


def action_text(a: Action) -> str:
    words = " ".join((a.op,) + a.args)
    flag = "" if a.known else " (unknown)"
    return f"-{words}- {seconds(a.duration)}{flag}"


def header(plan: PlanResult, mode: str = "nested") -> str:
    unknown = len(plan.unknown_actions)
    note = "" if not unknown else f" ({unknown} unknown action{'s' if unknown != 1 else ''} costed 0)"
    return (f"Plan with {one_decimal(plan.parallel(mode))} ({one_decimal(plan.sequential)}) cost "
            f"and {plan.n_steps} steps{note}:")


def listing_lines(plan: PlanResult, mode: str = "nested") -> list[str]:
    """The thesis's listing of one plan, one line per list bracket or action."""
    lines = [header(plan, mode)]
    _node_lines(plan.schedule, plan.actions, 0, lines)
    return lines


def listing(plan: PlanResult, mode: str = "nested") -> str:
    return "\n".join(listing_lines(plan, mode))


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


# --------------------------------------------------------------------------- rich tables


def _fmt(x: float | None) -> str:
    return "—" if x is None else one_decimal(x)


def choices_table(ev: Evaluation) -> Table:
    """The three metrics' choices with their durations and what each saves against M1's choice."""
    mode = ev.settings.schedule
    table = Table(title=f"Choices for {ev.problem} ({len(ev.plans)} distinct plans, "
                        f"unknown actions: {ev.settings.unknown}, schedule: {mode})",
                  caption="durations in seconds; saves = M1's choice minus this choice", box=box.SIMPLE_HEAD)
    for col in ("metric", "plan", "steps", "seq", "par", "saves seq", "saves par", "known"):
        table.add_column(col, justify="left" if col in ("metric", "plan") else "right", no_wrap=True)
    for metric in METRICS:
        plan = ev.chosen(metric)
        label = f"{METRIC_NAMES[metric]} {metric}"
        if plan is None:
            table.add_row(label, "none eligible", *["—"] * 6)
            continue
        saving = ev.saving(metric)
        table.add_row(label, f"#{plan.index + 1}", str(plan.n_steps), _fmt(plan.sequential),
                      _fmt(plan.parallel(mode)), _fmt(saving.sequential), _fmt(saving.parallel),
                      "yes" if plan.known else "NO")
    return table


def plans_table(ev: Evaluation) -> Table:
    """One row per distinct plan, sorted by parallel duration."""
    mode = ev.settings.schedule
    table = Table(title=f"{ev.problem}: {len(ev.plans)} distinct plans from {ev.decompositions} decompositions",
                  caption="durations in seconds", box=box.SIMPLE_HEAD)
    for col in ("rank", "plan", "steps", "par", "seq", "earliest", "decomp.", "note"):
        table.add_column(col, justify="right" if col != "note" else "left", no_wrap=col != "note")
    for rank, p in enumerate(ev.ranking(), start=1):
        notes = [f"{METRIC_NAMES[m]}" for m in METRICS if ev.choices[m] == p.index]
        if not p.known:
            notes.append("unknown" + ("" if ev.eligible(p) else ", skipped"))
        table.add_row(str(rank), f"#{p.index + 1}", str(p.n_steps), _fmt(p.parallel(mode)), _fmt(p.sequential),
                      _fmt(p.earliest.makespan), str(p.decompositions), ", ".join(notes))
    return table


# --------------------------------------------------------------------------- JSON


def _action_json(a: Action) -> dict:
    return {"op": a.op, "args": list(a.args), "duration": a.duration, "std": a.std, "known": a.known,
            "source": a.source}


def plan_json(p: PlanResult, mode: str, rank: int) -> dict:
    return {
        "index": p.index,
        "steps": p.n_steps,
        "sequential": p.sequential,
        "parallel": p.parallel(mode),
        "actions": [_action_json(a) for a in p.actions],
        "schedule": to_json(p.schedule),
        "rank": rank,
        "known": p.known,
        "decompositions": p.decompositions,
        "parallel_nested": p.parallel_nested,
        "parallel_earliest": p.earliest.makespan,
        "starts": list(p.earliest.starts),
        "critical_path": list(p.earliest.critical_path),
        "edges": [list(e) for e in sorted(p.graph.edges)],
        "deviation": {
            "sequential_alg3": p.deviations.sequential_alg3,
            "sequential_sound": p.deviations.sequential_sound,
            "parallel_alg3": p.deviations.parallel_alg3,
            "parallel_sound": p.deviations.parallel_sound,
            "earliest_sound": p.deviations.earliest_sound,
        },
    }


def evaluation_json(ev: Evaluation, metric: str | None = None) -> dict:
    """The documented JSON document (docs/plev.md); ``plans`` in planner order, ``best`` indexes it."""
    mode = ev.settings.schedule
    ranks = {p.index: r for r, p in enumerate(ev.ranking(), start=1)}
    savings = {}
    for m in METRICS:
        s = ev.saving(m)
        savings[m] = None if s is None else {"sequential": s.sequential, "parallel": s.parallel}
    doc = {
        "problem": ev.problem,
        "domain": ev.domain,
        "plans": [plan_json(p, mode, ranks[p.index]) for p in ev.plans],
        "best": {m: ev.choices[m] for m in METRICS},
        "decompositions": ev.decompositions,
        "unknown": ev.settings.unknown,
        "schedule_mode": mode,
        "savings": savings,
    }
    if metric is not None:
        doc["metric"] = metric
    return doc
