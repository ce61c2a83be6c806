"""Whether what domain files print is silenced (``plev -q``): one switch for every planning run in
the current context, set by the command line around the command it runs (``commands.common``).
Imports nothing, so that the command line can set it before any planner module is loaded."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

_SILENT: ContextVar[bool] = ContextVar("plev_domain_output_silent", default=False)

__all__ = ["silenced", "silent"]


def silent() -> bool:
    """Is domain output silenced here?"""
    return _SILENT.get()


@contextmanager
def silenced(on: bool = True) -> Iterator[None]:
    """Within the block, what domain files print goes nowhere (``on``), then as before."""
    token = _SILENT.set(on)
    try:
        yield
    finally:
        _SILENT.reset(token)
