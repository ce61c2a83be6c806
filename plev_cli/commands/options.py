"""Click options defined once and reused by every command (pip-tools style)."""

from __future__ import annotations

import click

from plev_cli import paths
from plev_cli.analysis.stochastic import DEFAULT_SAMPLES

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
    "--durations", "durations", default=None, type=click.Path(dir_okay=False), metavar="FILE.csv|none",
    help="Durations CSV (operator,arguments,mean,std,n): the prior for actions the store has not seen. "
    "Default: the thesis's durations/thesis.csv; 'none': no prior (docs/txx.md).",
)
store_option = click.option(
    "--store", "store", default=None, type=click.Path(dir_okay=False), metavar="PATH",
    help="TXX experience store (SQLite); its learned durations win over --durations. Default: $PLEV_STORE, "
    "else experience.sqlite in your data directory (~/.local/share/plev on Linux).",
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
resources_option = click.option(
    "--resources", "resources", default=None, type=click.Path(dir_okay=False), metavar="FILE.json",
    help="Robot resource model. Default: durations/resources.json.",
)
schedule_option = click.option(
    "--schedule", "schedule", type=click.Choice(["nested", "earliest"]), default="nested", show_default=True,
    help="Schedule the parallel metric uses: 'nested' = the thesis's sequential/parallel lists; "
    "'earliest' = every action starts as soon as its predecessors are done (critical path).",
)
world_option = click.option(
    "--world", "world", default=None, type=click.Path(dir_okay=False), metavar="FILE.json",
    help="World description (areas with poses, doors; sim/world.json's format). Default: sim/world.json.",
)
estimate_option = click.option(
    "--estimate-unknown", "estimate_unknown", is_flag=True,
    help="Estimate unknown !MOVE_BASE* drives from their path length in --world and a per-speed "
    "regression over the known drives (flagged 'estimated') instead of costing them 0.",
)
deadline_option = click.option(
    "--deadline", "deadline", type=float, default=None, metavar="SECONDS",
    help="Same as --metric deadline:SECONDS (the plan most likely to finish within SECONDS).",
)
samples_option = click.option(
    "--samples", "samples", type=click.IntRange(100, 10_000_000), default=DEFAULT_SAMPLES, show_default=True,
    help="Monte-Carlo samples where a deviation-aware metric has no closed form.",
)
any_metric_option = click.option(
    "--metric", "metric", default="parallel", show_default=True, metavar="METRIC",
    help="steps (M1, SHOP2's choice), sequential (M2), parallel (M3), quantile:Q (the smallest Q-quantile of "
    "the parallel duration, durations normal with the TXX mean and std) or deadline:D (the plan most likely "
    "to finish within D s).",
)
prune_option = click.option(
    "--prune", "prune", is_flag=True,
    help="Branch and bound for --metric (steps, sequential or parallel): cut every partial plan whose lower "
    "bound cannot beat the best plan found so far. Same choice as the exhaustive search, fewer plans "
    "explored; only the plans the search kept are listed, and the other metrics' choices are not computed.",
)
