"""Rich output for the commands that print tables or show progress: a console that fits the terminal
(``PIPE_WIDTH`` columns in a file or pipe) and a progress bar that only a terminal sees."""

from __future__ import annotations

import contextlib
import os
import sys
import textwrap
from collections.abc import Iterator
from typing import Any

import click
from rich.console import Console, ConsoleOptions, RenderableType
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.segment import Segment

from plev_cli.commands.common import QUIET, escape, note, terminal_width, verbosity

PIPE_WIDTH = 120  # columns for tables written to a file or pipe (no terminal to fit)


class EscapingConsole(Console):
    """A console whose text never carries a control character of its own: a BEL or ESC in a domain's
    symbol (in a tree, a table, a chart) is printed as ``\\x07``/``\\x1b``, as in error lines, not sent to
    the terminal raw (rich's own styling is not text: it is added after this, from the segments' styles)."""

    def render(self, renderable: RenderableType, options: ConsoleOptions | None = None) -> Iterator[Segment]:
        for segment in super().render(renderable, options):
            text = segment.text
            if segment.control is None and not text.isprintable() and text != "\n":
                yield Segment("\n".join(escape(part) for part in text.split("\n")), segment.style)
            else:
                yield segment


def console(err: bool = False) -> Console:
    """Rich output that interprets nothing in the text (no markup, emoji or highlighting) and escapes
    control characters.  On a terminal (or with COLUMNS set) tables fit its width; written to a file or
    pipe they get PIPE_WIDTH columns."""
    stream = sys.stderr if err else sys.stdout
    fits = stream.isatty() or os.environ.get("COLUMNS", "").isdigit()
    return EscapingConsole(file=stream, markup=False, emoji=False, highlight=False, soft_wrap=False,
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


def say_durations(used: Any) -> None:
    """The durations an evaluation used (``api.DurationsUsed``): the line on stdout, the full paths with -v."""
    fits = sys.stdout.isatty() or os.environ.get("COLUMNS", "").isdigit()
    width = terminal_width() if fits else PIPE_WIDTH
    click.echo(textwrap.fill(escape(used.text()), width=max(width, 40), subsequent_indent="  ",
                             break_long_words=False, break_on_hyphens=False))
    note("plev: " + used.text(full=True))
