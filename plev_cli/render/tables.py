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
An action without a known duration gets `` (unknown)`` after its duration, one whose duration was estimated
(``--estimate-unknown``) `` (estimated)``, and the header says how many of each.
"""

from __future__ import annotations

from rich import box
from rich.table import Table

from plev_cli.evaluator.evaluate import METRIC_NAMES, METRICS, Action, Evaluation, PlanResult, Saving
from plev_cli.evaluator.schedule import Node, Seq, to_json
from plev_cli.analysis.stochastic import StochasticChoice

INDENT = "  "


def seconds(x: float) -> str:
    """An action's duration as the thesis printed it (12 significant digits)."""
    return "%.12g" % x


def one_decimal(x: float) -> str:
    return "%.1f" % x


def action_text(a: Action) -> str:
    words = " ".join((a.op,) + a.args)
    flag = " (unknown)" if not a.known else " (estimated)" if a.source == "estimate" else ""
    return f"-{words}- {seconds(a.duration)}{flag}"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'s' if n != 1 else ''}"


def header(plan: PlanResult, mode: str = "nested") -> str:
    unknown = len(plan.unknown_actions)
    estimated = sum(a.source == "estimate" for a in plan.actions)
    notes = ([f"{_plural(unknown, 'unknown action')} costed 0"] if unknown else []) + \
        ([f"{_plural(estimated, 'estimated duration')}"] if estimated else [])
    note = f" ({'; '.join(notes)})" if notes else ""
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


def score_text(choice: StochasticChoice | None, index: int) -> str:
    """A plan's value under the stochastic metric: a quantile in seconds, or a probability."""
    s = None if choice is None else choice.score_of(index)
    if s is None:
        return "—"
    return f"{s.value:.4f}" if choice.metric.kind == "deadline" else f"{s.value:.2f}"


def method_text(choice: StochasticChoice, index: int) -> str:
    """How the plan's score was computed: exactly, or by Monte-Carlo with its sample count and error."""
    s = choice.score_of(index)
    if s is None:
        return "not scored"
    if s.method == "exact":
        return "exact, closed form"
    unit = " s" if choice.metric.kind == "quantile" else ""
    return f"Monte-Carlo, {s.samples} samples, std. error {s.stderr:.4f}{unit}"


def choices_table(ev: Evaluation, choice: StochasticChoice | None = None) -> Table:
    """The three metrics' choices (and a deviation-aware one) with their durations and what each saves
    against M1's choice; with a deviation-aware metric, a column with each chosen plan's value under it."""
    mode = ev.settings.schedule
    table = Table(title=f"Choices for {ev.problem} ({plans_phrase(ev)}, "
                        f"unknown actions: {ev.settings.unknown}, schedule: {mode})",
                  caption="durations in seconds; saves = M1's choice minus this choice", box=box.SIMPLE_HEAD)
    extra = () if choice is None else (choice.metric.name,)
    for col in ("metric", "plan", "steps", "seq", "par", *extra, "saves seq", "saves par", "known"):
        table.add_column(col, justify="left" if col in ("metric", "plan") else "right", no_wrap=True)
    rows = [(f"{METRIC_NAMES[m]} {m}", ev.chosen(m), ev.saving(m), ev.settings.computed(m)) for m in METRICS]
    if choice is not None:
        mine = None if choice.index is None else ev.plans[choice.index]
        rows.append((choice.metric.name, mine, _saving(ev, mine), True))
    for label, plan, saving, computed in rows:
        if plan is None:
            table.add_row(label, "none eligible" if computed else "not computed",
                          *["—"] * (6 + len(extra)))
            continue
        score = (score_text(choice, plan.index),) if extra else ()
        table.add_row(label, plan_label(plan), str(plan.n_steps), _fmt(plan.sequential),
                      _fmt(plan.parallel(mode)), *score, _fmt(saving and saving.sequential),
                      _fmt(saving and saving.parallel), _known(plan))
    return table


def plans_phrase(ev: Evaluation) -> str:
    """``27 distinct plans``; after an optimised search ``2 chosen of 27 distinct plans`` (only those listed)."""
    s = ev.search
    if s is None or s.method == "exhaustive":
        return f"{len(ev.plans)} distinct plans"
    return f"{len(ev.plans)} chosen of {s.distinct if s.distinct is not None else '?'} distinct plans"


def plan_label(plan: PlanResult) -> str:
    """``#8``: the plan's number in the planner's order of distinct plans (``#?`` when unknown)."""
    return f"#{plan.number}" if plan.number is not None else "#?"


def _known(plan: PlanResult) -> str:
    if not plan.known:
        return "NO"
    return "est." if any(a.source == "estimate" for a in plan.actions) else "yes"


