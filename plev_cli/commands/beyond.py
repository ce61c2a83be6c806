"""``plev sensitivity`` and ``plev gantt``: beyond the thesis (docs/beyond.md)."""

from __future__ import annotations

import json
from fractions import Fraction

import click
from rich.console import Console
from rich.table import Table

from plev_cli.evaluator import durations as durations_mod
from plev_cli.evaluator import estimate as est_mod
from plev_cli.analysis import gantt as gantt_mod
from plev_cli.analysis import sensitivity as sens
from plev_cli.analysis import stochastic as sto
from plev_cli.errors import DataError, Loc, PlanningError
from plev_cli.evaluator.evaluate import METRIC_NAMES, METRICS, Evaluation, Settings
from plev_cli.evaluator.pipeline import Sources, evaluate_problem
from plev_cli.commands.options import (any_metric_option, deadline_option, domain_option, durations_option, estimate_option, format_option,
                       problem_option, resources_option, samples_option, schedule_option, seed_option, store_option,
                       unknown_option, world_option)
from plev_cli.evaluator.parallel import load_resources, structure_starts
from plev_cli.render.tables import estimated_note, scores_table
from plev_cli.commands.plev_cmds import resolve_metric, world_geometry


def _common(f):
    for option in (estimate_option, world_option, schedule_option, resources_option, format_option,
                   unknown_option, store_option, durations_option, domain_option, problem_option):
        f = option(f)
    return f


# --------------------------------------------------------------------------- shared pipeline


def _evaluate(problem, domain, durations, store, unknown, resources, schedule, estimate_unknown, world
              ) -> tuple[Evaluation, durations_mod.DurationTable, tuple]:
    """evaluate.evaluate_problem, with drive estimates when asked; also the table used and the estimated
    actions."""
    ev = evaluate_problem(Sources(problem, domain, durations, store, resources),
                          Settings(unknown=unknown, schedule=schedule),
                          world=world_geometry(world) if estimate_unknown else None)
    return ev, ev.durations, ev.estimated


def _plan_text(plan) -> str:
    return ", ".join(gantt_mod.short_label(a.op, a.args) for a in plan.actions)


def _num(x) -> str:
    if x is None:
        return "∞"
    return f"{float(x):.2f}"


def _interval(seg: sens.Segment) -> str:
    lo = "(−∞" if seg.lo is None else f"[{float(seg.lo):.2f}"
    hi = "∞)" if seg.hi is None else f"{float(seg.hi):.2f})"
    return f"{lo}, {hi}"


def _console() -> Console:
    return Console(highlight=False, soft_wrap=True)


# --------------------------------------------------------------------------- plev sensitivity


def _drives(spec: sens.VarySpec, table, world, fit_pattern):
    """The length mode's drive model: fits per speed group over the drives --fit selects."""
    if spec.kind != "length":
        return None
    geo = world_geometry(world)
    select = sens.parse_pattern(fit_pattern, "--fit") if fit_pattern else spec.pattern
    fits = est_mod.fit_groups(table, geo, select.matches)

    def drives(op, args):
        key = est_mod.drive_key(op, args, geo)
        if key is None or key.group not in fits:
            return None
        fit = fits[key.group]
        return sens.DriveLine(sens.line(fit.a, fit.b), Fraction(geo.length(*key.ends)))
    return drives


def _shapes(ev: Evaluation) -> list[sens.PlanShape]:
    return [sens.PlanShape(p.index, tuple(sens.ActionCost(a.op, a.args, a.duration, a.known) for a in p.actions),
                           p.schedule, tuple(tuple(p.graph.preds(j)) for j in range(p.graph.n)))
            for p in ev.plans]


def _analysis_json(a: sens.Analysis, ev: Evaluation, estimated) -> dict:
    def f(x):
        return None if x is None else float(x)
    metrics = {}
    for m, segs in a.envelopes.items():
        metrics[m] = {"switch_points": [float(x) for x in sens.switch_points(segs)],
                      "segments": [{"from": f(s.lo), "to": f(s.hi), "plan": s.winner} for s in segs]}
    return {"problem": ev.problem, "vary": str(a.spec.pattern), "kind": a.spec.kind,
            "reference": str(a.spec.reference) if a.spec.reference else None, "unit": a.spec.unit,
            "label": a.spec.label, "domain": [f(a.lo), f(a.hi)], "current": [float(x) for x in a.current],
            "metrics": metrics, "estimated": [" ".join((op, *args)) for op, args in estimated],
            "plans": {str(i): [" ".join((x.op, *x.args)) for x in ev.plans[i].actions] for i in a.relevant()}}


