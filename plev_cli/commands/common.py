"""What every command shares on its way out: how talkative to be, and the one way to print a note, a
warning, an error line (plain text, never rich markup or emoji codes, control characters escaped).
Tables, progress bars (rich) and the durations line are ``commands/output.py``'s, imported only by commands
that print them."""

from __future__ import annotations

import os
import sys
import unicodedata
from collections.abc import Iterator
from contextlib import contextmanager, nullcontext

import click

from plev_cli import api, paths
from plev_cli.errors import PlevError

QUIET, NORMAL, VERBOSE = -1, 0, 1
PIPE_WIDTH = 120  # columns of text written to a file or pipe (commands/output.py's tables too)


def verbosity() -> int:
    """-q → QUIET, default NORMAL, -v → VERBOSE (set on the ``plev`` group, read by any command)."""
    ctx = click.get_current_context(silent=True)
    while ctx is not None:
        if isinstance(ctx.obj, dict) and "verbosity" in ctx.obj:
            level: int = ctx.obj["verbosity"]
            return level
        ctx = ctx.parent
    return NORMAL


@contextmanager
def domain_output(quiet: bool) -> Iterator[None]:
    """Around every command: what domain files print (stderr) is silenced under ``-q``; the planner is
    not imported for it otherwise."""
    with api.domain_output_silenced() if quiet else nullcontext():
        yield


def note(line: str) -> None:
    """Informative only: shown with -v."""
    if verbosity() >= VERBOSE:
        click.echo(escape(line), err=True)


def warn(line: str) -> None:
    """Probably a mistake, but not an error: shown unless -q."""
    if verbosity() > QUIET:
        click.echo(escape(line), err=True)


def note_plan_limit(evaluation: object, plan_limit: int | None) -> None:
    """The line saying ``--plan-limit`` ended the enumeration: the choice is among the plans found."""
    search = getattr(evaluation, "search", None)
    if plan_limit is None or search is None or search.method == "optimise" or search.plans < plan_limit:
        return
    warn(f"plev: note: stopped after {plan_limit:,} plan(s) (--plan-limit); the choice is among those, the list "
         f"may be incomplete")


def note_default_problem(problem: str | None) -> None:
    """With -v: which problem a command without --problem runs."""
    if problem is None:
        note(f"plev: no --problem given; using the shipped '{paths.DEFAULT_PROBLEM}' scenario "
             f"({paths.resolve_problem(paths.DEFAULT_PROBLEM)})")


def warn_resources(line: str | None) -> None:
    """The resource model's fallback warning (``api.resource_warning``), when there is one."""
    if line:
        warn(line)


def wrote(path: object, what: str = "") -> None:
    """The one line for every file a command wrote: ``plev: wrote PATH (what)``, on stderr unless -q."""
    inform(f"plev: wrote {path}" + (f" ({what})" if what else ""))


def inform(line: str) -> None:
    """What a command did besides its output (a file written, where): on stderr unless -q."""
    if verbosity() > QUIET:
        click.echo(escape(line), err=True)


def escape(text: str) -> str:
    """``text`` on one line: control, format and line/paragraph separator characters as escapes."""
    if text.isprintable():   # no character of those categories (each is not printable): nothing to escape
        return text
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


ERROR_LINE_LIMIT = 1_000   # characters of an error line; its start (the position) is always kept


def cap(line: str, limit: int = ERROR_LINE_LIMIT) -> str:
    """``line`` cut to about ``limit`` characters: its start (``file:line:col:`` and the message) and its
    end kept, the middle said in a count."""
    if len(line) <= limit:
        return line
    head, tail = line[:limit * 3 // 4], line[-(limit // 5):]
    return f"{head} … [{len(line) - len(head) - len(tail):,} characters left out] … {tail}"


def print_error(line: str) -> None:
    """The one error line on stderr, printed as it is (no markup, no emoji), escaped, at most about
    ERROR_LINE_LIMIT characters."""
    sys.stderr.write(cap(escape(line)) + "\n")
    sys.stderr.flush()


def terminal_width() -> int:
    """The terminal's width in columns as rich measures it ($COLUMNS first, 80 on a dumb terminal), without
    importing rich (nor shutil, whose ``get_terminal_size`` this is: a start's 6 million instructions)."""
    if os.environ.get("TERM") in ("dumb", "unknown"):
        return 80
    try:
        columns = int(os.environ["COLUMNS"])
    except (KeyError, ValueError):
        columns = 0
    if columns > 0:
        return columns
    try:
        columns = os.get_terminal_size(sys.__stdout__.fileno()).columns  # type: ignore[union-attr]
    except (AttributeError, ValueError, OSError):   # no stdout, closed, detached, not a terminal
        columns = 0
    return columns or 80
