"""``plev show``: one plan inside out (decomposition tree, listing, schedule, duration sources)."""

from __future__ import annotations

import json

import click

from plev_cli import api, paths
from plev_cli.commands import common, output
from plev_cli.commands.options import (
    domain_option,
    durations_option,
    format_option,
    problem_option,
    resources_option,
    schedule_option,
    store_option,
    time_limited,
    unknown_option,
)
from plev_cli.render.inside_out import decomposition_tree, schedule_table, show_json, sources_note
from plev_cli.render.listing import listing


@click.command("show")
@time_limited
@problem_option
@click.option("--plan", "number", type=click.IntRange(1), required=True, metavar="N",
              help="The plan's number as plev plan prints it (#1 first, the planner's order of distinct plans).")
@domain_option
@durations_option
@store_option
@unknown_option
@resources_option
@schedule_option
@format_option
def show_command(problem: str | None, number: int, domain: str | None, durations: str | None, store: str | None,
                 unknown: api.Unknown, resources: str | None, schedule: api.Schedule, fmt: str) -> None:
    """Show one plan: how the planner decomposed the tasks into it (task → method and branch →
    subtasks), its listing, its schedule, and where each duration came from.

    \b
    Examples:
      plev show --problem door --plan 8
      plev show --problem attend_table4 --plan 2 --schedule earliest
      plev show --problem door --plan 8 --format json
    """
    shown = api.show(problem, number, domain=domain, durations=durations, store=store, resources=resources,
                     settings=api.Settings(unknown=unknown, schedule=schedule))
    ev, plan, roots, model = shown.evaluation, shown.plan, shown.roots, shown.model
    common.warn_resources(api.resource_warning(ev, resources))
    if fmt == "json":
        doc = show_json(ev.problem, plan, schedule, roots)
        doc["durations"] = api.durations_used(ev, durations, store).to_json()
        click.echo(json.dumps(doc, indent=2))
        return
    console = output.console()
    console.print(decomposition_tree(ev.problem, plan, roots))
    click.echo("")
    click.echo("\n".join(common.escape(line) for line in listing(plan, schedule).split("\n")))
    click.echo("")
    console.print(schedule_table(plan, schedule, model.holds, model.resources))
    inputs = {"csv": str(durations or paths.DEFAULT_DURATIONS), **({"store": store} if store else {})}
    click.echo(sources_note(plan, inputs))
    output.say_durations(api.durations_used(ev, durations, store))
