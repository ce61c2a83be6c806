"""``plev problems``: the shipped problems, one line each.  Parse, call the library, print."""

from __future__ import annotations

import sys

import click

from plev_cli.analysis.catalogue import shipped_problems
from plev_cli.commands import common
from plev_cli.commands.options import format_option
from plev_cli.render import json as json_doc


@click.command("problems")
@format_option
def problems_command(fmt):
    """List the shipped problems (the names --problem takes) with a one-line description each.

    \b
    Examples:
      plev problems
      plev problems --format json
    """
    problems = shipped_problems()
    if fmt == "json":
        click.echo(json_doc.dumps({"problems": [p.to_json() for p in problems]}))
        return
    width = max((len(p.name) for p in problems), default=0)
    wrap = common.console().width if sys.stdout.isatty() else None  # files and pipes: one line each
    for p in problems:
        line = f"{p.name:<{width}}  {p.description}"
        click.echo(line if wrap is None else _fit(line, wrap, width + 2))


def _fit(line: str, width: int, indent: int) -> str:
    """``line`` wrapped at ``width`` columns, continuation lines indented under the description."""
    words = line.split(" ")
    lines, current = [], ""
    for word in words:
        if current and len(current) + 1 + len(word) > width:
            lines.append(current)
            current = " " * indent + word
        else:
            current = f"{current} {word}" if current else word
    lines.append(current)
    return "\n".join(lines)
