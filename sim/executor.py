"""The executor: runs a plan's schedule in the simulator and records every action.

Both schedule modes come down to one rule, "an action starts when all its predecessors have finished":

- ``nested`` (the thesis's SMACH executor): the nested sequential/parallel lists; an action waits for every
  action of the siblings before it in each enclosing sequence (``plev_cli.evaluator.parallel.schedule.predecessors``);
- ``earliest`` (the DAG): an action waits for its predecessors in the dependency graph only.

The schedule is dispatched as on a real robot, by ``plev_cli.evaluator.dispatch.run_steps`` over the
executor protocol; the simulator's side of it is :class:`sim.stepper.SimStepper`: each physics step,
actions whose predecessors are done start (initialise; a violated precondition fails them at once),
running actions update (set motor targets), then the physics steps and the robot is checked against the
static world.  A collision or a failure stops the robot and the plan: running actions are aborted, later
ones never start.  Simulated time is ``ticks * dt``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from plev_cli.errors import Loc
from plev_cli.evaluator.dispatch import run_steps

from .behaviours import validate_step
from .navigation import Navigator
from .physics import Scene
from .state import InitialState, RobotState, RunContext, joint_targets_for
from .stepper import MAX_SIM_TIME, ActionRecord, SimStepper
from .world import World

__all__ = ["DEFAULT_DT", "MAX_SIM_TIME", "ActionRecord", "ExecutionResult", "Simulator", "sequential_predecessors"]

DEFAULT_DT = 0.02


@dataclass(frozen=True, slots=True)
class ExecutionResult:
    records: tuple[ActionRecord, ...]  # in order of start time, then plan order
    succeeded: bool
    failure: str | None  # what stopped the plan
    sim_time: float
    wall_time: float
    paths: tuple[tuple[tuple[float, float], ...], ...]  # the planned paths of the base motions, in order
    trace: tuple[tuple[float, float, float], ...] = ()  # (t, x, y) of the base as driven, when asked for

    @property
    def total(self) -> float:
        return max((r.end for r in self.records), default=0.0)


def sequential_predecessors(n: int) -> list[frozenset[int]]:
    return [frozenset(range(i)) for i in range(n)]


class Simulator:
    """One PyBullet scene of a world, reused for many runs (each run resets the robot first)."""

    def __init__(self, world: World, dt: float = DEFAULT_DT, gui: bool = False, realtime: bool = False):
        self.world, self.dt = world, dt
        self.scene = Scene(world, dt, gui=gui)
        self.navigator = Navigator(world)
        self.realtime = realtime and gui

    def close(self) -> None:
        self.scene.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def validate(self, steps: Sequence[tuple], where: Loc) -> None:
        for step in steps:
            validate_step(self.world, step, where)

    def reset(self, init: InitialState) -> RobotState:
        state = RobotState.of(init)
        self.scene.remove_objects()
        self.scene.reset_joints(joint_targets_for(self.world, state))
        for area, obj in sorted(init.tray.items()):
            self.scene.add_object(obj)
            x, y = self.world.robot.tray_areas[area]
            top = self.world.robot.tray_center[2] + self.world.robot.tray_size[2] / 2 + 0.09
            self.scene.attach(obj, "base_link", (x, y, top))
        return state

    def run(self, steps: Sequence[tuple], preds: Sequence[frozenset[int]], init: InitialState, seed: int = 0,
            run: int = 0, noise: bool = True, on_tick: Callable[[float], None] | None = None,
            trace_every: int = 0) -> ExecutionResult:
        """Execute ``steps`` with the given predecessor sets from ``init``; with ``trace_every`` = k the base's
        position is sampled every k physics steps."""
        wall0 = time.perf_counter()
        state = self.reset(init)
        ctx = RunContext(self.world, self.scene, self.navigator, state, seed, run, self.dt, noise)
        stepper = SimStepper(ctx, self.realtime, on_tick, trace_every)
        dispatched = run_steps([tuple(str(x) for x in step) for step in steps], preds, stepper)
        failure = stepper.failure or dispatched.failure
        records = tuple(sorted(stepper.records, key=lambda r: (r.start, r.index)))
        return ExecutionResult(records, failure is None, failure, stepper.tick * self.dt,
                               time.perf_counter() - wall0, tuple(ctx.driven), tuple(stepper.trace))
