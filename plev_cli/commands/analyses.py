"""``plev sensitivity`` and ``plev gantt``: beyond the thesis (docs/beyond.md).
Parse the options, call the library, print — nothing else."""

from __future__ import annotations

import click

from plev_cli import api
from plev_cli.commands import common, output
from plev_cli.commands.metric_options import METRIC, deadline_option, metric_option, samples_option
from plev_cli.commands.options import (
    F,
    domain_option,
    durations_option,
    estimate_option,
    format_option,
    out_option,
    planning_limits,
    problem_option,
    resources_option,
    schedule_option,
    seed_option,
    store_option,
    unknown_option,
    world_option,
)
from plev_cli.errors import Loc, PlanningError
from plev_cli.render import gantt as gantt_text
from plev_cli.render import json as json_doc
from plev_cli.render.tables import analysis_heading, envelope_tables, estimated_note, gantt_legend, scores_table

PARALLEL = api.parse_metric("parallel")


def _common(f: F) -> F:
    f = planning_limits(f)
    for option in (estimate_option, world_option, schedule_option, resources_option, format_option,
                   unknown_option, store_option, durations_option, domain_option, problem_option):
        f = option(f)
    return f


def _evaluate(problem: str | None, domain: str | None, durations: str | None, store: str | None, unknown: api.Unknown,
              resources: str | None, schedule: api.Schedule, estimate_unknown: bool, world: str | None,
              plan_limit: int | None) -> api.Evaluation:
    """The evaluated plans, with drive estimates when asked."""
    common.note_default_problem(problem)
    with output.progress("planning and evaluating"):
        ev = api.evaluate(problem, domain=domain, durations=durations, store=store, resources=resources,
                          settings=api.Settings(unknown=unknown, schedule=schedule, plan_limit=plan_limit),
                          geometry=api.world_geometry(world) if estimate_unknown else None)
    common.note_plan_limit(ev, plan_limit)
    common.warn_resources(api.resource_warning(ev, resources))
    return ev


def _note_estimates(ev: api.Evaluation) -> None:
    line = estimated_note(ev)
    if line:
        click.echo(line)


# --------------------------------------------------------------------------- plev sensitivity


@click.command("sensitivity")
@_common
@click.option("--vary", "vary", required=True, metavar="SPEC",
              help="What varies: '[shift:]PATTERN' adds x seconds to the matched actions; "
              "'PATTERN - REFERENCE' makes each matched action last as long as its twin under REFERENCE "
              "plus x (e.g. the slow − fast difference); 'length:PATTERN' makes the matched drives x metres "
              "long under a per-speed linear driving model fitted to the known drives (--fit, --world). "
              "A PATTERN is an operator and argument patterns with * wildcards; missing trailing "
              "arguments match anything.")
@click.option("--metric", "metrics", multiple=True, type=METRIC, metavar="METRIC",
              help="steps (M1), sequential (M2) or parallel (M3); repeat for several. Default: all three.")
@click.option("--range", "range_text", default=None, metavar="LO:HI",
              help="Restrict x (either side may be empty). Default: where every varied duration is ≥ 0.")
@click.option("--fit", "fit_pattern", default=None, metavar="PATTERN",
              help="length mode: the known drives the driving model is fitted to. Default: the --vary drives.")
