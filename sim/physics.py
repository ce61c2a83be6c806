"""The PyBullet scene: the static restaurant, the robot, stepping and collision queries.

One :class:`Scene` owns one physics client (``p.DIRECT`` by default, ``p.GUI`` on request) and a second one,
never stepped, that names what the robot touched (:class:`_Judge`); nothing is global.
Every joint of the robot is driven by a position motor; behaviours set targets, :meth:`Scene.step` advances
the simulated clock by one physics step.
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import os
import sys
import tempfile
from dataclasses import dataclass

from plev_cli.errors import Loc, PlevError
from plev_cli.optional import bind

from .urdf import GRIPPER_LINKS, JOINTS, robot_urdf
from .world import Box, World


@contextlib.contextmanager
def _quiet_stderr():
    """Silence the C-level stderr (pybullet prints its build time on connect)."""
    try:
        sys.stderr.flush()
        saved, devnull = os.dup(2), os.open(os.devnull, os.O_WRONLY)
    except (OSError, ValueError, AttributeError):
        yield
        return
    os.dup2(devnull, 2)
    try:
        yield
    finally:
        ctypes.CDLL(None).fflush(None)
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


with _quiet_stderr():
    p = bind("pybullet")  # the sim extra; without it the first Scene() says how to install it

MOTOR_FORCE = 1.0e5
NEAR = 1e-3  # a contact is a link more than 0.1 mm inside a box; within 1 mm of one, the judge is asked


@dataclass(frozen=True, slots=True)
class Contact:
    robot_link: str
    obstacle: str
    depth: float  # penetration in metres (positive)


class Scene:
    """A physics client with the world's static boxes and the robot loaded."""

    def __init__(self, world: World, dt: float, gui: bool = False):
        self.world, self.dt, self.gui = world, dt, gui
        if gui and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            # pybullet's GUI would end the process without a display
            raise PlevError("cannot open the PyBullet GUI: no display (DISPLAY is not set); run without --gui",
                            Loc(world.source))
        self.client = None
        with _quiet_stderr():
            self.client = p.connect(p.GUI if gui else p.DIRECT)
        if self.client < 0:
            self.client = None
            raise PlevError("cannot open the PyBullet " + ("GUI" if gui else "simulator"), Loc(world.source))
        c = self.client
        p.resetSimulation(physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setTimeStep(dt, physicsClientId=c)
        p.setPhysicsEngineParameter(numSolverIterations=10, deterministicOverlappingPairs=1, physicsClientId=c)
        self.boxes = world.static_boxes()
        self.static = self._load_static(self.boxes)
        self.robot = self._load_robot(c)
        self.judge = _Judge(self.boxes, robot_urdf(world.robot), world.source)
        n = p.getNumJoints(self.robot, physicsClientId=c)
        infos = [p.getJointInfo(self.robot, i, physicsClientId=c) for i in range(n)]
        self.joint = {info[1].decode(): i for i, info in enumerate(infos)}
        self.link_names = {i: info[12].decode() for i, info in enumerate(infos)}
        self.link_names[-1] = "world"
        self.link_index = {v: k for k, v in self.link_names.items()}
        self.indices = [self.joint[j] for j in JOINTS]
        self.targets = {j: 0.0 for j in JOINTS}
        self.objects: dict[str, int] = {}
        self.constraints: dict[str, int] = {}

    # -- building
    def _load_static(self, boxes: list[Box]) -> int:
        """The boxes as one fixed rigid body of many shapes (no multibody, whose dynamics each step would
        compute: 20 us a step, and a contact query a third of the cost); :class:`_Judge` names the boxes."""
        c = self.client
        half = [[(hi - lo) / 2 for lo, hi in zip(b.lo, b.hi)] for b in boxes]
        centres = [[(hi + lo) / 2 for lo, hi in zip(b.lo, b.hi)] for b in boxes]
        col = p.createCollisionShapeArray([p.GEOM_BOX] * len(boxes), halfExtents=half, collisionFramePositions=centres,
                                          physicsClientId=c)
        vis = -1
        if self.gui:
            colours = [[0.55, 0.4, 0.3, 1] if not b.name.startswith(("WALL", "LINTEL")) else [0.85, 0.85, 0.8, 1]
                       for b in boxes]
            vis = p.createVisualShapeArray([p.GEOM_BOX] * len(boxes), halfExtents=half, visualFramePositions=centres,
                                           rgbaColors=colours, physicsClientId=c)
        body = p.createMultiBody(baseMass=0, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
                                 basePosition=[0, 0, 0], useMaximalCoordinates=True, physicsClientId=c)
        if self.gui:
            (lo, hi) = self.world.bounds()
            extent = [(hi[0] - lo[0]) / 2 + 0.5, (hi[1] - lo[1]) / 2 + 0.5, 0.01]
            floor = p.createVisualShape(p.GEOM_BOX, halfExtents=extent, rgbaColor=[0.95, 0.95, 0.9, 1],
                                        physicsClientId=c)
            p.createMultiBody(0, -1, floor, [(hi[0] + lo[0]) / 2, (hi[1] + lo[1]) / 2, -0.01], physicsClientId=c)
        return body

    def _load_robot(self, client: int) -> int:
        return _load_robot(robot_urdf(self.world.robot), client)

    def close(self) -> None:
        self.judge.close()
        if self.client is not None:
            p.disconnect(physicsClientId=self.client)
            self.client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- state
    def reset_joints(self, values: dict[str, float]) -> None:
        for name, value in values.items():
            p.resetJointState(self.robot, self.joint[name], value, 0.0, physicsClientId=self.client)
            self.targets[name] = value

    def positions(self) -> dict[str, float]:
        states = p.getJointStates(self.robot, self.indices, physicsClientId=self.client)
        return {name: s[0] for name, s in zip(JOINTS, states)}

    def set_target(self, name: str, value: float) -> None:
        self.targets[name] = value

    def hold(self) -> None:
        """Stop: every motor holds the joint where it is now."""
        for name, value in self.positions().items():
            self.targets[name] = value

    def step(self) -> None:
        targets = [self.targets[j] for j in JOINTS]
        p.setJointMotorControlArray(self.robot, self.indices, p.POSITION_CONTROL, targetPositions=targets,
                                    forces=[MOTOR_FORCE] * len(targets), positionGains=[1.0] * len(targets),
                                    velocityGains=[1.0] * len(targets), physicsClientId=self.client)
        p.stepSimulation(physicsClientId=self.client)

    def contacts(self) -> list[Contact]:
        """Robot links touching or penetrating a wall, lintel or piece of furniture: where a link comes
        within a millimetre of the boxes, :class:`_Judge` says which, in the robot's pose of now."""
        if not p.getClosestPoints(self.robot, self.static, NEAR, physicsClientId=self.client):
            return []
        joints = sorted(self.link_names)[1:]  # every joint (link -1 is the fixed base)
        states = p.getJointStates(self.robot, joints, physicsClientId=self.client)
        return self.judge.contacts({j: s[0] for j, s in zip(joints, states)}, self.link_names)

    def link_position(self, link: str) -> tuple[float, float, float]:
        state = p.getLinkState(self.robot, self.link_index[link], computeForwardKinematics=1,
                               physicsClientId=self.client)
        return tuple(state[4])

    def robot_aabb(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Axis-aligned bounds of every robot link with collision geometry."""
        lo, hi = [math.inf] * 3, [-math.inf] * 3
        for i in self.link_names:
            if i < 0:
                continue
            if not p.getCollisionShapeData(self.robot, i, physicsClientId=self.client):
                continue
            a, b = p.getAABB(self.robot, i, physicsClientId=self.client)
            lo = [min(x, y) for x, y in zip(lo, a)]
            hi = [max(x, y) for x, y in zip(hi, b)]
        return tuple(lo), tuple(hi)

    # -- objects on the tray or in a gripper
    def add_object(self, name: str, radius: float = 0.035, height: float = 0.18) -> int:
        c = self.client
        col = p.createCollisionShape(p.GEOM_CYLINDER, radius=radius, height=height, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=[0.2, 0.1, 0.05, 1],
                                  physicsClientId=c) if self.gui else -1
        body = p.createMultiBody(0.05, col, vis, [0, 0, 1], physicsClientId=c)
        p.setCollisionFilterPair(body, self.robot, -1, -1, 0, physicsClientId=c)
        for i in self.link_names:
            p.setCollisionFilterPair(body, self.robot, -1, i, 0, physicsClientId=c)
        self.objects[name] = body
        return body

    def remove_objects(self) -> None:
        """Take every object (and what holds it) out of the scene, so a run never inherits the last one's."""
        c = self.client
        for name in sorted(self.constraints):
            p.removeConstraint(self.constraints.pop(name), physicsClientId=c)
        for name in sorted(self.objects):
            p.removeBody(self.objects.pop(name), physicsClientId=c)

    def attach(self, name: str, link: str, offset: tuple[float, float, float]) -> None:
        """Hold object ``name`` rigidly at ``offset`` in ``link``'s frame (the tray's base link or a gripper)."""
        c = self.client
        if name in self.constraints:
            p.removeConstraint(self.constraints.pop(name), physicsClientId=c)
        body = self.objects[name]
        parent = self.link_index[link]
        self.constraints[name] = p.createConstraint(self.robot, parent, body, -1, p.JOINT_FIXED, [0, 0, 0],
                                                    list(offset), [0, 0, 0], physicsClientId=c)
        p.changeConstraint(self.constraints[name], maxForce=100.0, physicsClientId=c)
        state = p.getLinkState(self.robot, parent, computeForwardKinematics=1, physicsClientId=c)
        pos, orn = p.multiplyTransforms(state[4], state[5], list(offset), [0, 0, 0, 1])
        p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=c)

    def detach(self, name: str) -> None:
        """Let object ``name`` go (it falls): whatever held it holds it no more."""
        if name in self.constraints:
            p.removeConstraint(self.constraints.pop(name), physicsClientId=self.client)

    def gripper_offset_of(self, name: str, side: str) -> tuple[float, float, float]:
        """Where object ``name`` is in the frame of gripper ``side`` right now."""
        c = self.client
        state = p.getLinkState(self.robot, self.link_index[GRIPPER_LINKS[side]], computeForwardKinematics=1,
                               physicsClientId=c)
        pos, _ = p.getBasePositionAndOrientation(self.objects[name], physicsClientId=c)
        inv_pos, inv_orn = p.invertTransform(state[4], state[5])
        local, _ = p.multiplyTransforms(inv_pos, inv_orn, pos, [0, 0, 0, 1])
        return tuple(local)

    def object_position(self, name: str) -> tuple[float, float, float]:
        pos, _ = p.getBasePositionAndOrientation(self.objects[name], physicsClientId=self.client)
        return tuple(pos)


def _load_robot(text: str, client: int) -> int:
    fd, name = tempfile.mkstemp(suffix=".urdf", prefix="plev_robot_")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        return p.loadURDF(name, useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
    finally:
        os.unlink(name)


class _Judge:
    """A physics client of its own that is never stepped, with every static box a link of one multibody
    (so a contact names its box) and the robot: put in a pose, it says which links penetrate which boxes
    and how deep."""

    def __init__(self, boxes: list[Box], urdf: str, source: str):
        self.boxes = boxes
        with _quiet_stderr():
            self.client = p.connect(p.DIRECT)
        if self.client < 0:
            raise PlevError("cannot open the PyBullet simulator", Loc(source))
        c, n = self.client, len(boxes)
        shapes = [p.createCollisionShape(p.GEOM_BOX, halfExtents=[(hi - lo) / 2 for lo, hi in zip(b.lo, b.hi)],
                                         physicsClientId=c) for b in boxes]
        self.static = p.createMultiBody(
            baseMass=0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=-1, basePosition=[0, 0, 0],
            linkMasses=[0] * n, linkCollisionShapeIndices=shapes, linkVisualShapeIndices=[-1] * n,
            linkPositions=[[(hi + lo) / 2 for lo, hi in zip(b.lo, b.hi)] for b in boxes],
            linkOrientations=[[0, 0, 0, 1]] * n,
            linkInertialFramePositions=[[0, 0, 0]] * n, linkInertialFrameOrientations=[[0, 0, 0, 1]] * n,
            linkParentIndices=[0] * n, linkJointTypes=[p.JOINT_FIXED] * n, linkJointAxis=[[0, 0, 1]] * n,
            physicsClientId=c)
        self.robot = _load_robot(urdf, c)

    def contacts(self, joints: dict[int, float], link_names: dict[int, str]) -> list[Contact]:
        """The contacts of the robot with its joints at ``joints`` (joint index → position)."""
        c = self.client
        for index, value in joints.items():
            p.resetJointState(self.robot, index, value, 0.0, physicsClientId=c)
        seen: dict[tuple[str, str], float] = {}
        for pt in p.getClosestPoints(self.robot, self.static, 0.0, physicsClientId=c):
            depth = -pt[8]
            if depth <= 1e-4:
                continue
            key = (link_names.get(pt[3], "?"), self.boxes[pt[4]].name if 0 <= pt[4] < len(self.boxes) else "?")
            seen[key] = max(seen.get(key, 0.0), depth)
        return [Contact(a, b, d) for (a, b), d in sorted(seen.items())]

    def close(self) -> None:
        if self.client is not None:
            p.disconnect(physicsClientId=self.client)
            self.client = None
