"""The names the API's settings take, as types (``Literal``): what a type checker holds a caller to, and
what the CLI's choices are."""

from __future__ import annotations

from typing import Literal

MetricName = Literal["steps", "sequential", "parallel"]  # M1, M2, M3 (``Evaluation.chosen``'s names)
Schedule = Literal["nested", "earliest"]  # the thesis's nested lists | every action as early as it can start
Unknown = Literal["zero", "skip"]  # an action without a duration costs 0 (explored) | its plan is not compared
Explore = Literal["chosen", "all"]  # plev learn executes each round the metric's choice | every distinct plan
# plev find-plans, SHOP3's :which (docs/find-plans.md): the first plan | every plan in SHOP3's order | the
# first shallowest | every shallowest | iterative deepening: every plan of the first depth with plans | every
# plan, shallowest first
Which = Literal["first", "all", "shallowest", "all-shallowest", "id-first", "id-all"]

__all__ = ["Explore", "MetricName", "Schedule", "Unknown", "Which"]
