"""``plev plan`` and ``plev evaluate``: the PlEv pipeline on a problem (docs/plev.md).
Parse the options, call the library, print — nothing else."""

from __future__ import annotations

from collections.abc import Sequence

import click

from plev_cli import api
from plev_cli.commands import common, output
from plev_cli.commands.metric_options import deadline_option, metric_option, prune_option, samples_option
from plev_cli.commands.options import (
    F,
    domain_option,
    durations_option,
    estimate_option,
    format_option,
    planning_limits,
    problem_option,
    resources_option,
    schedule_option,
    seed_option,
    store_option,
    unknown_option,
    world_option,
)
from plev_cli.errors import Loc
from plev_cli.render import json as json_doc
from plev_cli.render.explanation import explain_json, explain_text
from plev_cli.render.listing import difference_note, listing, plan_label, sources_note
from plev_cli.render.tables import (
    choices_table,
    distinct_count,
    estimated_note,
    method_text,
    plans_table,
    scores_table,
    search_note,
)

PARALLEL = api.parse_metric("parallel")


def _common(f: F) -> F:
    f = planning_limits(f)
    for option in (seed_option, samples_option, deadline_option, estimate_option, world_option, schedule_option,
                   resources_option, format_option, unknown_option, store_option, durations_option, domain_option,
                   problem_option):
        f = option(f)
    return f


def _run(problem: str | None, domain: str | None, durations: str | None, store: str | None, unknown: api.Unknown,
         resources: str | None, schedule: api.Schedule, world: str | None, estimate_unknown: bool,
         plan_limit: int | None, prune: tuple[api.MetricName, ...] = ()) -> api.Evaluation:
    common.note_default_problem(problem)
    with output.progress("planning and evaluating"):
        ev = api.evaluate(problem, domain=domain, durations=durations, store=store, resources=resources,
                          settings=api.Settings(unknown=unknown, schedule=schedule, prune=prune, plan_limit=plan_limit),
                          geometry=api.world_geometry(world) if estimate_unknown else None)
    common.note_plan_limit(ev, plan_limit)
    common.warn_resources(api.resource_warning(ev, resources))
    return ev


def _print_plan(plan: api.PlanResult, ev: api.Evaluation) -> None:
    click.echo("\n".join(common.escape(line) for line in listing(plan, ev.settings.schedule, numbered=True).split("\n")))
    note = difference_note(plan)
    if note:
        click.echo(note)
    if not ev.eligible(plan):
        click.echo("Not compared: the plan uses actions without a duration (--unknown skip).")


def _print_notes(ev: api.Evaluation, shown: Sequence[api.PlanResult], used: api.DurationsUsed) -> None:
    for note in (sources_note(shown), estimated_note(ev), search_note(ev)):
        if note:
            click.echo(note)
    output.say_durations(used)


@click.command("plan")
@_common
@metric_option
def plan_command(problem: str | None, domain: str | None, durations: str | None, store: str | None, unknown: api.Unknown,
                 fmt: str, resources: str | None, schedule: api.Schedule, world: str | None, estimate_unknown: bool,
                 deadline: float | None, samples: int, seed: int, metric: api.Metric | None, plan_limit: int) -> None:
    """Print every distinct plan, sorted by parallel duration, in the thesis's listing format.

    --metric quantile:Q or deadline:D adds a column scoring every plan; steps, sequential and
    parallel are always shown.

    \b
    Examples:
      plev plan --problem door
      plev plan --problem pepper_mill4 --unknown skip --format json
      plev plan --problem attend_table4 --metric quantile:0.95
    """
    chosen = api.with_deadline(metric, deadline)
    ev = _run(problem, domain, durations, store, unknown, resources, schedule, world, estimate_unknown, plan_limit)
    choice = None if chosen is None or chosen in api.METRICS else api.choose(ev, chosen, samples, seed)
    if fmt == "json":
        doc = json_doc.evaluation_json(ev, choice, chose=False)
        doc["durations"] = api.durations_used(ev, durations, store).to_json()
        click.echo(json_doc.dumps(doc))
        return
    for plan in ev.ranking():
        _print_plan(plan, ev)
        click.echo("")
    output.console().print(plans_table(ev, choice))
    _print_notes(ev, ev.plans, api.durations_used(ev, durations, store))


@click.command("evaluate")
@_common
@metric_option
@prune_option
@click.option("--explain", is_flag=True, help="Also say why the plan wins: its critical path and the actions "
              "that differ from M1's choice and the runner-up.")
def evaluate_command(problem: str | None, domain: str | None, durations: str | None, store: str | None, unknown: api.Unknown,
                     fmt: str, resources: str | None, schedule: api.Schedule, world: str | None, estimate_unknown: bool,
                     deadline: float | None, samples: int, seed: int, metric: api.Metric | None, prune: bool,
                     explain: bool, plan_limit: int) -> None:
    """Choose a plan by a metric; print it as a listing and a table of the metrics' choices.

    \b
    Examples:
      plev evaluate --problem door --metric parallel
      plev evaluate --problem serve_pepper_mill4 --unknown skip --format json
      plev evaluate --problem door --metric quantile:0.95
      plev evaluate --problem door --deadline 60
      plev evaluate --problem tour_tables --estimate-unknown --metric parallel --prune
    """
    chosen = api.with_deadline(metric, deadline) or PARALLEL
    if prune and chosen not in api.METRICS:
        raise api.MetricError("--prune needs --metric steps, sequential or parallel (a deviation-aware metric "
                          "has no lower bound that grows with the plan)", Loc("--prune", 1, 1))
    ev = _run(problem, domain, durations, store, unknown, resources, schedule, world, estimate_unknown, plan_limit,
              (api.deterministic_name(chosen, "plev evaluate"),) if prune else ())
    choice = api.choose(ev, chosen, samples, seed)
    if fmt == "json":
        doc = json_doc.evaluation_json(ev, choice)
        doc["durations"] = api.durations_used(ev, durations, store).to_json()
        if explain:
            doc["explain"] = explain_json(ev, _metric_name(chosen), choice.scores)
        click.echo(json_doc.dumps(doc))
        return
    _print_choice(ev, choice)
    click.echo("")
    out = output.console()
    out.print(choices_table(ev, choice if choice.scores is not None else None))
    if choice.scores is not None:
        out.print(scores_table(choice, ev))
    if explain and choice.index is not None:
        click.echo("\n" + explain_text(ev, _metric_name(chosen), choice.scores))
    _print_notes(ev, [] if choice.index is None else [ev.plans[choice.index]], api.durations_used(ev, durations, store))


def _metric_name(metric: api.Metric) -> str:
    return str(metric)


def _print_choice(ev: api.Evaluation, choice: api.Choice) -> None:
    if choice.index is None:
        click.echo(f"No plan is eligible for {choice.metric.label}: every plan uses an action without a "
                   f"duration (--unknown skip).")
        return
    plan = ev.plans[choice.index]
    how = "" if choice.scores is None else f" ({method_text(choice, choice.index)})"
    click.echo(f"{choice.metric.label} chooses plan {plan_label(plan)} of {distinct_count(ev)}{how}:")
    _print_plan(plan, ev)
