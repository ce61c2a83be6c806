"""Executing a schedule on any executor: the one code path of the simulator, a subprocess and a robot.

:func:`run_steps` speaks the executor protocol (``protocol.py``) with a :class:`~protocol.StepExecutor`:
it sends :class:`~protocol.Start` for every step whose predecessors are all done (steps that become ready
together in plan order), collects the :class:`~protocol.Done` answers and returns what was measured
(:class:`Dispatched`).  After a step fails (or is cancelled) no further step starts; the steps still
running are waited for, so that what they measured is kept.  An executor that breaks (dies, prints
something that is not a message, never answers) raises :class:`ExecutorFault`; :func:`run_steps` then
returns what was measured before, with the fault as the failure (``Dispatched.fault``) — nothing measured
is lost.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from plev_cli.errors import PlevError
from plev_cli.evaluator.protocol import Answer, Cancel, Done, Log, Start, Started, StepExecutor

# the watch's wake-up interval, on the executor's clock (seconds)
WAKE_EVERY = 1.0

Watch = Callable[[float, "Answer | None", Mapping[int, float]], "Sequence[Cancel] | None"]
Wake = Callable[[float, Mapping[int, float]], "float | None"]  # (now, running) → the next wake-up (None: none)


class ExecutorFault(PlevError):
    """The executor broke the protocol or stopped answering: one line naming what and where."""


@dataclass(frozen=True, slots=True)
class Measured:
    """One step the executor answered ``done`` for; times on the executor's clock.  ``end`` is the done
    message's time and ``start`` is ``end - duration`` (the duration is the executor's measurement)."""

    index: int
    operator: str
    arguments: tuple[str, ...]
    start: float
    end: float
    outcome: str  # succeeded | failed | cancelled (the protocol's)
    message: str = ""
    facts: tuple[tuple[str, ...], ...] = ()

    @property
    def duration(self) -> float:
        return self.end - self.start


@dataclass(frozen=True, slots=True)
class Dispatched:
    """What one run of a schedule measured."""

    measured: tuple[Measured, ...]  # in the order the done answers came
    logs: tuple[Log, ...]  # the executor's log lines
    failure: str | None  # what stopped the run (None: every step succeeded)
    fault: ExecutorFault | None  # the executor broke (then ``failure`` is its message)
    lost: tuple[int, ...]  # steps started but never answered done (a fault, or cancelled without an answer)
    clock: float  # the executor's clock when the run ended

    @property
    def succeeded(self) -> bool:
        return self.failure is None

    @property
    def total(self) -> float:
        return max((m.end for m in self.measured), default=0.0)


def planned_starts(predecessors: Sequence[frozenset[int]], durations: Sequence[float]) -> list[float]:
    """Each step's start if every step took its predicted duration: the latest end of its predecessors
    (which, for the nested schedule's predecessor sets, is the nested schedule's start)."""
    n = len(predecessors)
    starts: list[float | None] = [None] * n
    length = [durations[i] if i < len(durations) else 0.0 for i in range(n)]

    def start(i: int, depth: int = 0) -> float:
        cached = starts[i]
        if cached is not None:
            return cached
        if depth > n:  # a cycle: it never starts, and run_steps says so
            return 0.0
        value = max((start(j, depth + 1) + length[j] for j in predecessors[i]), default=0.0)
        starts[i] = value
        return value

    return [start(i) for i in range(n)]


def run_steps(steps: Sequence[tuple[str, ...]], predecessors: Sequence[frozenset[int]], executor: StepExecutor,
              watch: Watch | None = None, *, predicted: Sequence[float] = (), wake_every: float = WAKE_EVERY,
              wake: Wake | None = None) -> Dispatched:
    """Execute the schedule ``steps`` (plan order; ``steps[i]`` = operator and arguments) with
    ``predecessors[i]`` = the steps that must be done before step i starts, on ``executor``.

    ``predicted``: each step's predicted duration, for the ``planned_start`` of its Start message.

    ``watch`` (for monitoring and replanning) is called as ``watch(now, answer, running)``:

    - with every answer the executor sends (``Started``, ``Done``, ``Log``), after run_steps has taken
      it into account (a Done step is no longer in ``running``);
    - with ``answer=None`` on every wake-up: while steps run, run_steps waits at most ``wake_every``
      seconds of the executor's clock for an answer, then calls the watch; with ``wake`` (e.g. the
      monitor's ``next_wake``), until the clock time ``wake(now, running)`` instead (None: no wake-up);

    ``now`` is ``executor.now()``, ``running`` maps each step started and not yet done to its start time
    (the Started message's time; the Start's send time until it arrives).  The watch returns Cancel
    requests (or None); run_steps sends them at once, and the executor answers each with a ``cancelled``
    Done.  A cancelled step ends the run like a failure: nothing further starts, what runs is waited
    for.  The watch never sees steps start that it cannot cancel: every Start goes out before the next
    receive.  Without a watch, run_steps waits for answers without waking up (the executor's own timeout
    applies).
    """
    run = _Run(steps, predecessors, executor, watch, planned_starts(predecessors, predicted), wake_every, wake)
    return run.go()


@dataclass(slots=True)
class _Run:
    steps: Sequence[tuple[str, ...]]
    predecessors: Sequence[frozenset[int]]
    executor: StepExecutor
    watch: Watch | None
    planned: Sequence[float]
    wake_every: float
    wake: Wake | None
    started: set[int] = field(default_factory=set)
    running: dict[int, float] = field(default_factory=dict)  # step → its start time
    done: set[int] = field(default_factory=set)  # steps that succeeded
    measured: list[Measured] = field(default_factory=list)
    logs: list[Log] = field(default_factory=list)
    failure: str | None = None
    fault: ExecutorFault | None = None

    def go(self) -> Dispatched:
        try:
            self._loop()
        except ExecutorFault as e:
            self.fault, self.failure = e, e.message
        lost = tuple(sorted(self.running))
        try:
            clock = self.executor.now()
        except ExecutorFault:
            clock = max((m.end for m in self.measured), default=0.0)
        return Dispatched(tuple(self.measured), tuple(self.logs), self.failure, self.fault, lost, clock)

    def _loop(self) -> None:
        n = len(self.steps)
        while True:
            if self.failure is None:
                self._start_ready()
            if not self.running:
                if self.failure is None and len(self.done) < n:
                    self.failure = "no step can start (cyclic or incomplete schedule)"
                return
            until = self._until()
            answer = self.executor.receive(until)
            if answer is not None:
                self._take(answer)
            self._ask_watch(answer)

    def _until(self) -> float | None:
        if self.watch is None:
            return None
        now = self.executor.now()
        return now + self.wake_every if self.wake is None else self.wake(now, dict(self.running))

    def _start_ready(self) -> None:
        for i in range(len(self.steps)):
            if i in self.started or not self.predecessors[i] <= self.done:
                continue
            self.started.add(i)
            step = self.steps[i]
            self.executor.send(Start(i, str(step[0]), tuple(str(a) for a in step[1:]), self.planned[i]))
            self.running[i] = self.executor.now()

    def _take(self, answer: Answer) -> None:
        if isinstance(answer, Log):
            self.logs.append(answer)
            return
        if answer.step not in self.running:
            what = "started" if isinstance(answer, Started) else "done"
            raise ExecutorFault(f"the executor answered {what} for step {answer.step}, which is not running "
                                f"(running: {_steps(self.running)})")
        if isinstance(answer, Started):
            self.running[answer.step] = answer.time
            return
        self._finish(answer)

    def _finish(self, done: Done) -> None:
        del self.running[done.step]
        step = self.steps[done.step]
        self.measured.append(Measured(done.step, str(step[0]), tuple(str(a) for a in step[1:]),
                                      done.time - done.duration, done.time, done.outcome, done.message, done.facts))
        if done.outcome == "succeeded":
            self.done.add(done.step)
        elif self.failure is None:
            shown = " ".join(str(x) for x in step)
            self.failure = f"{shown}: {done.outcome}" + (f": {done.message}" if done.message else "")

    def _ask_watch(self, answer: Answer | None) -> None:
        if self.watch is None:
            return
        for cancel in self.watch(self.executor.now(), answer, dict(self.running)) or ():
            if cancel.step in self.running:
                self.executor.send(cancel)


def _steps(steps: Mapping[int, float]) -> str:
    return ", ".join(str(i) for i in sorted(steps)) or "none"
