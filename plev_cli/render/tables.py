"""Rich tables for people: the metrics' choices, every plan, deviation-aware scores, sensitivity
intervals, Gantt legends.  Tables fit the terminal: long cells wrap, no column is ever cut."""

from __future__ import annotations

from rich import box
from rich.table import Table

from plev_cli.analysis import gantt as gantt_mod
from plev_cli.analysis import sensitivity as sens
from plev_cli.analysis.views import plan_label
from plev_cli.evaluator.choice.choose import Choice
from plev_cli.evaluator.choice.evaluation import Evaluation, PlanResult
from plev_cli.evaluator.choice.metrics import METRICS, ThesisMetric
from plev_cli.evaluator.choice.stochastic import StochasticChoice
from plev_cli.render.listing import is_estimated, one_decimal


def _column(table: Table, name: str, right: bool = True) -> None:
    """A column that folds rather than disappears when the terminal is narrow."""
    table.add_column(name, justify="right" if right else "left", overflow="fold")


def _fmt(x: float | None) -> str:
    return "—" if x is None else one_decimal(x)


def _scored(choice: Choice | None) -> StochasticChoice | None:
    return None if choice is None else choice.scores


def score_text(choice: Choice | None, index: int) -> str:
    """A plan's value under the deviation-aware metric: a quantile in seconds, or a probability."""
    scored = _scored(choice)
    s = None if scored is None else scored.score_of(index)
    if scored is None or s is None:
        return "—"
    return f"{s.value:.4f}" if scored.metric.kind == "deadline" else f"{s.value:.2f}"


def method_text(choice: Choice, index: int) -> str:
    """How the plan's score was computed: exactly, or by Monte-Carlo with its sample count and error."""
    scored = _scored(choice)
    s = None if scored is None else scored.score_of(index)
    if scored is None or s is None:
        return "not scored"
    if s.method == "exact":
        return "exact, closed form"
    unit = " s" if scored.metric.kind == "quantile" else ""
    return f"Monte-Carlo, {s.samples} samples, std. error {s.stderr:.4f}{unit}"


def plans_phrase(ev: Evaluation) -> str:
    """``27 distinct plans``; after an optimised search ``2 chosen of 27 distinct plans`` (only those listed)."""
    s = ev.search
    if s is None or s.method == "exhaustive":
        return f"{len(ev.plans)} distinct plans"
    return f"{len(ev.plans)} chosen of {distinct_count(ev)} distinct plans"


def distinct_count(ev: Evaluation) -> int | str:
    """How many distinct plans the problem has: all listed, or counted by the optimiser (``?``: too many
    sets of nodes to count over)."""
    s = ev.search
    if s is None or s.method == "exhaustive":
        return len(ev.plans)
    return s.distinct if s.distinct is not None else "?"


def _known(plan: PlanResult) -> str:
    if not plan.known:
        return "NO"
    if any(is_estimated(a) for a in plan.actions):
        return "est."
    return "store" if any(a.source == "store" for a in plan.actions) else "yes"


def choices_table(ev: Evaluation, choice: Choice | None = None) -> Table:
    """The three metrics' choices (and a deviation-aware one) with their durations and what each saves
    against M1's choice; with a deviation-aware metric, a column with each chosen plan's value under it."""
    mode = ev.settings.schedule
    table = Table(title=f"Choices for {ev.problem} ({plans_phrase(ev)}, "
                        f"unknown actions: {ev.settings.unknown}, schedule: {mode})",
                  caption="durations in seconds; saves = M1's choice minus this choice; known: every duration "
                          "measured (yes), some learned (store), estimated (est.) or unknown (NO)",
                  box=box.SIMPLE_HEAD)
    scored = _scored(choice)
    extra = () if scored is None else (str(scored.metric),)
    for col in ("metric", "plan", "n_steps", "seq", "par", *extra, "saves seq", "saves par", "known"):
        _column(table, col, right=col not in ("metric", "plan"))
    rows = [(f"{m.alias} {m}", ev.chosen(m), ev.settings.computed(m)) for m in METRICS]
    if scored is not None:
        rows.append((str(scored.metric), None if scored.index is None else ev.plans[scored.index], True))
    for label, plan, computed in rows:
        if plan is None:
            table.add_row(label, "none eligible" if computed else "not computed", *["—"] * (6 + len(extra)))
            continue
        saving = ev.saving_of(plan)
        score = (score_text(choice, plan.index),) if extra else ()
        table.add_row(label, plan_label(plan), str(plan.n_steps), _fmt(plan.sequential),
                      _fmt(plan.parallel_in(mode)), *score, _fmt(None if saving is None else saving.sequential),
                      _fmt(None if saving is None else saving.parallel), _known(plan))
    return table


