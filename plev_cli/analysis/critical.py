"""Why the chosen plan wins (``plev evaluate --explain``): its critical path and what differs from the rivals.

- The **critical path** is the chain of actions that fixes the plan's parallel duration: in the nested
  schedule (the thesis's eq. 5.2–5.3) a sequence contributes all its members' chains, a parallel block the
  chain of its longest member (the first one on a tie); in the earliest-start schedule it is the longest
  path of the dependency graph.  Its durations add up to the parallel duration.
- Against a **rival** (M1's choice, SHOP2's plan, and the runner-up under the same metric) the actions
  that make the difference are the actions one plan has and the other has not (counted with repetition),
  and, on the two critical paths, the actions that are on one path only.  Durations belong to actions, so
  the shared actions cancel: rival's parallel duration − the chosen plan's = Σ(on the rival's path only)
  − Σ(on the chosen plan's path only).

Returns data only; ``plev_cli.render.explanation`` turns it into text and JSON.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from plev_cli.analysis.views import action_text, plan_number, plan_starts
from plev_cli.evaluator.choice.evaluation import choose
from plev_cli.evaluator.choice.metrics import ThesisMetric
from plev_cli.evaluator.choice.stochastic import StochasticChoice
from plev_cli.evaluator.parallel.schedule import Node, Seq

M1 = ThesisMetric.STEPS


@dataclass(frozen=True, slots=True)
class Step:
    """One action of a plan, as the explanation shows it."""

    index: int  # position in the plan, from 0 (shown from 1)
    action: str  # operator and arguments
    duration: float
    source: str  # where the duration came from (durations' Estimate.source)
    start: float  # predicted start under the schedule mode


@dataclass(frozen=True, slots=True)
class Contrast:
    """The chosen plan against one rival."""

    roles: tuple[str, ...]  # "M1's choice", "runner-up"
    number: int | None  # the rival's plan number (None: see views.plan_number)
    n_steps: int
    parallel: float  # under the explanation's schedule mode (PlanResult.parallel_in(mode))
    sequential: float
    only_chosen: tuple[Step, ...]  # actions of the chosen plan the rival lacks (steps of the chosen plan)
    only_rival: tuple[Step, ...]  # actions of the rival the chosen plan lacks (steps of the rival)
    path_only_chosen: tuple[Step, ...]  # on the chosen plan's critical path, not on the rival's
    path_only_rival: tuple[Step, ...]  # on the rival's critical path, not on the chosen plan's
    gap: float  # rival's parallel duration − the chosen plan's

    @property
    def path_gap(self) -> float:
        """Σ(rival's path only) − Σ(chosen path only): equals ``gap`` (the shared actions cancel)."""
        return math.fsum(s.duration for s in self.path_only_rival) - math.fsum(s.duration for s in self.path_only_chosen)


@dataclass(frozen=True, slots=True)
class Explanation:
    metric: str  # the metric that chose (steps | sequential | parallel | quantile:Q | deadline:D)
    mode: str  # schedule mode of the parallel duration: nested | earliest
    number: int | None  # the chosen plan's number (None: see views.plan_number)
    n_steps: int
    parallel: float  # under ``mode`` (PlanResult.parallel_in(mode))
    sequential: float
    critical_path: tuple[Step, ...]
    contrasts: tuple[Contrast, ...]
    m1_known: bool  # False when M1's choice was not computed (a search pruned for another metric)

    @property
    def path_total(self) -> float:
        return math.fsum(s.duration for s in self.critical_path)


# --------------------------------------------------------------------------- critical paths


def nested_critical_path(node: Node, durations: Sequence[float]) -> tuple[float, tuple[int, ...]]:
    """(duration, chain) of a nested schedule: sequences concatenate, a parallel block takes its longest
    member (the first on a tie).  The duration is computed as ``parallel.structure_duration`` does."""
    if isinstance(node, int):
        return durations[node], (node,)
    parts = [nested_critical_path(c, durations) for c in node.children]
    if not parts:
        return 0.0, ()
    if isinstance(node, Seq):
        return math.fsum(d for d, _ in parts), tuple(i for _, chain in parts for i in chain)
    longest = max(d for d, _ in parts)
    return next(p for p in parts if p[0] == longest)


def critical_indices(plan: Any, mode: str) -> tuple[int, ...]:
    """The plan's critical path (action indices in order) under the schedule mode."""
    if mode == "earliest":
        return tuple(plan.earliest.critical_path)
    return nested_critical_path(plan.schedule, [a.duration for a in plan.actions])[1]


def steps_of(plan: Any, indices: Sequence[int], mode: str) -> tuple[Step, ...]:
    starts = plan_starts(plan, mode)
    return tuple(Step(i, action_text(plan.actions[i].op, plan.actions[i].args), plan.actions[i].duration,
                      plan.actions[i].source, starts[i]) for i in indices)


def _only(mine: Sequence[Step], theirs: Sequence[Step]) -> tuple[Step, ...]:
    """The steps of ``mine`` whose action ``theirs`` lacks, counted with repetition (the last ones kept)."""
    spare = Counter(s.action for s in mine)
    spare.subtract(Counter(s.action for s in theirs))
    out: list[Step] = []
    for s in reversed(mine):
        if spare[s.action] > 0:
            spare[s.action] -= 1
            out.append(s)
    return tuple(reversed(out))


# --------------------------------------------------------------------------- rivals


def _runner_up(ev: Any, metric: str, chosen: int, choice: StochasticChoice | None) -> int | None:
    """The best eligible plan but the chosen one: the evaluator's own choice among the others (a
    thesis metric, ties as ``choose`` breaks them), or the best other score of a deviation-aware
    metric (ties in planner order)."""
    if choice is not None:
        sign = -1.0 if choice.metric.higher_is_better else 1.0
        return min(((sign * s.value, i) for i, s in choice.scores if i != chosen), default=(0.0, None))[1]
    return choose([p for p in ev.plans if p.index != chosen], ThesisMetric(metric), ev.settings)


def _rivals(ev: Any, metric: str, chosen: int, choice: StochasticChoice | None) -> list[tuple[int, list[str]]]:
    """(plan index, roles) of M1's choice and of the runner-up, once each, M1's first."""
    out: dict[int, list[str]] = {}
    m1 = ev.choices.get(M1)
    if m1 is not None and m1 != chosen:
        out.setdefault(m1, []).append("M1's choice")
    runner = _runner_up(ev, metric, chosen, choice)
    if runner is not None:
        out.setdefault(runner, []).append("runner-up")
    return list(out.items())


def _contrast(ev: Any, chosen: Any, rival: Any, roles: Sequence[str]) -> Contrast:
    mode = ev.settings.schedule
    mine, theirs = steps_of(chosen, range(chosen.n_steps), mode), steps_of(rival, range(rival.n_steps), mode)
    my_path = steps_of(chosen, critical_indices(chosen, mode), mode)
    their_path = steps_of(rival, critical_indices(rival, mode), mode)
    return Contrast(tuple(roles), plan_number(rival), rival.n_steps, rival.parallel_in(mode), rival.sequential,
                    _only(mine, theirs), _only(theirs, mine), _only(my_path, their_path), _only(their_path, my_path),
                    rival.parallel_in(mode) - chosen.parallel_in(mode))


def explain(ev: Any, metric: str, choice: StochasticChoice | None = None) -> Explanation | None:
    """Why ``metric``'s choice (``choice``'s, for a deviation-aware metric) wins; None when no plan is
    eligible.  ``ev``: an ``evaluate.Evaluation``."""
    index = choice.index if choice is not None else ev.choices.get(metric)
    if index is None:
        return None
    mode = ev.settings.schedule
    plan = ev.plans[index]
    contrasts = tuple(_contrast(ev, plan, ev.plans[i], roles) for i, roles in _rivals(ev, metric, index, choice))
    name = str(choice.metric) if choice is not None else metric
    return Explanation(name, mode, plan_number(plan), plan.n_steps, plan.parallel_in(mode), plan.sequential,
                       steps_of(plan, critical_indices(plan, mode), mode), contrasts,
                       ev.choices.get(M1) is not None)
