"""The robot's symbolic state during a run (what the behaviours check as preconditions), the initial state
of a scenario, and the run context every behaviour gets (no global state: one context per run)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .navigation import Navigator
from .physics import Scene
from .urdf import ARM_JOINTS
from .world import World

TORSO_UP, TORSO_DOWN = "TORSOUPPOSTURE", "TORSODOWNPOSTURE"
SIDE, TUCKED, CARRY = "SIDE", "TUCKED", "CARRY"
ARM_SYMBOLS = {"RIGHTARM1": "r", "LEFTARM1": "l"}
ARM_POSTURE_SYMBOLS = {"ARMTUCKEDPOSTURE": TUCKED, "ARMUNTUCKEDPOSTURE": SIDE, "ARMTOSIDEPOSTURE": SIDE,
                       "ARMCARRYPOSTURE": CARRY}


@dataclass(frozen=True, slots=True)
class InitialState:
    """Where a scenario starts.  The thesis's scenarios: in a counter's manipulation area, torso up, both arms
    untucked (at the side), tray empty or a pepper mill on the right tray area."""

    area: str
    torso: str = TORSO_UP
    arms: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({"r": SIDE, "l": SIDE}))
    tray: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))  # tray area → object
    holding: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))  # arm side → object


@dataclass(slots=True)
class RobotState:
    """The symbolic state, updated by behaviours when they succeed."""

    area: str | None
    torso: str
    arms: dict[str, str]
    tray: dict[str, str]
    holding: dict[str, str]
    left: str | None = None  # between places (area None): the area the base was last at (a stopped drive's origin)

    @classmethod
    def of(cls, init: InitialState) -> RobotState:
        return cls(init.area, init.torso, dict(init.arms), dict(init.tray), dict(init.holding))

    def driving_posture(self) -> bool:
        """Torso down and both arms out of the way (tucked, or in the carry posture)."""
        return self.torso == TORSO_DOWN and all(self.arms[s] in (TUCKED, CARRY) for s in ("r", "l"))

    def tray_empty(self) -> bool:
        return not self.tray


@dataclass(slots=True)
class RunContext:
    """Everything a behaviour may touch during one run."""

    world: World
    scene: Scene
    navigator: Navigator
    state: RobotState
    seed: int
    run: int
    dt: float
    noise: bool = True
    driven: list = field(default_factory=list)  # (x, y) polylines actually driven, for --record

    def rng(self, step_index: int) -> np.random.Generator:
        """The noise source of one action: depends on seed, run and the step, never on timing."""
        return np.random.default_rng([self.seed, self.run, step_index])

    def jitter(self, rng: np.random.Generator, mean: float, std: float, low: float = 0.0) -> float:
        if not self.noise or std <= 0:
            return mean
        return max(low, float(rng.normal(mean, std)))


def joint_targets_for(world: World, state: RobotState) -> dict[str, float]:
    """Joint values that realise a symbolic state (used to place the robot at the start of a run)."""
    if state.area is None:
        raise ValueError("the robot's state names no area to place it in")
    area = world.areas[state.area]
    values = {"base_x": area.pose.x, "base_y": area.pose.y, "base_yaw": area.pose.yaw,
              "torso": world.robot.torso.postures[state.torso]}
    for side, posture in state.arms.items():
        for name, q in zip(ARM_JOINTS[side], arm_posture(world, side, posture)):
            values[name] = q
    return values


def arm_posture(world: World, side: str, name: str) -> tuple[float, float, float]:
    """A named arm posture for one arm: the right arm's values, the pan joint mirrored for the left arm."""
    pan, lift, elbow = world.robot.arms.postures[name]
    return (pan if side == "r" else -pan), lift, elbow


def near(world: World, x: float, y: float, area: str, tolerance: float = 0.1) -> bool:
    pose = world.areas[area].pose
    return math.hypot(x - pose.x, y - pose.y) <= tolerance