def plans_table(ev: Evaluation, choice: Choice | None = None) -> Table:
    """One row per distinct plan, sorted by parallel duration (and its deviation-aware score)."""
    mode = ev.settings.schedule
    table = Table(title=f"{ev.problem}: {plans_phrase(ev)} from {ev.decompositions} decompositions",
                  caption=f"durations in seconds; ranked by the {mode} schedule; par: nested (M3), "
                          "earliest: earliest-start", box=box.SIMPLE_HEAD)
    scored = _scored(choice)
    extra = () if scored is None else (str(scored.metric),)
    for col in ("rank", "plan", "n_steps", "par", "seq", "earliest", *extra, "decomp.", "note"):
        _column(table, col, right=col != "note")
    for rank, p in enumerate(ev.ranking(), start=1):
        notes = [m.alias for m in METRICS if ev.choices[m] == p.index]
        if scored is not None and scored.index == p.index:
            notes.append(str(scored.metric))
        if not p.known:
            notes.append("unknown" + ("" if ev.eligible(p) else ", skipped"))
        score = (score_text(choice, p.index),) if extra else ()
        table.add_row(str(rank), plan_label(p), str(p.n_steps), _fmt(p.parallel), _fmt(p.sequential),
                      _fmt(p.parallel_earliest), *score, str(p.decompositions), ", ".join(notes))
    return table


def scores_table(choice: Choice, ev: Evaluation) -> Table:
    """Every eligible plan's value under a deviation-aware metric, with how it was computed."""
    scored = choice.scores
    if scored is None:
        raise ValueError(f"{choice.metric} is not deviation-aware: its choice has no scores")
    what = "probability of finishing in time" if scored.metric.kind == "deadline" else "quantile (s)"
    table = Table(title=f"{scored.metric}: {what}", title_justify="left")
    for col in ("plan", "value", "method", "samples", "std. error", "mean parallel (s)"):
        _column(table, col, right=col != "method")
    for i, s in scored.scores:
        mark = " ← chosen" if i == scored.index else ""
        table.add_row(f"{plan_label(ev.plans[i])}{mark}", f"{s.value:.4f}", s.method, str(s.samples or ""),
                      f"{s.stderr:.4f}" if s.samples else "", f"{ev.plans[i].parallel_in(ev.settings.schedule):.1f}")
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


# --------------------------------------------------------------------------- plev sensitivity, plev gantt


def _num(x) -> str:
    return "∞" if x is None else f"{float(x):.2f}"


def interval_text(lo, hi) -> str:
    left = "(−∞" if lo is None else f"[{float(lo):.2f}"
    right = "∞)" if hi is None else f"{float(hi):.2f})"
    return f"{left}, {right}"


def analysis_heading(a: sens.Analysis) -> str:
    values = ", ".join(_num(x) for x in a.current)
    return (f"Varying {a.spec.label} on {interval_text(a.lo, a.hi)}; present value"
            f"{'s' if len(a.current) != 1 else ''}: {values} {a.spec.unit}")


def plan_actions_text(plan: PlanResult) -> str:
    return ", ".join(gantt_mod.short_label(a.op, a.args) for a in plan.actions)


def envelope_tables(a: sens.Analysis, ev: Evaluation) -> list[Table]:
    """Per metric: its switch points and the plan winning each interval."""
    tables = []
    for m, segs in a.envelopes.items():
        points = sens.switch_points(segs)
        head = ", ".join(f"{float(x):.2f} {a.spec.unit}" for x in points) or "none: the same plan throughout"
        table = Table(title=f"{ThesisMetric(m).label} — switch points: {head}", title_justify="left")
        for col in ("interval", "plan", "n_steps", "steps"):
            _column(table, col, right=col in ("plan", "n_steps"))
        for s in segs:
            plan = ev.plans[s.winner]
            table.add_row(interval_text(s.lo, s.hi), plan_label(plan), str(plan.n_steps),
                          plan_actions_text(plan))
        tables.append(table)
    return tables


def gantt_legend(chart: gantt_mod.Chart) -> Table:
    table = Table()
    for col in ("#", "action", "start (s)", "predicted (s)", "measured (s)"):
        _column(table, col, right=col != "action")
    for row in gantt_mod.legend_rows(chart):
        table.add_row(*row)
    return table
