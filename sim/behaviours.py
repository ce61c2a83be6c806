"""One command behaviour per operator of the domain (the command half of GTPyhop's action/command split):
the base and torso behaviours here, the arm and tray ones in :mod:`sim.arms`, their shared life cycle in
:mod:`sim.behaviour`; :func:`make_behaviour` picks the one for a plan step.
"""

from __future__ import annotations

import numpy as np

from plev_cli.errors import DataError, Loc

from .arms import MoveArmsToCarryposture, MoveArmToSide, PickFromTray, PlaceOnTray, TuckArms
from .behaviour import Behaviour, Phase, Status, hold_phase
from .motion import sample_trapezoid
from .state import ARM_POSTURE_SYMBOLS, ARM_SYMBOLS, RunContext, near
from .urdf import BASE_JOINTS, TORSO_JOINT
from .world import Pose, World

# --------------------------------------------------------------------------- base


class _Base(Behaviour):
    joints = BASE_JOINTS
    to: str
    origin: str

    def _at_origin(self) -> str | None:
        state, w = self.ctx.state, self.ctx.world
        if state.area is None and state.left == self.origin:
            return None  # stopped midway from its origin: the drive goes on from where the base is
        if state.area != self.origin:
            return f"the robot is at {state.area or 'no known area'}, not at {self.origin}"
        now = self.ctx.scene.positions()
        if not near(w, now["base_x"], now["base_y"], self.origin):
            return f"the robot is not within 0.1 m of {self.origin}"
        return None

    def _drive_phases(self, trajectory, wait: float) -> list[Phase]:
        start = self.current(BASE_JOINTS)
        phases = [hold_phase(BASE_JOINTS, start, wait, self.ctx.dt)]
        samples = np.stack([trajectory.x, trajectory.y, trajectory.yaw], axis=-1) if len(trajectory) else \
            np.zeros((0, 3))
        phases.append(Phase(BASE_JOINTS, samples))
        self.ctx.driven.append(trajectory.path)
        return phases

    def succeed(self) -> None:
        self.ctx.state.area = self.to


class MoveBaseParam(_Base):
    """``!MOVE_BASE_PARAM ?to ?speed ?origin``: plan a path and drive it at SLOW or FAST."""

    operator, arity = "!MOVE_BASE_PARAM", 3

    def __init__(self, step, index, ctx):
        super().__init__(step, index, ctx)
        self.to, self.speed, self.origin = self.args

    def check(self) -> str | None:
        why = self._at_origin()
        if why:
            return why
        state, w = self.ctx.state, self.ctx.world
        if w.areas[self.origin].kind == "manipulation":
            return f"{self.origin} is a manipulation area: leave it with a blind motion"
        if self.speed == "FAST" and not state.driving_posture():
            return "FAST needs the driving posture (torso down, arms tucked or in the carry posture)"
        if self.speed == "FAST" and not state.tray_empty():
            return "FAST needs an empty tray"
        return None

    def plan(self) -> list[Phase]:
        w, ctx = self.ctx.world, self.ctx
        drive, noise = w.robot.drive, w.robot.noise
        x, y, yaw = self.current(BASE_JOINTS)
        goal = w.areas[self.to].pose
        traj = ctx.navigator.trajectory(Pose(x, y, yaw), goal, drive.modes[self.speed], ctx.dt,
                                        scale=self.scale(noise.speed), turn_scale=self.scale(noise.speed))
        wait = ctx.jitter(self.rng, drive.planning_time, noise.planning_time, low=0.2 * drive.planning_time)
        return self._drive_phases(traj, wait)


