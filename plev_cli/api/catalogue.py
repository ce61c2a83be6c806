"""``plev problems`` as a function: the shipped problems (the tours that scale them are ``scenarios``')."""

from __future__ import annotations

from plev_cli.analysis.catalogue import ShippedProblem, shipped_problems

__all__ = ["ShippedProblem", "problems"]


def problems() -> list[ShippedProblem]:
    """The shipped problems (the names every ``problem`` argument takes), sorted by name, each with its
    one-line description and path."""
    return shipped_problems()
