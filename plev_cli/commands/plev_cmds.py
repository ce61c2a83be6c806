"""``plev plan`` and ``plev evaluate``: the PlEv pipeline on a problem (docs/plev.md)."""

from __future__ import annotations

import json

import click
from rich.console import Console

from .. import paths
from ..evaluate import METRIC_NAMES, METRICS, SCHEDULE_MODES, Settings, Sources, evaluate_problem
from ..options import (domain_option, durations_option, format_option, metric_option, problem_option,
                       store_option, unknown_option)
from ..render import choices_table, difference_note, evaluation_json, listing, plans_table

resources_option = click.option(
    "--resources", "resources", default=None, type=click.Path(dir_okay=False), metavar="FILE.json",
    help="Robot resource model. Default: durations/resources.json.",
)
schedule_option = click.option(
    "--schedule", "schedule", type=click.Choice(SCHEDULE_MODES), default="nested", show_default=True,
    help="Schedule the parallel metric uses: 'nested' = the thesis's sequential/parallel lists; "
    "'earliest' = every action starts as soon as its predecessors are done (critical path).",
)


def _common(f):
    for option in (schedule_option, resources_option, format_option, unknown_option, store_option,
                   durations_option, domain_option, problem_option):
        f = option(f)
    return f


def _run(problem, domain, durations, store, unknown, resources, schedule):
    if problem is None:
        where = paths.resolve_problem(paths.DEFAULT_PROBLEM)
        click.echo(f"plev: no --problem given; using the shipped '{paths.DEFAULT_PROBLEM}' scenario ({where})",
                   err=True)
    return evaluate_problem(Sources(problem, domain, durations, store, resources),
                            Settings(unknown=unknown, schedule=schedule))


def _console() -> Console:
    return Console(highlight=False, soft_wrap=True)


def _print_plan(plan, ev) -> None:
    click.echo(listing(plan, ev.settings.schedule))
    note = difference_note(plan)
    if note:
        click.echo(note)
    if not ev.eligible(plan):
        click.echo("Not compared: the plan uses actions without a duration (--unknown skip).")


@click.command("plan")
@_common
def plan_command(problem, domain, durations, store, unknown, fmt, resources, schedule):
    """Print every distinct plan, sorted by parallel duration, in the thesis's listing format.

    \b
    Examples:
      plev plan --problem door
      plev plan --problem pepper_mill4 --unknown skip --format json
    """
    ev = _run(problem, domain, durations, store, unknown, resources, schedule)
    if fmt == "json":
        click.echo(json.dumps(evaluation_json(ev), indent=2))
        return
    for plan in ev.ranking():
        _print_plan(plan, ev)
        click.echo("")
    _console().print(plans_table(ev))


def _check_metric(value: str) -> str:
    """steps|sequential|parallel, or M1|M2|M3, any case."""
    name = value.lower()
    aliases = {METRIC_NAMES[m].lower(): m for m in METRICS}
    name = aliases.get(name, name)
    if name not in METRICS:
        raise click.BadParameter(f"{value!r} is not one of {', '.join(METRICS)} (or M1, M2, M3)")
    return name


@click.command("evaluate")
@_common
@metric_option
def evaluate_command(problem, domain, durations, store, unknown, fmt, resources, schedule, metric):
    """Choose a plan by a metric; print it as a listing and a table of the three metrics' choices.

    \b
    Examples:
      plev evaluate --problem door --metric parallel
      plev evaluate --problem serve_pepper_mill4 --unknown skip --format json
    """
    metric = _check_metric(metric)
    ev = _run(problem, domain, durations, store, unknown, resources, schedule)
    if fmt == "json":
        click.echo(json.dumps(evaluation_json(ev, metric), indent=2))
        return
    chosen = ev.chosen(metric)
    if chosen is None:
        click.echo(f"No plan is eligible for {METRIC_NAMES[metric]} ({metric}): every plan uses an action "
                   f"without a duration (--unknown skip).")
    else:
        click.echo(f"{METRIC_NAMES[metric]} ({metric}) chooses plan #{chosen.index + 1} of {len(ev.plans)}:")
        _print_plan(chosen, ev)
    click.echo("")
    _console().print(choices_table(ev))
