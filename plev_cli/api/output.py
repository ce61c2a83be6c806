"""Where what domain files print goes (``format t``, ``print``, ...: standard error), and how to silence
it for every planning call in a block, as ``plev -q`` does for any command.  Imports no planner module."""

from __future__ import annotations

from plev_cli.shop2.lisp.silence import silenced as domain_output_silenced

__all__ = ["domain_output_silenced"]