def _print_analysis(console: Console, a: sens.Analysis, ev: Evaluation) -> None:
    console.print(f"Varying {a.spec.label} on {_interval(sens.Segment(a.lo, a.hi, 0))}; "
                  f"present value{'s' if len(a.current) != 1 else ''}: "
                  f"{', '.join(_num(x) for x in a.current)} {a.spec.unit}")
    for m, segs in a.envelopes.items():
        points = sens.switch_points(segs)
        head = ", ".join(f"{float(x):.2f} {a.spec.unit}" for x in points) or "none: the same plan throughout"
        table = Table(title=f"{METRIC_NAMES[m]} ({m}) — switch points: {head}", title_justify="left")
        for col in ("interval", "plan", "steps", "actions"):
            table.add_column(col)
        for s in segs:
            plan = ev.plans[s.winner]
            table.add_row(_interval(s), f"#{plan.index + 1}", str(plan.n_steps), _plan_text(plan))
        console.print(table)


@click.command("sensitivity")
@_common
@click.option("--vary", "vary", required=True, metavar="SPEC",
              help="What varies: '[shift:]PATTERN' adds x seconds to the matched actions; "
              "'PATTERN - REFERENCE' makes each matched action last as long as its twin under REFERENCE "
              "plus x (e.g. the slow − fast difference); 'length:PATTERN' makes the matched drives x metres "
              "long under a per-speed linear driving model fitted to the known drives (--fit, --world). "
              "A PATTERN is an operator and argument patterns with * wildcards; missing trailing "
              "arguments match anything.")
@click.option("--metric", "metrics", multiple=True, type=click.Choice(METRICS), metavar="METRIC",
              help="steps, sequential or parallel; repeat for several. Default: all three.")
@click.option("--range", "range_text", default=None, metavar="LO:HI",
              help="Restrict x (either side may be empty). Default: where every varied duration is ≥ 0.")
@click.option("--fit", "fit_pattern", default=None, metavar="PATTERN",
              help="length mode: the known drives the driving model is fitted to. Default: the --vary drives.")
@click.option("--plot", "plot_path", default=None, type=click.Path(dir_okay=False), metavar="FILE.png|svg",
              help="Draw duration against x (figures 7.1, 7.2, 7.4), switch points marked.")
def sensitivity_command(problem, domain, durations, store, unknown, fmt, resources, schedule, world,
                        estimate_unknown, vary, metrics, range_text, fit_pattern, plot_path):
    """Exact switch points: where each metric's choice changes as one quantity varies.

    Plan durations are linear (sequential) or piecewise linear (parallel) in x, so the switch
    points come exactly from the lower envelope of these functions — no sampling, no regression.

    \b
    Examples:
      plev sensitivity --problem attend_table4 --vary '!MOVE_BASE_PARAM * SLOW - !MOVE_BASE_PARAM * FAST'
      plev sensitivity --problem pepper_mill4 --vary '!MOVE_BASE_PARAM * SLOW - !MOVE_BASE_PARAM * FAST' \\
          --unknown skip --plot pepper.png
      plev sensitivity --problem door --vary 'length:!MOVE_BASE_PARAM NEARAREADOOR*HALLWAY * PREMANIPULATIONAREAEASTCOUNTER2'
    """
    spec = sens.parse_vary(vary)
    bounds = sens.parse_range(range_text) if range_text else (None, None)
    if plot_path:
        gantt_mod.output_format(plot_path, "--plot")
    ev, table, estimated = _evaluate(problem, domain, durations, store, unknown, resources, schedule,
                                     estimate_unknown, world)
    a = sens.analyse(_shapes(ev), spec, table.get, _drives(spec, table, world, fit_pattern),
                     metrics or METRICS, schedule, bounds, unknown)
    if plot_path:
        names = {p.index: f"#{p.index + 1} ({p.n_steps} steps)" for p in ev.plans}
        sens.plot(a, plot_path, names, f"{ev.problem}: plan durations and exact switch points")
    if fmt == "json":
        click.echo(json.dumps(_analysis_json(a, ev, estimated), indent=2))
        return
    console = _console()
    _print_analysis(console, a, ev)
    note = estimated_note(ev)
    if note:
        console.print(note)
    if plot_path:
        console.print(f"Plot written to {plot_path}")


# --------------------------------------------------------------------------- plev gantt


def _parse_plans(text: str, n: int) -> list[int]:
    out = []
    col = 1
    for part in text.split(","):
        token = part.strip().lstrip("#")
        if not token.isdigit() or not 1 <= int(token) <= n:
            raise DataError(f"plan {part.strip()!r} is not a plan number 1..{n} (as plev plan prints them, #1 first)",
                            Loc("--plans", 1, col))
        out.append(int(token) - 1)
        col += len(part) + 1
    return out


def _choose(ev: Evaluation, metric_text: str, deadline, mc: sto.MonteCarlo):
    """The chosen plan's index and, for a stochastic metric, the choice with its scores."""
    det, metric = resolve_metric(metric_text, deadline)
    if metric is None:
        return ev.choices[det], None
    choice = sto.choose_plan(ev.plans, metric, mc, ev.settings.schedule, ev.eligible)
    return choice.index, choice


