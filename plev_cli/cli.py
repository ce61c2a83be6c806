"""The thin command-line layer: a click group, one error console, the command registry."""

from __future__ import annotations

import sys

import click
from rich.console import Console

from plev_cli import __version__
from plev_cli.commands import load_commands
from plev_cli.commands.common import NORMAL, QUIET, VERBOSE
from plev_cli.errors import PlevError

err_console = Console(stderr=True, highlight=False, soft_wrap=True)


class PlevGroup(click.Group):
    """Turns every user error into one line on stderr and exit status 2."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except PlevError as e:
            err_console.print(str(e), markup=False)
            sys.exit(2)
        except BrokenPipeError:
            sys.exit(0)


@click.group(cls=PlevGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="plev")
@click.option("-v", "--verbose", "verbose", is_flag=True, help="Also print notes (ignored forms, limits, sources).")
@click.option("-q", "--quiet", "quiet", is_flag=True, help="Print nothing on stderr but errors.")
@click.pass_context
def main(ctx, verbose, quiet):
    """plev — the Plan Evaluator: choose the plan that finishes soonest.

    \b
    Examples:
      plev plan --problem door
      plev evaluate --problem door --metric parallel
      plev find-plans shop2_domains/basic.lisp shop2_domains/basic.lisp --which all
    """
    if verbose and quiet:
        raise click.UsageError("-v and -q exclude each other")
    ctx.obj = {"verbosity": VERBOSE if verbose else QUIET if quiet else NORMAL}


for _command in load_commands():
    main.add_command(_command)
