"""``plev plan`` and ``plev evaluate``: the PlEv pipeline on a problem (docs/plev.md)."""

from __future__ import annotations

import json

import click
from rich.console import Console

from plev_cli.evaluator import estimate as est_mod
from plev_cli import paths
from plev_cli.analysis import stochastic as sto
from plev_cli.errors import Loc
from plev_cli.evaluator.evaluate import METRIC_NAMES, METRICS, Evaluation, Settings
from plev_cli.evaluator.pipeline import Sources, evaluate_problem
from plev_cli.commands.options import (any_metric_option, deadline_option, domain_option, durations_option, estimate_option,
                       format_option, problem_option, prune_option, resources_option, samples_option,
                       schedule_option, seed_option, store_option, unknown_option, world_option)
from plev_cli.render.explain import explain_json, explain_text
from plev_cli.render.tables import (choices_table, difference_note, estimated_note, evaluation_json, listing, method_text,
                      plan_label, plans_table, scores_table, search_note)

DEFAULT_WORLD = paths.ROOT / "sim" / "world.json"


def _common(f):
    for option in (seed_option, samples_option, deadline_option, estimate_option, world_option, schedule_option,
                   resources_option, format_option, unknown_option, store_option, durations_option, domain_option,
                   problem_option):
        f = option(f)
    return f


def world_geometry(path) -> est_mod.Geometry:
    """The world description for drive estimates (``--world``, default sim/world.json)."""
    return est_mod.load_geometry(path if path is not None else DEFAULT_WORLD)


def resolve_metric(text: str | None, deadline: float | None) -> tuple[str | None, sto.StochasticMetric | None]:
    """``--metric``/``--deadline`` → (steps|sequential|parallel, None) or (None, a deviation-aware metric).
    M1, M2, M3 are aliases; any case.  ``--deadline D`` wins over ``--metric``."""
    if deadline is not None:
        return None, sto.make_metric("deadline", deadline)
    if text is None:
        return None, None
    stochastic = sto.parse_metric(text)
    if stochastic is not None:
        return None, stochastic
    name = text.lower()
    name = {METRIC_NAMES[m].lower(): m for m in METRICS}.get(name, name)
    if name not in METRICS:
        raise sto.MetricError(f"{text!r} is not one of {', '.join(METRICS)} (or M1, M2, M3), quantile:Q or "
                              "deadline:D", Loc("--metric", 1, 1))
    return name, None


def _run(problem, domain, durations, store, unknown, resources, schedule, world, estimate_unknown,
         prune: tuple[str, ...] = ()) -> Evaluation:
    if problem is None:
        where = paths.resolve_problem(paths.DEFAULT_PROBLEM)
        click.echo(f"plev: no --problem given; using the shipped '{paths.DEFAULT_PROBLEM}' scenario ({where})",
                   err=True)
    return evaluate_problem(Sources(problem, domain, durations, store, resources),
                            Settings(unknown=unknown, schedule=schedule, prune=prune),
                            world=world_geometry(world) if estimate_unknown else None)


def _score(ev: Evaluation, metric: sto.StochasticMetric | None, samples: int, seed: int):
    if metric is None:
        return None
    return sto.choose_plan(ev.plans, metric, sto.MonteCarlo(samples, seed), ev.settings.schedule, ev.eligible)


def _console(wide: bool = False) -> Console:
    """Rich output; ``wide``: at least 100 columns (the tables with a deviation-aware column)."""
    console = Console(highlight=False, soft_wrap=True)
    return Console(highlight=False, soft_wrap=True, width=max(console.width, 100)) if wide else console


def _print_plan(plan, ev) -> None:
    click.echo(listing(plan, ev.settings.schedule))
    note = difference_note(plan)
    if note:
        click.echo(note)
    if not ev.eligible(plan):
        click.echo("Not compared: the plan uses actions without a duration (--unknown skip).")


def _print_notes(ev: Evaluation) -> None:
    for note in (estimated_note(ev), search_note(ev)):
        if note:
            click.echo(note)


@click.command("plan")
@_common
@click.option("--metric", "metric", default=None, metavar="quantile:Q|deadline:D",
              help="Also score every plan by a deviation-aware metric (a column in the table).")
def plan_command(problem, domain, durations, store, unknown, fmt, resources, schedule, world, estimate_unknown,
                 deadline, samples, seed, metric):
    """Print every distinct plan, sorted by parallel duration, in the thesis's listing format.

    \b
    Examples:
      plev plan --problem door
      plev plan --problem pepper_mill4 --unknown skip --format json
      plev plan --problem attend_table4 --metric quantile:0.95
    """
    det, stochastic = resolve_metric(metric, deadline)
    if det is not None:
        raise sto.MetricError(f"plev plan shows every plan with all three metrics; --metric takes quantile:Q "
                              f"or deadline:D here, not {metric!r}", Loc("--metric", 1, 1))
    ev = _run(problem, domain, durations, store, unknown, resources, schedule, world, estimate_unknown)
    choice = _score(ev, stochastic, samples, seed)
    if fmt == "json":
        click.echo(json.dumps(evaluation_json(ev, None, choice), indent=2))
        return
    for plan in ev.ranking():
        _print_plan(plan, ev)
        click.echo("")
    _console(choice is not None).print(plans_table(ev, choice))
    _print_notes(ev)


@click.command("evaluate")
@_common
@any_metric_option
@prune_option
@click.option("--explain", is_flag=True, help="Also say why the plan wins: its critical path and the actions "
              "that differ from M1's choice and the runner-up.")
def evaluate_command(problem, domain, durations, store, unknown, fmt, resources, schedule, world, estimate_unknown,
                     deadline, samples, seed, metric, prune, explain):
    """Choose a plan by a metric; print it as a listing and a table of the metrics' choices.

    \b
    Examples:
      plev evaluate --problem door --metric parallel
      plev evaluate --problem serve_pepper_mill4 --unknown skip --format json
      plev evaluate --problem door --metric quantile:0.95
      plev evaluate --problem tour_tables --estimate-unknown --metric parallel --prune
    """
    det, stochastic = resolve_metric(metric, deadline)
    if prune and det is None:
        raise sto.MetricError("--prune needs --metric steps, sequential or parallel (a deviation-aware metric "
                              "has no lower bound that grows with the plan)", Loc("--prune", 1, 1))
    ev = _run(problem, domain, durations, store, unknown, resources, schedule, world, estimate_unknown,
              (det,) if prune else ())
    choice = _score(ev, stochastic, samples, seed)
    name = det if det is not None else stochastic.name
    if fmt == "json":
        doc = evaluation_json(ev, name, choice)
        click.echo(json.dumps(doc | ({"explain": explain_json(ev, name, choice)} if explain else {}), indent=2))
        return
    index = ev.choices[det] if choice is None else choice.index
    label = f"{METRIC_NAMES[det]} ({det})" if det is not None else stochastic.name
    if index is None:
        click.echo(f"No plan is eligible for {label}: every plan uses an action without a duration "
                   f"(--unknown skip).")
    else:
        how = "" if choice is None else f" ({method_text(choice, index)})"
        of = len(ev.plans) if ev.search is None or ev.search.method == "exhaustive" else ev.search.distinct or "?"
        click.echo(f"{label} chooses plan {plan_label(ev.plans[index])} of {of}{how}:")
        _print_plan(ev.plans[index], ev)
    click.echo("")
    console = _console(choice is not None or prune)
    console.print(choices_table(ev, choice))
    if choice is not None:
        console.print(scores_table(choice, ev))
    if explain and index is not None:
        click.echo("\n" + explain_text(ev, name, choice))
    _print_notes(ev)
