"""What every command shares on its way out: how talkative to be, and the one way to print a note, a
warning, an error line (plain text, never rich markup or emoji codes, control characters escaped), a
table that fits the terminal, and a progress bar that only a terminal sees."""

from __future__ import annotations

import contextlib
import os
import sys
import unicodedata
from typing import Iterator

import click
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from plev_cli import paths
from plev_cli.errors import PlevError

QUIET, NORMAL, VERBOSE = -1, 0, 1
PIPE_WIDTH = 120  # columns for tables written to a file or pipe (no terminal to fit)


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
        click.echo(escape(line), err=True)


def warn(line: str) -> None:
    """Probably a mistake, but not an error: shown unless -q."""
    if verbosity() > QUIET:
        click.echo(escape(line), err=True)


def note_default_problem(problem: str | None) -> None:
    """With -v: which problem a command without --problem runs."""
    if problem is None:
        note(f"plev: no --problem given; using the shipped '{paths.DEFAULT_PROBLEM}' scenario "
             f"({paths.resolve_problem(paths.DEFAULT_PROBLEM)})")


def inform(line: str) -> None:
    """What a command did besides its output (a file written, where): on stderr unless -q."""
    if verbosity() > QUIET:
        click.echo(escape(line), err=True)


def escape(text: str) -> str:
    """``text`` on one line: control, format and line/paragraph separator characters as escapes."""
    out = []
    for ch in text:
        if unicodedata.category(ch) in ("Cc", "Cf", "Zl", "Zp"):
            out.append(ch.encode("unicode_escape").decode("ascii"))
        else:
            out.append(ch)
    return "".join(out)


def error_text(error: PlevError) -> str:
    """``file:line:col: message`` for a mistake inside a file; ``plev: error: --opt: message`` for one in
    an option (the error's location names the option) or with no location."""
    where = error.loc
    if where is None or where.file == "plev":
        return f"plev: error: {error.message}"
    if where.file.startswith("-"):
        column = f" (column {where.col})" if where.col > 1 else ""
        return f"plev: error: {where.file}{column}: {error.message}"
    return str(error)


def print_error(line: str) -> None:
    """The one error line on stderr, printed as it is (no markup, no emoji), escaped."""
    sys.stderr.write(escape(line) + "\n")
    sys.stderr.flush()


def console(err: bool = False) -> Console:
    """Rich output that interprets nothing in the text (no markup, emoji or highlighting).  On a terminal
    (or with COLUMNS set) tables fit its width; written to a file or pipe they get PIPE_WIDTH columns."""
    stream = sys.stderr if err else sys.stdout
    fits = stream.isatty() or os.environ.get("COLUMNS", "").isdigit()
    return Console(file=stream, markup=False, emoji=False, highlight=False, soft_wrap=False,
                   width=None if fits else PIPE_WIDTH)


@contextlib.contextmanager
def progress(label: str, total: int | None = None) -> Iterator[Progress | None]:
    """A transient progress bar on stderr, only on a terminal and unless -q (None otherwise).  Without a
    ``total`` the bar pulses (work of unknown size, such as enumerating a plan space)."""
    if verbosity() <= QUIET or not sys.stderr.isatty():
        yield None
        return
    bar = Progress(TextColumn("{task.description}"), BarColumn(), TimeElapsedColumn(),
                   console=Console(file=sys.stderr), transient=True)
    with bar:
        bar.add_task(label, total=total)
        yield bar
