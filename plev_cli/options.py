"""Click options defined once and reused by every command (pip-tools style)."""

from __future__ import annotations

import click

from . import paths

problem_option = click.option(
    "--problem", "problem", default=None, metavar="NAME|PATH",
    help=f"Problem name in problems/ (e.g. door) or a path to a problem file. "
    f"Default: the shipped '{paths.DEFAULT_PROBLEM}' scenario.",
)
domain_option = click.option(
    "--domain", "domain", default=None, type=click.Path(dir_okay=False), metavar="FILE",
    help="SHOP2 domain file. Default: shop2_domains/race_restaurant.lisp.",
)
durations_option = click.option(
    "--durations", "durations", default=None, type=click.Path(dir_okay=False), metavar="FILE.csv",
    help="Durations CSV (operator,arguments,mean,std,n). Default: durations/thesis.csv.",
)
store_option = click.option(
    "--store", "store", default=None, type=click.Path(dir_okay=False), metavar="PATH",
    help="TXX experience store (SQLite). When given, its durations are used instead of --durations.",
)
unknown_option = click.option(
    "--unknown", "unknown", type=click.Choice(["zero", "skip"]), default="zero", show_default=True,
    help="Actions without a duration: 'zero' costs them 0 so they get explored (the thesis's rule); "
    "'skip' compares only plans whose actions all have durations.",
)
format_option = click.option(
    "--format", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True,
    help="text for people, json for scripts.",
)
metric_option = click.option(
    "--metric", "metric", default="parallel", show_default=True, metavar="METRIC",
    help="steps (M1, SHOP2's choice), sequential (M2) or parallel (M3).",
)
seed_option = click.option("--seed", "seed", type=int, default=0, show_default=True, help="Random seed.")
