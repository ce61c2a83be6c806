"""The simulator as a :class:`plev_cli.evaluator.protocol.StepExecutor`: the executor protocol's Python side
around the physics tick loop, so that the simulator and a real robot are driven by the same code
(``plev_cli.evaluator.dispatch.run_steps``).

``send(Start)`` creates the step's behaviour and initialises it (a violated precondition fails it at
once); ``receive(until)`` advances simulated time: it updates the running behaviours and, while none
finishes, steps the physics (checking the robot against the static world after each step) until one
does, a collision or failure stops the robot, or the clock reaches ``until``.  A failure or collision
stops the robot and aborts every running behaviour (each answered with a failed ``done``), as the
thesis's executor does.  ``send(Cancel)`` aborts that step's behaviour (a ``cancelled`` done).

Every answered step is also kept as an :class:`ActionRecord` with the simulator's own outcome
(success, failure, collision, precondition), which the protocol's three outcomes cannot tell apart.

The simulator with faults (``sim.faults.FaultySim``) is this stepper with its hooks overridden: how a
Start's behaviour is made, initialised and updated (:meth:`SimStepper.behaviour`, ``initialise``,
``update``), what a Done reports observed (:meth:`SimStepper.observed`), and ``stop_on_failure`` off — a failed action then fails alone (the others
run on, and later Starts are taken: the replanning loop continues from there); a collision still stops
the robot.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

from plev_cli.evaluator.protocol import Answer, Cancel, Done, Fact, Outcome, Request, Start, Started

from .behaviours import Behaviour, Status, make_behaviour
from .state import RunContext

MAX_SIM_TIME = 3600.0


@dataclass(frozen=True, slots=True)
class ActionRecord:
    """One executed (or attempted) action, times in seconds on the run's clock."""

    index: int
    operator: str
    arguments: tuple[str, ...]
    start: float
    end: float
    outcome: str  # success | failure | collision | precondition
    message: str = ""

    @property
    def duration(self) -> float:
        return self.end - self.start


