"""Watching each running action against its predicted duration distribution (docs/replanning.md).

An action predicted to take mean ``μ`` with standard deviation ``σ`` (the TXX store's estimate; ``σ`` at
least ``SIGMA_FLOOR`` of ``μ`` and ``MIN_SIGMA`` seconds, so a never-varying prior still has a scale) is
*overrunning* once it has run longer than ``μ + WAIT_SIGMAS·σ`` — under a normal distribution 1 run in
740 gets there by chance — and *stalled* beyond ``μ + CANCEL_SIGMAS·σ``.  The monitor raises a decision at
each:

- a failed action (its Done says so): **replan** from the observed state;
- an overrun: **wait** — cancelling leaves the robot between the postures and areas the domain knows, so
  waiting is the better bet while the action may still finish (the decision is logged once);
- a stall: **cancel** it safely (a Cancel request; the executor answers with a ``cancelled`` Done and what it
  observes) and replan.

An action without a known duration (cost 0 under ``--unknown zero``) is not watched: nothing predicts it.

The monitor is a ``watch`` of ``dispatch.run_steps``: called with each answer and on each wake-up with the
executor's clock and the running steps' start times, it returns the Cancel requests to send.  It keeps no
global state: one monitor per executed plan.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

from plev_cli.evaluator.protocol import Answer, Cancel, Done

WAIT_SIGMAS = 3.0
CANCEL_SIGMAS = 8.0
SIGMA_FLOOR = 0.10  # σ is at least this share of μ
MIN_SIGMA = 0.25  # and at least this many seconds

Choice = Literal["replan", "wait", "cancel"]


@dataclass(frozen=True, slots=True)
class Prediction:
    """What the evaluator expects of one step: mean and standard deviation in seconds."""

    label: str  # the action as text, e.g. "!MOVE_TORSO TORSODOWNPOSTURE"
    mean: float
    std: float | None
    known: bool = True  # an action no source has a duration for is not watched (nothing to overrun)

    @property
    def sigma(self) -> float:
        return max(self.std or 0.0, SIGMA_FLOOR * self.mean, MIN_SIGMA)

    def overrun_at(self) -> float:
        """Seconds after its start when the step counts as overrunning."""
        return self.mean + WAIT_SIGMAS * self.sigma if self.known else math.inf

    def stall_at(self) -> float:
        return self.mean + CANCEL_SIGMAS * self.sigma if self.known else math.inf


@dataclass(frozen=True, slots=True)
class Decision:
    """One decision of the monitor, on the executor's clock; ``wall`` is plev's perf_counter at detection."""

    time: float
    step: int
    action: str
    cause: Literal["failed", "overrun", "stalled"]
    choice: Choice
    reason: str
    wall: float = 0.0


@dataclass(slots=True)
class Monitor:
    """The decisions over one executed plan; ``predictions[i]`` is step i's."""

    predictions: Sequence[Prediction]
    clock: object = None  # a callable returning wall time (time.perf_counter); None: 0.0
    decisions: list[Decision] = field(default_factory=list)
    _warned: set[int] = field(default_factory=set)
    _cancelled: set[int] = field(default_factory=set)

    def wall(self) -> float:
        return float(self.clock()) if callable(self.clock) else 0.0

    def watch(self, now: float, answer: Answer | None, running: Mapping[int, float]) -> list[Cancel]:
        """``dispatch.run_steps``'s watch: called with the clock, each answer (None on a wake-up) and
        {step: start time} of the running steps; returns the steps to cancel."""
        if isinstance(answer, Done) and answer.outcome == "failed":
            p = self.predictions[answer.step]
            self.decisions.append(Decision(answer.time, answer.step, p.label, "failed", "replan",
                                           answer.message or "the action failed", self.wall()))
        cancels = []
        for step, start in sorted(running.items()):
            p, ran = self.predictions[step], now - start
            if ran > p.stall_at() and step not in self._cancelled:
                self._cancelled.add(step)
                self.decisions.append(Decision(now, step, p.label, "stalled", "cancel",
                                               f"ran {ran:.1f} s, predicted {p.mean:.1f} ± {p.sigma:.1f} s "
                                               f"(beyond {CANCEL_SIGMAS:g} σ)", self.wall()))
                cancels.append(Cancel(step))
            elif ran > p.overrun_at() and step not in self._warned:
                self._warned.add(step)
                self.decisions.append(Decision(now, step, p.label, "overrun", "wait",
                                               f"ran {ran:.1f} s, predicted {p.mean:.1f} ± {p.sigma:.1f} s "
                                               f"(beyond {WAIT_SIGMAS:g} σ): cancelling would leave the robot "
                                               f"mid-motion", self.wall()))
        return cancels

    def next_wake(self, now: float, running: Mapping[int, float]) -> float | None:
        """The next clock time at which a threshold of a running step is crossed (None: nothing running)."""
        times = []
        for step, start in running.items():
            p = self.predictions[step]
            if step not in self._warned:
                times.append(start + p.overrun_at())
            if step not in self._cancelled:
                times.append(start + p.stall_at())
        later = [t for t in times if now < t < math.inf]
        return min(later) + 1e-6 if later else None

    @property
    def wants_replan(self) -> bool:
        return any(d.choice in ("replan", "cancel") for d in self.decisions)
