"""What every command behaviour shares: its life cycle and the motion phases it feeds to the motors.

A behaviour is ``initialise`` (check its preconditions against the robot's symbolic state and plan its
motion), ``update`` once per physics step (set motor targets; RUNNING, SUCCESS or FAILURE) and ``terminate``
(on success update the symbolic state; on failure or cancellation stop its joints where they are and make the
symbolic state what the joints now are: the world stays consistent, py_trees style).  :meth:`Behaviour.cancel`
is the cancel a running behaviour gets from outside (``terminate`` follows it, as in py_trees).  Motions are sampled on the physics
step: a behaviour feeds one sample per step to the motors, then waits until its joints have settled.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .navigation import NoPath
from .state import ARM_SYMBOLS, RunContext, arm_posture, near
from .urdf import ARM_JOINTS, BASE_JOINTS, TORSO_JOINT

SETTLE_TOLERANCE = 0.05  # rad or m (an arm holding an object sags a little)
SETTLE_LIMIT = 2.0  # seconds a behaviour may take to settle after its last sample
POSTURE_TOLERANCE = 0.05  # rad or m: a joint this close to a named posture is in it
UNKNOWN = "UNKNOWN"  # the symbolic value of a joint group stopped between named postures


class Status(enum.Enum):
    RUNNING = "running"
    SUCCESS = "success"
    FAILURE = "failure"


@dataclass(slots=True)
class Phase:
    """Targets for some joints, one row per physics step; ``then`` runs when the phase is done."""

    joints: tuple[str, ...]
    samples: np.ndarray
    then: Callable[[], None] | None = None


def hold_phase(joints: tuple[str, ...], values, seconds: float, dt: float, then=None) -> Phase:
    n = int(round(seconds / dt))
    return Phase(joints, np.tile(np.asarray(values, float), (n, 1)), then)


class Behaviour:
    """The life cycle every command shares; subclasses say what to check, how to move, what changes."""

    operator: ClassVar[str]
    arity: ClassVar[int]

    def __init__(self, step: tuple, index: int, ctx: RunContext):
        self.step, self.index, self.ctx = step, index, ctx
        self.args = tuple(str(a).upper() for a in step[1:])
        self.phases: list[Phase] = []
        self.phase = 0
        self.k = 0
        self.settling = 0
        self.last: dict[str, float] = {}
        self.outcome = "success"
        self.message = ""
        self.rng = ctx.rng(index)
        self.speed_scale = self.scale(ctx.world.robot.noise.joint_speed)

    # -- to be specialised
    joints: ClassVar[tuple[str, ...]] = ()

    def check(self) -> str | None:
        """Why the action cannot start now (a violated precondition), or None."""
        return None

    def plan(self) -> list[Phase]:
        return []

    def succeed(self) -> None:
        """Update the symbolic state after a successful run."""

    # -- life cycle
    def initialise(self) -> Status:
        why = self.check()
        if why:
            return self._fail("precondition", why)
        try:
            self.phases = self.plan()
        except NoPath as e:
            return self._fail("failure", e.message)
        return Status.RUNNING

    def update(self) -> Status:
        scene = self.ctx.scene
        while self.phase < len(self.phases):
            ph = self.phases[self.phase]
            if self.k < len(ph.samples):
                row = ph.samples[self.k]
                for name, value in zip(ph.joints, row):
                    scene.set_target(name, float(value))
                    self.last[name] = float(value)
                self.k += 1
                return Status.RUNNING
            if ph.then is not None:
                ph.then()
            self.phase, self.k = self.phase + 1, 0
        if not self.last:
            return Status.SUCCESS
        now = scene.positions()
        if all(abs(now[j] - v) <= SETTLE_TOLERANCE for j, v in self.last.items()):
            return Status.SUCCESS
        self.settling += 1
        if self.settling * self.ctx.dt > SETTLE_LIMIT:
            return self._fail("failure", "the joints did not reach their targets")
        return Status.RUNNING

    def terminate(self, status: Status) -> None:
        if status is Status.SUCCESS:
            self.succeed()
        else:
            positions = self.ctx.scene.positions()
            for name in self.joints:
                self.ctx.scene.set_target(name, positions[name])
            self.resync()

    def cancel(self) -> None:
        """Stop on request (a monitor's Cancel): the caller then calls ``terminate``, which holds the joints
        where they are and leaves the symbolic state what the robot physically is."""
        self._fail("cancelled", "cancelled on request")

    def resync(self) -> None:
        """After a stop: the symbolic state of this behaviour's joints from where they are — the area the
        base is within 0.1 m of (else none, ``left`` keeping the one it was last at), the named torso or arm posture within 0.05 (else UNKNOWN)."""
        st, w, q = self.ctx.state, self.ctx.world, self.ctx.scene.positions()
        if set(BASE_JOINTS) & set(self.joints):
            st.left = st.area or st.left  # the last place the base was at: a drive stopped midway left it
            st.area = next((a for a in sorted(w.areas) if near(w, q[BASE_JOINTS[0]], q[BASE_JOINTS[1]], a)), None)
        if TORSO_JOINT in self.joints:
            st.torso = next((n for n, v in sorted(w.robot.torso.postures.items())
                             if abs(q[TORSO_JOINT] - v) <= POSTURE_TOLERANCE), UNKNOWN)
        for side in ARM_SYMBOLS.values():
            if set(ARM_JOINTS[side]) & set(self.joints):
                st.arms[side] = next((n for n in ("SIDE", "TUCKED", "CARRY") if all(
                    abs(q[j] - v) <= 2 * POSTURE_TOLERANCE for j, v in zip(ARM_JOINTS[side],
                                                                            arm_posture(w, side, n)))), UNKNOWN)

    def abort(self, outcome: str, message: str) -> None:
        """Stopped from outside (a collision, another action's failure)."""
        self._fail(outcome, message)

    def _fail(self, outcome: str, message: str) -> Status:
        self.outcome, self.message = outcome, message
        return Status.FAILURE

    # -- helpers
    def current(self, joints: tuple[str, ...]) -> np.ndarray:
        now = self.ctx.scene.positions()
        return np.array([now[j] for j in joints])

    def latency(self, mean: float) -> float:
        return self.ctx.jitter(self.rng, mean, self.ctx.world.robot.noise.latency)

    def scale(self, std: float) -> float:
        return self.ctx.jitter(self.rng, 1.0, std, low=0.5)