@dataclass(slots=True)
class SimStepper:
    """One run of the simulator (``ctx``: its scene, reset by the caller) as a StepExecutor."""

    ctx: RunContext
    realtime: bool = False
    on_tick: Callable[[float], None] | None = None
    trace_every: int = 0  # sample the base's (t, x, y) every k physics steps (0: never)
    stop_on_failure: bool = True  # the thesis's executor: a failure stops the robot and every running action
    tick: int = 0
    trace: list[tuple[float, float, float]] = field(default_factory=list)
    running: dict[int, tuple[Behaviour, float]] = field(default_factory=dict)  # step → (behaviour, start)
    records: list[ActionRecord] = field(default_factory=list)
    answers: deque[Answer] = field(default_factory=deque)
    failure: str | None = None  # what stopped the robot
    passes: bool = True  # another update pass is due before the physics steps
    started: bool = False  # a step started since the last update pass

    def now(self) -> float:
        return round(self.tick * self.ctx.dt, 9)

    def close(self) -> None:
        """Nothing to release: the caller owns the scene."""

    def send(self, request: Request) -> None:
        if isinstance(request, Cancel):
            self._cancel(request.step)
            return
        if self.failure is not None and self.stop_on_failure:  # the robot has stopped: the step never starts
            self.answers.append(Done(request.step, self.now(), "failed", 0.0, message=f"not started: {self.failure}"))
            return
        b = self.behaviour(request)
        if self.initialise(b) is Status.FAILURE:
            self._answer(b, self.now(), "failed")
            self._failed(b)
            return
        self.running[request.step] = (b, self.now())
        self.started = True
        self.answers.append(Started(request.step, self.now()))

    def receive(self, until: float | None = None) -> Answer | None:
        """Within a physics step, update passes repeat while a pass started or finished a step (every
        running behaviour is updated again then: the rule the simulator's timings were calibrated with)."""
        limit = round(MAX_SIM_TIME / self.ctx.dt)
        while True:
            if self.answers:
                return self.answers.popleft()
            if self.passes:
                changed = self.started
                self.started = False
                changed = self._update_running() or changed
                self.passes = changed
                continue
            if not self.running or (until is not None and self.now() >= until):
                return None
            self._step()
            self.passes = True
            if self.tick > limit:
                self._stop("failure", f"the plan did not finish within {MAX_SIM_TIME:.0f} s")

    # ------------------------------------------------------------------ the tick loop

    def _step(self) -> None:
        self.ctx.scene.step()
        self.tick += 1
        if self.realtime:
            time.sleep(self.ctx.dt)
        if self.on_tick is not None:
            self.on_tick(self.now())
        if self.trace_every and self.tick % self.trace_every == 0:
            q = self.ctx.scene.positions()
            self.trace.append((self.now(), q["base_x"], q["base_y"]))
        contacts = self.ctx.scene.contacts()
        if contacts:
            what = ", ".join(f"{c.robot_link} hit {c.obstacle}" for c in contacts[:3])
            self._stop("collision", f"collision: {what}")

    def _update_running(self) -> bool:
        """One pass over the running behaviours; whether one finished."""
        finished = False
        for i in sorted(self.running):
            if i not in self.running:  # aborted by a failure earlier in this pass
                continue
            b, start = self.running[i]
            status = self.update(b)
            if status is Status.RUNNING:
                continue
            del self.running[i]
            finished = True
            b.terminate(status)
            self._answer(b, start, "succeeded" if status is Status.SUCCESS else "failed")
            if status is Status.FAILURE and self._failed(b):
                return True
        return finished

    # ------------------------------------------------------------------ the hooks (sim.faults overrides them)

    def behaviour(self, request: Start) -> Behaviour:
        """The behaviour that executes a Start."""
        return make_behaviour((request.action, *request.arguments), request.step, self.ctx)

    def initialise(self, b: Behaviour) -> Status:
        return b.initialise()

    def update(self, b: Behaviour) -> Status:
        return b.update()

    def observed(self, b: Behaviour, outcome: Outcome) -> tuple[Fact, ...]:
        """The facts a Done reports observed (the plain simulator: none)."""
        return ()

    def _failed(self, b: Behaviour) -> bool:
        """A behaviour failed: stop the robot (whether it did)."""
        if self.stop_on_failure:
            self._stop(b.outcome, f"{_show(b)}: {b.message}")
        return self.stop_on_failure

    def _cancel(self, step: int) -> None:
        if step in self.running:
            self.end_step(step, "cancelled", "failure", "cancelled")

    def end_step(self, step: int, outcome: Outcome, why: str, message: str) -> None:
        """Stop a running step from outside (``why``: the simulator's outcome): hold its joints, answer it."""
        b, start = self.running.pop(step)
        b.abort(why, message)
        b.terminate(Status.FAILURE)
        self._answer(b, start, outcome)

    def _stop(self, outcome: str, message: str) -> None:
        """Fail the plan: abort what runs (a collision fails them all as collisions), stop the robot."""
        self.failure = message
        for i in sorted(self.running):
            b, start = self.running[i]
            b.abort(outcome if outcome == "collision" else "failure",
                    message if outcome == "collision" else f"aborted: {message}")
            b.terminate(Status.FAILURE)
            self._answer(b, start, "failed")
        self.running.clear()
        self.ctx.scene.hold()
        self.ctx.state.area = None if outcome == "collision" else self.ctx.state.area

    def _answer(self, b: Behaviour, start: float, outcome: Outcome) -> None:
        """Record the step and queue its done answer."""
        now = self.now()
        sim_outcome = "success" if outcome == "succeeded" else b.outcome
        self.records.append(ActionRecord(b.index, str(b.step[0]).upper(), b.args, start, now, sim_outcome,
                                         b.message))
        self.answers.append(Done(b.index, now, outcome, now - start, self.observed(b, outcome), b.message))


def _show(b: Behaviour) -> str:
    return " ".join((str(b.step[0]).upper(),) + b.args)
