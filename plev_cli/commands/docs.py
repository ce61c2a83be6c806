"""``plev docs [TOPIC]``: the documentation the help texts cite, printed from the installed package (the
wheel carries docs/*.md and examples/), so that it is at hand wherever plev is installed."""

from __future__ import annotations

import click

from plev_cli import api
from plev_cli.commands import common


@click.command("docs")
@click.argument("topic", required=False, metavar="[TOPIC]")
def docs_command(topic: str | None) -> None:
    """Print plev's documentation: the list of topics, or one topic (docs/TOPIC.md, an example file).

    `plev docs pretend_robot.py > pretend_robot.py` writes the example executor (docs/executor.md).

    \b
    Examples:
      plev docs
      plev docs executor
      plev docs pretend_robot.py
    """
    if topic is None:
        for name, summary in api.doc_topics():
            click.echo(f"{name:<18} {common.escape(summary)}")
        return
    click.echo(api.doc_text(topic), nl=False)
