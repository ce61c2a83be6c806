"""Click options defined once and reused by every command (pip-tools style): one vocabulary.

``--out PATH`` names every file a command writes (its format from the suffix); ``--format text|json``
every output a script may read.  The options of commands that choose a plan (``--metric``,
``--deadline``, ``--samples``, ``--prune``) are ``metric_options.py``'s: they read the evaluator's
defaults, which ``plev find-plans`` and ``plev problems`` never load.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from contextlib import AbstractContextManager
from typing import Any, TypeVar

import click

from plev_cli import clock, paths

F = TypeVar("F", bound=Callable[..., Any])


problem_option = click.option(
    "--problem", "problem", default=None, metavar="NAME|PATH",
    help=f"A shipped problem (plev problems lists them, e.g. door) or a path to a problem file. "
    f"Default: the shipped '{paths.DEFAULT_PROBLEM}' scenario.",
)
domain_option = click.option(
    "--domain", "domain", default=None, type=click.Path(dir_okay=False), metavar="NAME|PATH",
    help="SHOP2 domain: a shipped one (race_restaurant, basic) or a file. Default: race_restaurant.",
)
durations_option = click.option(
    "--durations", "durations", default=None, type=click.Path(dir_okay=False), metavar="FILE.csv|none",
    help="Durations CSV (operator,arguments,mean,std,n): the prior for actions the store has not seen. "
    "Default: the thesis's durations/thesis.csv; 'none': no prior (`plev docs txx`).",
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
seed_option = click.option("--seed", "seed", type=int, default=0, show_default=True, help="Random seed.")
resources_option = click.option(
    "--resources", "resources", default=None, type=click.Path(dir_okay=False), metavar="FILE.json",
    help="Robot resource model. Default: the shipped resources.json.",
)
schedule_option = click.option(
    "--schedule", "schedule", type=click.Choice(["nested", "earliest"]), default="nested", show_default=True,
    help="Schedule the parallel metric uses: 'nested' = the thesis's sequential/parallel lists; "
    "'earliest' = every action starts as soon as its predecessors are done (critical path).",
)
world_option = click.option(
    "--world", "world", default=None, type=click.Path(dir_okay=False), metavar="FILE.json",
    help="World description (areas with poses, doors; sim/world.json's format). Default: the shipped world.",
)
estimate_option = click.option(
    "--estimate-unknown", "estimate_unknown", is_flag=True,
    help="Estimate unknown !MOVE_BASE* drives from their path length in --world and a per-speed "
    "regression over the known drives (flagged 'estimated') instead of costing them 0.",
)
def out_option(formats: str, what: str) -> Callable[[F], F]:
    """``--out PATH``: the one name for a file a command writes; ``formats`` e.g. ``png|svg``."""
    return click.option("--out", "out", default=None, type=click.Path(dir_okay=False),
                        metavar=f"FILE.{formats}", help=f"Write {what} to FILE (format from its suffix: {formats}).")



# --------------------------------------------------------------------------- limits of commands that plan

DEFAULT_TIME_LIMIT = 60.0     # seconds a command that plans may take by default (reading and loading included)
DEFAULT_PLAN_LIMIT = 10_000   # plans a command that enumerates plans evaluates by default (find-plans' --which all)


class Seconds(click.ParamType[float, object]):
    """A finite number of seconds greater than 0 (``nan``, ``inf``, 0 and negatives are refused)."""

    name = "seconds"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        if isinstance(value, float):
            seconds = value
        else:
            try:
                seconds = float(str(value).strip())
            except ValueError:
                self.fail(f"{value!r} is not a number of seconds", param, ctx)
        if not math.isfinite(seconds) or seconds <= 0:
            self.fail(f"{value} is not a finite number of seconds greater than 0", param, ctx)
        return seconds


SECONDS = Seconds()


class FiniteRange(click.FloatRange):
    """click's FloatRange without its gap: ``nan`` compares false with both bounds and got through."""

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        number = super().convert(value, param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value} is not a finite number", param, ctx)
        return number


def time_limit_option(default: float | None) -> Callable[[F], F]:
    """``--time-limit SECONDS``: the one definition, for every command that plans."""
    said = f" Default: {default:g} s (a domain that runs away ends there, with one line saying so)." \
        if default is not None else ""
    return click.option("--time-limit", "time_limit", type=SECONDS, default=default, metavar="SECONDS",
                        help=f"Stop after this many seconds, reading and loading the files included.{said}")


def plan_limit_option(default: int | None, what: str = "Evaluate at most this many plans") -> Callable[[F], F]:
    """``--plan-limit N``: the one definition, for every command that plans."""
    said = f" Default: {default:,} (the output then says the list is incomplete)." if default is not None else ""
    return click.option("--plan-limit", "plan_limit", type=click.IntRange(min=1), default=default, metavar="N",
                        help=f"{what}.{said}")


def stop_after(seconds: float | None, grace: float = 0.0) -> AbstractContextManager[None]:
    """Run the block under ``--time-limit``: past ``seconds`` (+ ``grace``) the cooperative checks of
    reading, loading, planning and evaluating end it with LimitReached (:mod:`plev_cli.clock`; a
    watchdog ends the process with the same line should none be reached).  A no-op without a limit."""
    return clock.time_limit(seconds, grace)


def time_limited(f: F) -> F:
    """``--time-limit`` alone (default DEFAULT_TIME_LIMIT), enforced around the whole command."""
    @functools.wraps(f)
    def limited(*args: Any, time_limit: float, **kwargs: Any) -> Any:
        with stop_after(time_limit):
            return f(*args, **kwargs)
    return time_limit_option(DEFAULT_TIME_LIMIT)(limited)  # type: ignore[return-value]


def planning_limits(f: F) -> F:
    """``--time-limit`` (default DEFAULT_TIME_LIMIT, enforced around the whole command) and ``--plan-limit``
    (default DEFAULT_PLAN_LIMIT, passed on to the command) for a command that plans and evaluates."""
    @functools.wraps(f)
    def limited(*args: Any, time_limit: float, **kwargs: Any) -> Any:
        with stop_after(time_limit):
            return f(*args, **kwargs)
    return plan_limit_option(DEFAULT_PLAN_LIMIT)(time_limit_option(DEFAULT_TIME_LIMIT)(limited))  # type: ignore[return-value]

