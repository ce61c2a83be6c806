"""``plev init`` and ``plev check``: declare your own robot (templates of a resource model and a durations
CSV for every operator of your domain) and check what you declared against the domain."""

from __future__ import annotations

import json
import sys

import click

from plev_cli import api
from plev_cli.commands import common
from plev_cli.commands.options import format_option

_domain_option = click.option("--domain", "domain", required=True, metavar="NAME|PATH",
                              help="Your SHOP2 domain (a file), or a shipped one (race_restaurant, basic).")
_problem_option = click.option("--problem", "problem", default=None, metavar="NAME|PATH",
                               help="A problem of the domain: its plans' ground actions get rows of their own.")


@click.command("init")
@_domain_option
@_problem_option
@click.option("--resources", "resources", default="resources.json", show_default=True,
              type=click.Path(dir_okay=False), metavar="FILE.json", help="Where to write the resource-model template.")
@click.option("--durations", "durations", default="durations.csv", show_default=True,
              type=click.Path(dir_okay=False), metavar="FILE.csv", help="Where to write the durations template.")
@click.option("--force", is_flag=True, help="Overwrite the files if they exist.")
def init_command(domain: str, problem: str | None, resources: str, durations: str, force: bool) -> None:
    """Write a resource-model template and a durations CSV template for every operator of a domain.

    The resource model lists every operator holding every resource (no parallelism) for you to
    narrow down; the durations CSV has a row per operator with its arguments as wildcards (*), and
    with --problem a row per ground action of the problem's plans, the means empty for you to fill
    in. Then `plev check` says what is still missing.

    \b
    Examples:
      plev init --domain basic
      plev init --domain race_restaurant --problem door --resources pr2.json --durations pr2.csv
    """
    done = api.init_robot(domain, problem, resources=resources, durations=durations, force=force)
    common.inform(f"plev: wrote {done.resources} (resource model, {done.operators} operators)")
    ground = f", {done.actions} ground actions" if done.actions else ""
    common.inform(f"plev: wrote {done.durations} (durations template, {done.operators} operators{ground})")


@click.command("check")
@_domain_option
@_problem_option
@click.option("--durations", "durations", default=None, type=click.Path(dir_okay=False), metavar="FILE.csv",
              help="The durations CSV to check.")
@click.option("--resources", "resources", default=None, type=click.Path(dir_okay=False), metavar="FILE.json",
              help="The resource model to check.")
@format_option
def check_command(domain: str, problem: str | None, durations: str | None, resources: str | None, fmt: str) -> None:
    """Check a durations CSV and a resource model against a domain: per operator, a duration and resources?

    Reports every operator of the domain with how many duration rows it has and the resources it
    holds, and every mismatch: operators the domain does not have, rows with the wrong number of
    arguments, and with --problem the ground actions of its plans that no row prices. Exits with
    status 2 when something is missing.

    \b
    Examples:
      plev check --domain basic --durations durations.csv --resources resources.json
      plev check --domain race_restaurant --problem door --durations durations.csv --resources resources.json
    """
    if durations is None and resources is None:
        raise click.UsageError("give --durations, --resources or both: what to check")
    found = api.check_robot(domain, problem, durations=durations, resources=resources)
    if fmt == "json":
        click.echo(json.dumps(_check_json(found, durations, resources), indent=2))
    else:
        _print_check(found, durations, resources)
    if not found.ok:
        missing = sum(1 for c in found.operators if _missing(c, durations, resources))
        common.print_error(f"plev: error: {missing} operator(s) incomplete, {len(found.mismatches)} mismatch(es), "
                           f"{len(found.unpriced)} ground action(s) without a duration")
        sys.exit(2)


def _missing(c: api.OperatorCheck, durations: str | None, resources: str | None) -> tuple[str, ...]:
    """What is missing of what was given to check."""
    return tuple(m for m in c.missing if (m == "duration" and durations) or (m == "resources" and resources))


def _print_check(found: api.RobotCheck, durations: str | None, resources: str | None) -> None:
    given = " and ".join(x for x in (durations, resources) if x)
    click.echo(f"{given} against {found.domain}: {len(found.operators)} operators")
    width = max([len(c.operator.name) for c in found.operators] + [8])
    click.echo(f"  {'operator':<{width}}  args  {'durations':<18}  resources")
    for c in found.operators:
        rows = "-" if not durations else str(c.durations) if c.durations else "MISSING"
        if c.unfilled and durations:
            rows += f" ({c.unfilled} empty)"
        held = "-" if not resources else c.resources if c.resources is not None else "MISSING"
        click.echo(f"  {c.operator.name:<{width}}  {c.operator.arity:>4}  {rows:<18}  {held}")
    for line in found.mismatches:
        click.echo(common.escape(line))
    for action in found.unpriced:
        click.echo(f"no duration for ({action}), an action of the problem's plans")
    if found.ok:
        click.echo("ok: every operator has a duration and resources")


def _check_json(found: api.RobotCheck, durations: str | None, resources: str | None) -> dict[str, object]:
    return {"domain": found.domain, "durations": durations, "resources": resources, "ok": found.ok,
            "operators": [{"operator": c.operator.name, "arity": c.operator.arity, "durations": c.durations,
                           "unfilled": c.unfilled, "resources": c.resources,
                           "missing": list(_missing(c, durations, resources))} for c in found.operators],
            "mismatches": list(found.mismatches), "unpriced": list(found.unpriced)}