def _saving(ev: Evaluation, plan: PlanResult | None) -> Saving | None:
    """What ``plan`` saves against M1's choice."""
    base = ev.chosen("steps")
    if base is None or plan is None:
        return None
    mode = ev.settings.schedule
    return Saving(base.sequential - plan.sequential, base.parallel(mode) - plan.parallel(mode))


def plans_table(ev: Evaluation, choice: StochasticChoice | None = None) -> Table:
    """One row per distinct plan, sorted by parallel duration (and its deviation-aware score)."""
    mode = ev.settings.schedule
    table = Table(title=f"{ev.problem}: {plans_phrase(ev)} from {ev.decompositions} decompositions",
                  caption="durations in seconds", box=box.SIMPLE_HEAD)
    extra = () if choice is None else (choice.metric.name,)
    for col in ("rank", "plan", "steps", "par", "seq", "earliest", *extra, "decomp.", "note"):
        table.add_column(col, justify="right" if col != "note" else "left", no_wrap=col != "note")
    for rank, p in enumerate(ev.ranking(), start=1):
        notes = [f"{METRIC_NAMES[m]}" for m in METRICS if ev.choices[m] == p.index]
        if choice is not None and choice.index == p.index:
            notes.append(choice.metric.name)
        if not p.known:
            notes.append("unknown" + ("" if ev.eligible(p) else ", skipped"))
        score = (score_text(choice, p.index),) if extra else ()
        table.add_row(str(rank), plan_label(p), str(p.n_steps), _fmt(p.parallel(mode)), _fmt(p.sequential),
                      _fmt(p.earliest.makespan), *score, str(p.decompositions), ", ".join(notes))
    return table


def scores_table(choice: StochasticChoice, ev: Evaluation) -> Table:
    """Every eligible plan's value under a deviation-aware metric, with how it was computed."""
    what = "probability of finishing in time" if choice.metric.kind == "deadline" else "quantile (s)"
    table = Table(title=f"{choice.metric.name}: {what}", title_justify="left")
    for col in ("plan", "value", "method", "samples", "std. error", "mean parallel (s)"):
        table.add_column(col)
    for i, s in choice.scores:
        mark = " ← chosen" if i == choice.index else ""
        table.add_row(f"#{i + 1}{mark}", f"{s.value:.4f}", s.method, str(s.samples or ""),
                      f"{s.stderr:.4f}" if s.samples else "", f"{ev.plans[i].parallel(ev.settings.schedule):.1f}")
    return table


def estimated_note(ev: Evaluation) -> str | None:
    if not ev.estimated:
        return None
    return "Estimated (never driven): " + "; ".join(" ".join((op, *args)) for op, args in ev.estimated)


def search_note(ev: Evaluation) -> str | None:
    """With --prune, or a plan space too large to enumerate: how the plans were found."""
    s = ev.search
    if s is None or not s.prune:
        return None
    if s.method == "optimise":
        why = (f"The plan space is large ({ev.decompositions} decompositions): optimised instead of enumerated "
               f"(as --prune); a deviation-aware metric chooses among the listed plans only. " if s.automatic else "")
        return (f"{why}Optimised exactly for {', '.join(s.prune)} over the merged search space: {s.expansions} "
                f"search nodes expanded, {s.merged} merged, {s.pruned} cut by a bound, {s.plans} plans reached; "
                f"listed: the chosen plans, numbered as in the planner's order.")
    return (f"Branch and bound for {', '.join(s.prune)}: {s.plans} plans explored, {s.pruned} partial plans "
            f"pruned, {s.expansions} search nodes; {len(ev.plans)} distinct plans kept (numbers unknown).")


# --------------------------------------------------------------------------- JSON


def _action_json(a: Action) -> dict:
    return {"op": a.op, "args": list(a.args), "duration": a.duration, "std": a.std, "known": a.known,
            "source": a.source}


def plan_json(p: PlanResult, mode: str, rank: int) -> dict:
    return {
        "index": p.index,
        "number": p.number,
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


def evaluation_json(ev: Evaluation, metric: str | None = None, choice: StochasticChoice | None = None) -> dict:
    """The documented JSON document (docs/plev.md); ``plans`` in planner order, ``best`` indexes it.
    A deviation-aware ``choice`` adds its index under ``best[<metric name>]`` and a ``stochastic`` object."""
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
        "estimated": [" ".join((op, *args)) for op, args in ev.estimated],
        "search": None if ev.search is None else ev.search.to_json(),
    }
    if choice is not None:
        name = choice.metric.name
        doc["best"][name] = choice.index
        s = _saving(ev, None if choice.index is None else ev.plans[choice.index])
        savings[name] = None if s is None else {"sequential": s.sequential, "parallel": s.parallel}
        doc["stochastic"] = {"metric": name, "kind": choice.metric.kind, "value": choice.metric.value,
                             "chosen": choice.index,
                             "scores": [{"plan": i, **sc.to_json()} for i, sc in choice.scores]}
    if metric is not None:
        doc["metric"] = metric
    return doc