def _chart(ev: Evaluation, index: int, model, log_rows) -> gantt_mod.Chart:
    plan = ev.plans[index]
    acts = [(a.op, a.args, a.duration) for a in plan.actions]
    d = [a.duration for a in plan.actions]
    if ev.settings.schedule == "earliest":
        starts = list(plan.earliest.starts)
    else:
        st = structure_starts(plan.schedule, d)
        starts = [st[i] for i in range(len(d))]
    measured = gantt_mod.measured_from_log(log_rows, acts, starts, f"plan #{index + 1}") if log_rows else None
    title = f"{ev.problem} plan #{index + 1}: {len(acts)} steps, {plan.parallel(ev.settings.schedule):.1f} s " \
            f"parallel ({plan.sequential:.1f} s sequential)"
    notes = ["unknown, costed 0" if not a.known else "estimated" if a.source == "estimate" else ""
             for a in plan.actions]
    return gantt_mod.build_chart(title, acts, starts, model.holds, model.resources, measured, notes)


def _chart_json(chart: gantt_mod.Chart, index: int, choice) -> dict:
    doc = {"plan": index, "title": chart.title, "lanes": list(chart.lanes), "makespan": chart.makespan,
           "bars": [{"lane": b.lane, "action": b.action, "label": b.label, "start": b.start,
                     "duration": b.duration, "measured": b.measured} for b in chart.bars]}
    if choice is not None and choice.score_of(index) is not None:
        doc["score"] = {"metric": choice.metric.name, **choice.score_of(index).to_json()}
    return doc


@click.command("gantt")
@_common
@click.option("--plans", "plans_text", default=None, metavar="N,M,...",
              help="Plan numbers as plev plan prints them (#1 first). Default: the plan --metric chooses.")
@any_metric_option
@deadline_option
@samples_option
@seed_option
@click.option("--log", "log_path", default=None, type=click.Path(dir_okay=False), metavar="FILE.csv",
              help="Execution log (plev txx import format): draw measured durations below the predicted ones.")
@click.option("--out", "out", default=None, type=click.Path(dir_okay=False), metavar="FILE.png|svg",
              help="Write the chart as PNG or SVG instead of drawing it in the terminal.")
def gantt_command(problem, domain, durations, store, unknown, fmt, resources, schedule, world,
                  estimate_unknown, plans_text, metric, deadline, samples, seed, log_path, out):
    """Gantt chart of plans (fig. 6.1): one lane per robot resource, a bar per action.

    \b
    Examples:
      plev gantt --problem attend_table4
      plev gantt --problem door --plans 1,2 --out door.svg
      plev gantt --problem door --metric quantile:0.95
    """
    if out:
        gantt_mod.output_format(out)
    if deadline is not None:
        sto.make_metric("deadline", deadline)
    log_rows = durations_mod.read_log(log_path) if log_path else None  # rows with file:line
    ev, _, estimated = _evaluate(problem, domain, durations, store, unknown, resources, schedule,
                                 estimate_unknown, world)
    model = load_resources(resources)
    chosen, choice = _choose(ev, metric, deadline, sto.MonteCarlo(samples, seed))
    if plans_text:
        indices = _parse_plans(plans_text, len(ev.plans))
    elif chosen is None:
        raise PlanningError("no plan is eligible (every plan has an action without a duration; --unknown skip)",
                            Loc("--metric", 1, 1))
    else:
        indices = [chosen]
    charts = [_chart(ev, i, model, log_rows) for i in indices]
    if out:
        gantt_mod.save(charts, out)
    if fmt == "json":
        click.echo(json.dumps({"problem": ev.problem, "chosen": chosen,
                               "charts": [_chart_json(c, i, choice) for c, i in zip(charts, indices)],
                               "estimated": [" ".join((op, *args)) for op, args in estimated]}, indent=2))
        return
    console = _console()
    if choice is not None:
        console.print(scores_table(choice, ev))
    if out:
        console.print(f"Gantt chart written to {out}")
        return
    for chart in charts:
        _print_chart(console, chart, max(c.horizon for c in charts), gantt_mod.palette(charts))  # shared axis, colours
    note = estimated_note(ev)
    if note:
        console.print(note)


def _print_chart(console: Console, chart: gantt_mod.Chart, horizon: float | None = None,
                 colours: dict[str, int] | None = None) -> None:
    for line in gantt_mod.render_text(chart, max(40, min(100, console.width - 14)), horizon, colours):
        console.print(line)
    table = Table()
    for col in ("#", "action", "start (s)", "predicted (s)", "measured (s)"):
        table.add_column(col)
    for row in gantt_mod.legend_rows(chart):
        table.add_row(*row)
    console.print(table)
