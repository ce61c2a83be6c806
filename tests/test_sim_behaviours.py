"""A command behaviour's life cycle, tick by tick (py_trees style): initialise, update → RUNNING
until SUCCESS or FAILURE, terminate.  The ticks are scripted here; the status is asserted at each."""

from __future__ import annotations

import pytest

from plev_sim.behaviours import Status, make_behaviour
from plev_sim.executor import Simulator
from plev_sim.state import TORSO_DOWN, TORSO_UP, InitialState, RunContext
from plev_sim.world import load_world

DT = 0.05
AT_C2 = InitialState("MANIPULATIONAREAEASTCOUNTER2")


@pytest.fixture(scope="module")
def sim():
    with Simulator(load_world(), dt=DT) as s:
        yield s


def _ctx(sim, init=AT_C2):
    return RunContext(sim.world, sim.scene, sim.navigator, sim.reset(init), seed=0, run=0, dt=DT, noise=False)


def _tick(sim, behaviour, limit_s=60.0):
    """Update once per physics step; every status before the last is RUNNING."""
    statuses = []
    for _ in range(int(limit_s / DT)):
        status = behaviour.update()
        statuses.append(status)
        if status is not Status.RUNNING:
            return statuses
        sim.scene.step()
    return statuses


def test_torso_down_runs_then_succeeds_and_terminate_updates_the_state(sim):
    ctx = _ctx(sim)
    b = make_behaviour(("!MOVE_TORSO", "TORSODOWNPOSTURE"), 0, ctx)
    assert b.initialise() is Status.RUNNING
    statuses = _tick(sim, b)
    assert statuses[-1] is Status.SUCCESS
    assert all(s is Status.RUNNING for s in statuses[:-1])
    # the thesis's torso-down motion lasts 19.0 s; the calibrated joint must take that order of time
    seconds = (len(statuses) - 1) * DT
    assert 10.0 < seconds < 30.0
    assert ctx.state.torso == TORSO_UP      # the symbolic state changes only on terminate
    b.terminate(Status.SUCCESS)
    assert ctx.state.torso == TORSO_DOWN


def test_a_violated_precondition_fails_at_initialise(sim):
    ctx = _ctx(sim)
    # FAST needs the driving posture (torso down, arms tucked); the robot is at the counter untucked
    b = make_behaviour(("!MOVE_BASE_PARAM", "NEARAREADOORNARROWHALLWAY", "FAST",
                        "PREMANIPULATIONAREAEASTCOUNTER2"), 0, ctx)
    assert b.initialise() is Status.FAILURE
    assert b.outcome == "precondition"


def test_abort_then_terminate_stops_the_joints(sim):
    ctx = _ctx(sim)
    b = make_behaviour(("!MOVE_TORSO", "TORSODOWNPOSTURE"), 0, ctx)
    assert b.initialise() is Status.RUNNING
    for _ in range(20):
        assert b.update() is Status.RUNNING
        sim.scene.step()
    b.abort("collision", "scripted")
    b.terminate(Status.FAILURE)
    assert b.outcome == "collision"
    assert ctx.state.torso == TORSO_UP
