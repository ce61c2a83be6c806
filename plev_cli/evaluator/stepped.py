"""Episodes executed on any :class:`~protocol.StepExecutor` (a subprocess, a robot, a Python object): the
closed loop's :class:`~loop.Executor` over :func:`~dispatch.run_steps`, and what one episode measured as
the loop's :class:`~loop.Outcome` — rows for the store and the execution log, exactly as the simulator's.

Times are kept to the millisecond, as the execution log writes them, so that importing the log later
stores exactly what went into the store.  The protocol's outcomes become the store's: succeeded →
success, failed and cancelled → failure.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from plev_cli.errors import PlevError
from plev_cli.evaluator.dispatch import Dispatched, ExecutorFault, Measured, run_steps
from plev_cli.evaluator.durations.logs import LogRow
from plev_cli.evaluator.loop import Episode
from plev_cli.evaluator.protocol import StepExecutor

DECIMALS = 3  # the execution log's precision
STORE_OUTCOME = {"succeeded": "success", "failed": "failure", "cancelled": "failure"}


@dataclass(frozen=True, slots=True)
class Stepped:
    """One episode executed over the protocol (a ``loop.Outcome``)."""

    episode: Episode
    dispatched: Dispatched
    executor: str  # what executed it (a command, or the executor's class name)

    @property
    def records(self) -> tuple[Measured, ...]:
        """The measured steps, in order of start time, then plan order."""
        return tuple(sorted(self.dispatched.measured, key=lambda m: (m.start, m.index)))

    @property
    def rows(self) -> tuple[LogRow, ...]:
        return tuple(LogRow(m.operator, m.arguments, STORE_OUTCOME[m.outcome], round(m.start, DECIMALS),
                            round(m.end, DECIMALS), None, self.episode.run_id) for m in self.records)

    @property
    def log(self) -> tuple[tuple[str, ...], ...]:
        """The same rows as the execution log's CSV rows (``operator,arguments,start,end,outcome,duration,run``)."""
        return tuple((r.operator, " ".join(r.arguments), _t(r.start), _t(r.end), r.outcome,
                      _t((r.end or 0.0) - (r.start or 0.0)), r.run or "") for r in self.rows)

    @property
    def total(self) -> float:
        return self.dispatched.total

    @property
    def succeeded(self) -> bool:
        return self.dispatched.succeeded

    @property
    def failure(self) -> str | None:
        return self.dispatched.failure


def _t(x: float | None) -> str:
    return f"{(x or 0.0):.{DECIMALS}f}"


def execute_episode(episode: Episode, executor: StepExecutor, name: str) -> Stepped:
    """Run one episode's schedule on ``executor`` (which the caller closes)."""
    return Stepped(episode, run_steps(episode.steps, episode.predecessors, executor, predicted=episode.predicted),
                   name)


class Faulted(PlevError):
    """An executor broke during a batch: the outcomes before it, and the faulty one (its measurements
    kept), so that the caller records them before reporting the fault."""

    def __init__(self, fault: ExecutorFault, outcomes: Sequence[Stepped]):
        super().__init__(fault.message, fault.loc)
        self.outcomes = tuple(outcomes)


@dataclass(frozen=True, slots=True)
class StepEpisodes:
    """The closed loop's executor over a StepExecutor: ``open(episode)`` gives the executor for one
    episode (a new subprocess each, say) and ``name`` says what it is; each is closed after its
    episode when ``owned``."""

    open: Callable[[Episode], StepExecutor]
    name: str
    owned: bool = True

    def execute(self, episodes: Sequence[Episode], done: Callable[[int], None] | None = None) -> list[Stepped]:
        out: list[Stepped] = []
        for episode in episodes:
            try:
                executor = self.open(episode)
            except ExecutorFault as e:
                raise Faulted(e, out) from None
            try:
                outcome = execute_episode(episode, executor, self.name)
            finally:
                if self.owned:
                    executor.close()
            out.append(outcome)
            if outcome.dispatched.fault is not None:
                raise Faulted(outcome.dispatched.fault, out)
            if done is not None:
                done(1)
        return out

    def __enter__(self) -> StepEpisodes:
        return self

    def __exit__(self, *exc: object) -> None:
        return None