class MoveBaseBlind(_Base):
    """``!MOVE_BASE_BLIND ?to ?origin``: straight out of (or into) a manipulation area, without planning."""

    operator, arity = "!MOVE_BASE_BLIND", 2

    def __init__(self, step, index, ctx):
        super().__init__(step, index, ctx)
        self.to, self.origin = self.args

    def check(self) -> str | None:
        why = self._at_origin()
        if why:
            return why
        w = self.ctx.world
        if "manipulation" not in (w.areas[self.origin].kind, w.areas[self.to].kind):
            return "a blind motion must start or end in a manipulation area"
        return None

    def plan(self) -> list[Phase]:
        w, ctx = self.ctx.world, self.ctx
        drive, noise = w.robot.drive, w.robot.noise
        x, y, yaw = self.current(BASE_JOINTS)
        goal = w.areas[self.to].pose
        traj = ctx.navigator.straight(Pose(x, y, yaw), goal, drive.modes["BLIND"], ctx.dt,
                                      scale=self.scale(noise.speed))
        wait = ctx.jitter(self.rng, drive.blind_settle, noise.blind_settle, low=0.2 * drive.blind_settle)
        return self._drive_phases(traj, wait)


# --------------------------------------------------------------------------- torso


class MoveTorso(Behaviour):
    """``!MOVE_TORSO ?posture``: the prismatic torso joint at its speed limit (lifting is slower)."""

    operator, arity = "!MOVE_TORSO", 1
    joints = (TORSO_JOINT,)

    def __init__(self, step, index, ctx):
        super().__init__(step, index, ctx)
        (self.posture,) = self.args

    def plan(self) -> list[Phase]:
        t = self.ctx.world.robot.torso
        (now,) = self.current(self.joints)
        goal = t.postures[self.posture]
        speed = (t.speed_up if goal > now else t.speed_down) * self.speed_scale
        samples = sample_trapezoid(now, goal, speed, t.accel, self.ctx.dt)
        return [hold_phase(self.joints, [now], self.latency(t.latency), self.ctx.dt),
                Phase(self.joints, samples[:, None] if len(samples) else np.zeros((0, 1)))]

    def succeed(self) -> None:
        self.ctx.state.torso = self.posture


BEHAVIOURS: dict[str, type[Behaviour]] = {b.operator: b for b in (
    MoveBaseParam, MoveBaseBlind, MoveTorso, TuckArms, MoveArmsToCarryposture, MoveArmToSide, PickFromTray,
    PlaceOnTray)}


def validate_step(world: World, step: tuple, where: Loc) -> None:
    """A step the simulator cannot even attempt (unknown operator, wrong arity, an area or posture the
    world does not describe) is a DataError before anything runs."""
    op = str(step[0]).upper()
    args = tuple(str(a).upper() for a in step[1:])
    cls = BEHAVIOURS.get(op)
    if cls is None:
        raise DataError(f"the simulator has no command for {op} (it knows {', '.join(sorted(BEHAVIOURS))})", where)
    if len(args) != cls.arity:
        raise DataError(f"{op} takes {cls.arity} argument(s), the plan gives {len(args)}", where)
    robot = world.robot
    kinds = {"!MOVE_BASE_PARAM": ("area", "speed", "area"), "!MOVE_BASE_BLIND": ("area", "area"),
             "!MOVE_TORSO": ("torso",), "!TUCK_ARMS": ("armposture", "armposture"), "!MOVE_ARM_TO_SIDE": ("arm",),
             "!PICK_FROM_TRAY": ("object", "arm"), "!PLACE_ON_TRAY": ("object", "arm", "trayarea")}.get(op, ())
    known = {"area": world.areas, "speed": ("SLOW", "FAST"), "torso": robot.torso.postures,
             "armposture": ARM_POSTURE_SYMBOLS, "arm": ARM_SYMBOLS, "trayarea": robot.tray_areas}
    for kind, value in zip(kinds, args):
        if kind in known and value not in known[kind]:
            raise DataError(f"{op}: {value} is not a known {kind} of the world description "
                            f"({world.source})", where)


def make_behaviour(step: tuple, index: int, ctx: RunContext) -> Behaviour:
    return BEHAVIOURS[str(step[0]).upper()](step, index, ctx)


__all__ = ["BEHAVIOURS", "Behaviour", "Phase", "Status", "make_behaviour", "validate_step"]
