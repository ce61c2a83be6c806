"""What every command shares on its way out: how talkative to be, and the one way to print a
note, a warning or an error line on stderr (plain text, never rich markup or emoji codes)."""

from __future__ import annotations

import click

QUIET, NORMAL, VERBOSE = -1, 0, 1


def verbosity() -> int:
    """-q → QUIET, default NORMAL, -v → VERBOSE (set on the ``plev`` group, read by any command)."""
    ctx = click.get_current_context(silent=True)
    while ctx is not None:
        if isinstance(ctx.obj, dict) and "verbosity" in ctx.obj:
            return ctx.obj["verbosity"]
        ctx = ctx.parent
    return NORMAL


def note(line: str) -> None:
    """Informative only: shown with -v."""
    if verbosity() >= VERBOSE:
        click.echo(line, err=True)


def warn(line: str) -> None:
    """Probably a mistake, but not an error: shown unless -q."""
    if verbosity() > QUIET:
        click.echo(line, err=True)
