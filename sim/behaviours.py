"""One command behaviour per operator of the domain (the command half of GTPyhop's action/command split).

A behaviour is ``initialise`` (check its preconditions against the robot's symbolic state and plan its
motion), ``update`` once per physics step (set motor targets; RUNNING, SUCCESS or FAILURE) and ``terminate``
(on success update the symbolic state; on failure stop its joints).  Motions are sampled on the physics
step: a behaviour feeds one sample per step to the motors, then waits until its joints have settled.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Callable, ClassVar

import numpy as np

from plev_cli.errors import DataError, Loc

from .motion import sample_joint_move, sample_trapezoid
from .navigation import NoPath
from .state import ARM_POSTURE_SYMBOLS, ARM_SYMBOLS, CARRY, SIDE, TUCKED, RunContext, arm_posture, near
from .urdf import ARM_JOINTS, BASE_JOINTS, GRIPPER_LINKS, TORSO_JOINT
from .world import Pose, World

SETTLE_TOLERANCE = 0.05  # rad or m (an arm holding an object sags a little)
SETTLE_LIMIT = 2.0  # seconds a behaviour may take to settle after its last sample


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


# --------------------------------------------------------------------------- base


class _Base(Behaviour):
    joints = BASE_JOINTS
    to: str
    origin: str

    def _at_origin(self) -> str | None:
        state, w = self.ctx.state, self.ctx.world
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


# --------------------------------------------------------------------------- arms


def _arm_moves(b: Behaviour, sides: tuple[str, ...], waypoints: list[dict[str, str]], slow: float = 1.0,
               start=None, planned: bool = True) -> list[Phase]:
    """Phases that move the given arms through named postures (waypoint i maps side → posture).

    From the arms' current joints after the start latency (a motion planner's planning time for a planned
    motion, which then runs at the planner's velocity scaling), or, for a later stretch of one command,
    from ``start`` without a latency."""
    w, dt = b.ctx.world, b.ctx.dt
    a = w.robot.arms
    joints = tuple(j for s in sides for j in ARM_JOINTS[s])
    phases = []
    if start is None:
        q = b.current(joints)
        wait = (b.ctx.jitter(b.rng, a.planning_time, w.robot.noise.arm_planning_time) if planned
                else b.latency(a.latency))
        phases.append(hold_phase(joints, q, wait, dt))
    else:
        q = np.asarray(start, float)
    scale = a.planned_speed if planned else 1.0
    speeds = [v * b.speed_scale * slow * scale for v in a.joint_speed] * len(sides)
    accels = list(a.joint_accel) * len(sides)
    for wp in waypoints:
        goal = q.copy()
        for k, s in enumerate(sides):
            if s in wp:
                goal[3 * k:3 * k + 3] = arm_posture(w, s, wp[s])
        phases.append(Phase(joints, sample_joint_move(q, goal, speeds, accels, dt)))
        q = goal
    return phases


class TuckArms(Behaviour):
    """``!TUCK_ARMS ?left ?right``: both arms to the tucked posture, the right arm below the left."""

    operator, arity = "!TUCK_ARMS", 2
    joints = ARM_JOINTS["r"] + ARM_JOINTS["l"]

    def __init__(self, step, index, ctx):
        super().__init__(step, index, ctx)
        self.goal = {"l": ARM_POSTURE_SYMBOLS[self.args[0]], "r": ARM_POSTURE_SYMBOLS[self.args[1]]}

    def check(self) -> str | None:
        st, w = self.ctx.state, self.ctx.world
        if st.area and w.areas[st.area].kind == "manipulation":
            return "the arms cannot be tucked in a manipulation area (below the table's edge)"
        if st.holding:
            return "the arms cannot be tucked while a gripper holds an object"
        return None

    def plan(self) -> list[Phase]:
        st = self.ctx.state
        moving = [s for s in ("r", "l") if st.arms[s] != self.goal[s]]
        if not moving:
            return []
        if all(self.goal[s] == TUCKED for s in moving):
            waypoints = [{s: "TUCK_CLEAR" for s in moving}] + [{s: TUCKED} for s in ("r", "l") if s in moving]
        else:
            waypoints = [{s: self.goal[s] for s in moving}]
        return _arm_moves(self, ("r", "l"), waypoints, planned=False)

    def succeed(self) -> None:
        self.ctx.state.arms.update(self.goal)


class MoveArmsToCarryposture(Behaviour):
    """``!MOVE_ARMS_TO_CARRYPOSTURE``: both arms in front of the body, holding what they hold."""

    operator, arity = "!MOVE_ARMS_TO_CARRYPOSTURE", 0
    joints = ARM_JOINTS["r"] + ARM_JOINTS["l"]

    def check(self) -> str | None:
        st, w = self.ctx.state, self.ctx.world
        if st.area and w.areas[st.area].kind == "manipulation":
            return "the carry posture cannot be assumed in a manipulation area (below the table's edge)"
        return None

    def plan(self) -> list[Phase]:
        st = self.ctx.state
        moving = [s for s in ("r", "l") if st.arms[s] != CARRY]
        if not moving:
            return []
        waypoints = []
        if any(st.arms[s] == TUCKED for s in moving):
            waypoints.append({s: "TUCK_CLEAR" for s in moving if st.arms[s] == TUCKED})
        waypoints.append({s: CARRY for s in moving})
        return _arm_moves(self, ("r", "l"), waypoints)

    def succeed(self) -> None:
        self.ctx.state.arms.update({"r": CARRY, "l": CARRY})


class MoveArmToSide(Behaviour):
    """``!MOVE_ARM_TO_SIDE ?arm``: one arm to the side posture (from tucked it first clears the body)."""

    operator, arity = "!MOVE_ARM_TO_SIDE", 1

    def __init__(self, step, index, ctx):
        super().__init__(step, index, ctx)
        self.side = ARM_SYMBOLS[self.args[0]]
        self.joints = ARM_JOINTS[self.side]

    def plan(self) -> list[Phase]:
        now = self.ctx.state.arms[self.side]
        if now == SIDE:
            return []
        waypoints = ([{self.side: "TUCK_CLEAR"}] if now == TUCKED else []) + [{self.side: SIDE}]
        return _arm_moves(self, (self.side,), waypoints)

    def succeed(self) -> None:
        self.ctx.state.arms[self.side] = SIDE


class _Tray(Behaviour):
    def _arm_ready(self) -> str | None:
        st = self.ctx.state
        if st.arms[self.side] != SIDE:
            return f"the {self.args[1]} arm is not at the side"
        if st.torso != "TORSOUPPOSTURE":
            return "the torso is not up"
        return None


class PickFromTray(_Tray):
    """``!PICK_FROM_TRAY ?object ?arm``: reach down to the tray, grasp, lift, back to the side."""

    operator, arity = "!PICK_FROM_TRAY", 2

    def __init__(self, step, index, ctx):
        super().__init__(step, index, ctx)
        self.object = self.args[0]
        self.side = ARM_SYMBOLS[self.args[1]]
        self.joints = ARM_JOINTS[self.side]

    def check(self) -> str | None:
        st = self.ctx.state
        if self.object not in st.tray.values():
            return f"{self.object} is not on the tray"
        if self.side in st.holding:
            return f"the {self.args[1]} gripper already holds {st.holding[self.side]}"
        return self._arm_ready()

    def plan(self) -> list[Phase]:
        a = self.ctx.world.robot.arms
        s = self.side
        grasp_q = arm_posture(self.ctx.world, s, "TRAY_GRASP")
        phases = _arm_moves(self, (s,), [{s: "TRAY_ABOVE"}, {s: "TRAY_GRASP"}])
        grasp = hold_phase(self.joints, grasp_q, a.gripper_time, self.ctx.dt, then=self._grasp)
        return phases + [grasp] + _arm_moves(self, (s,), [{s: "TRAY_ABOVE"}, {s: SIDE}], start=grasp_q)

    def _grasp(self) -> None:
        scene = self.ctx.scene
        if self.object in scene.objects:
            scene.attach(self.object, GRIPPER_LINKS[self.side], scene.gripper_offset_of(self.object, self.side))

    def succeed(self) -> None:
        st = self.ctx.state
        st.tray = {k: v for k, v in st.tray.items() if v != self.object}
        st.holding[self.side] = self.object


class PlaceOnTray(_Tray):
    """``!PLACE_ON_TRAY ?object ?arm ?trayarea``: lower the object carefully onto a free tray area."""

    operator, arity = "!PLACE_ON_TRAY", 3

    def __init__(self, step, index, ctx):
        super().__init__(step, index, ctx)
        self.object, arm, self.area = self.args
        self.side = ARM_SYMBOLS[arm]
        self.joints = ARM_JOINTS[self.side]

    def check(self) -> str | None:
        st = self.ctx.state
        if st.holding.get(self.side) != self.object:
            return f"the {self.args[1]} gripper does not hold {self.object}"
        if self.area in st.tray:
            return f"{self.area} already holds {st.tray[self.area]}"
        return self._arm_ready()

    def plan(self) -> list[Phase]:
        w = self.ctx.world
        a = w.robot.arms
        s = self.side
        above, grasp_q = arm_posture(w, s, "TRAY_ABOVE"), arm_posture(w, s, "TRAY_GRASP")
        phases = _arm_moves(self, (s,), [{s: "TRAY_ABOVE"}])
        phases += _arm_moves(self, (s,), [{s: "TRAY_GRASP"}], slow=a.place_slowdown, start=above)
        phases.append(hold_phase(self.joints, grasp_q, a.gripper_time, self.ctx.dt, then=self._release))
        return phases + _arm_moves(self, (s,), [{s: "TRAY_ABOVE"}, {s: SIDE}], start=grasp_q)

    def _release(self) -> None:
        scene, w = self.ctx.scene, self.ctx.world
        if self.object in scene.objects:
            x, y = w.robot.tray_areas[self.area]
            top = w.robot.tray_center[2] + w.robot.tray_size[2] / 2 + 0.09
            scene.attach(self.object, "base_link", (x, y, top))

    def succeed(self) -> None:
        st = self.ctx.state
        st.holding.pop(self.side, None)
        st.tray[self.area] = self.object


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
