"""The ``plev`` executable: ``plev --version`` answers before click is imported (click and the command
layer are most of a start's cost); every other command line goes to :mod:`plev_cli.cli`."""

from __future__ import annotations

import importlib
import sys

from plev_cli import __version__


def main() -> None:
    if sys.argv[1:] == ["--version"] and sys.stdout is not None:
        try:
            sys.stdout.write(f"plev, version {__version__}\n")   # the line click's version option prints
            sys.stdout.flush()
            return
        except (OSError, ValueError):
            pass   # a closed, full or broken stdout: the CLI's own handling says so in its one line
    importlib.import_module("plev_cli.cli").main()