@out_option("png|svg", "duration against x (figures 7.1, 7.2, 7.4), switch points marked,")
def sensitivity_command(problem: str | None, domain: str | None, durations: str | None, store: str | None,
                        unknown: api.Unknown, fmt: str, resources: str | None, schedule: api.Schedule, world: str | None,
                        estimate_unknown: bool, vary: str, metrics: tuple[api.Metric, ...], range_text: str | None,
                        fit_pattern: str | None, out: str | None, plan_limit: int) -> None:
    """Exact switch points: where each metric's choice changes as one quantity varies.

    Plan durations are linear (sequential) or piecewise linear (parallel) in x, so the switch
    points come exactly from the lower envelope of these functions — no sampling, no regression.

    \b
    Examples:
      plev sensitivity --problem attend_table4 --vary '!MOVE_BASE_PARAM * SLOW - !MOVE_BASE_PARAM * FAST'
      plev sensitivity --problem pepper_mill4 --vary '!MOVE_BASE_PARAM * SLOW - !MOVE_BASE_PARAM * FAST' \\
          --unknown skip --out pepper.png
      plev sensitivity --problem door --vary 'length:!MOVE_BASE_PARAM NEARAREADOOR*HALLWAY * PREMANIPULATIONAREAEASTCOUNTER2'
    """
    names = [api.deterministic_name(m, "plev sensitivity") for m in metrics]
    spec = api.parse_vary(vary)
    bounds = api.parse_range(range_text) if range_text else (None, None)
    if out:
        api.output_format(out, "--out")
    ev = _evaluate(problem, domain, durations, store, unknown, resources, schedule, estimate_unknown, world,
                   plan_limit)
    a = api.sensitivity(ev, spec, metrics=tuple(dict.fromkeys(names)) or api.METRICS, bounds=bounds, world=world,
                        fit=fit_pattern)
    if out:
        api.sensitivity_plot(a, ev, out)
    if fmt == "json":
        doc = json_doc.analysis_json(a, ev)
        doc["durations"] = api.durations_used(ev, durations, store).to_json()
        click.echo(json_doc.dumps(doc))
        return
    console = output.console()
    console.print(analysis_heading(a))
    for table in envelope_tables(a, ev):
        console.print(table)
    _note_estimates(ev)
    output.say_durations(api.durations_used(ev, durations, store))
    if out:
        common.wrote(out, "switch-point plot")


# --------------------------------------------------------------------------- plev gantt


@click.command("gantt")
@_common
@click.option("--plans", "plans_text", default=None, metavar="N,M,...",
              help="Plan numbers as plev plan prints them (#1 first). Default: the plan --metric chooses.")
@metric_option
@deadline_option
@samples_option
@seed_option
@click.option("--log", "log_path", default=None, type=click.Path(dir_okay=False), metavar="FILE.csv",
              help="Execution log (plev txx import format): draw measured durations below the predicted ones.")
@out_option("png|svg", "the chart instead of drawing it in the terminal;")
def gantt_command(problem: str | None, domain: str | None, durations: str | None, store: str | None, unknown: api.Unknown,
                  fmt: str, resources: str | None, schedule: api.Schedule, world: str | None, estimate_unknown: bool,
                  plans_text: str | None, metric: api.Metric | None, deadline: float | None, samples: int, seed: int,
                  log_path: str | None, out: str | None, plan_limit: int) -> None:
    """Gantt chart of plans (fig. 6.1): one lane per robot resource, a bar per action.

    \b
    Examples:
      plev gantt --problem attend_table4
      plev gantt --problem door --plans 1,2 --out door.svg
      plev gantt --problem door --metric quantile:0.95
    """
    if out:
        api.output_format(out, "--out")
    chosen_metric = api.with_deadline(metric, deadline) or PARALLEL
    log_rows = api.read_log(log_path) if log_path else None  # rows with file:line
    ev = _evaluate(problem, domain, durations, store, unknown, resources, schedule, estimate_unknown, world,
                   plan_limit)
    choice = api.choose(ev, chosen_metric, samples, seed)
    if plans_text:
        indices = api.plan_numbers(plans_text, ev)
    elif choice.index is None:
        raise PlanningError("no plan is eligible (every plan has an action without a duration; --unknown skip)",
                            Loc("--metric", 1, 1))
    else:
        indices = [choice.index]
    drawn = api.gantt(ev, indices, resources=resources, log=log_rows)
    if out:
        api.save_gantt([c for _, c in drawn], out)
    if fmt == "json":
        doc = json_doc.gantt_json(ev, drawn, choice.index, choice)
        doc["durations"] = api.durations_used(ev, durations, store).to_json()
        click.echo(json_doc.dumps(doc))
        return
    console = output.console()
    if choice.scores is not None:
        console.print(scores_table(choice, ev))
    if out:
        output.say_durations(api.durations_used(ev, durations, store))
        common.wrote(out, "Gantt chart")
        return
    horizon = max(chart.horizon for _, chart in drawn)            # one time axis for every panel
    colours = gantt_text.palette([chart for _, chart in drawn])    # an action keeps its colour across panels
    for _, chart in drawn:
        for line in gantt_text.render_text(chart, max(40, min(100, console.width - 14)), horizon, colours):
            console.print(line)
        console.print(gantt_legend(chart))
    _note_estimates(ev)
    output.say_durations(api.durations_used(ev, durations, store))

