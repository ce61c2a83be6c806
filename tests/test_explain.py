"""``plev evaluate --explain`` (plev_cli/analysis/critical.py): the chosen plan's critical path and the actions
that make the difference against M1's choice and the runner-up.  Expected numbers: the thesis's durations
(thesis-results.md §1) and plans (§4), added up in the comments."""

import json

import pytest
from click.testing import CliRunner

from plev_cli.analysis import critical as ex
from plev_cli.cli import main
from plev_cli.evaluator.choice import stochastic as sto
from plev_cli.evaluator.choice.evaluation import Settings
from plev_cli.evaluator.choice.metrics import Quantile
from plev_cli.evaluator.parallel.schedule import Par, Seq
from plev_cli.evaluator.pipeline import Sources, evaluate_problem

BLIND1 = "!MOVE_BASE_BLIND PREMANIPULATIONAREAEASTCOUNTER1 MANIPULATIONAREAEASTCOUNTER1"
BLIND2 = "!MOVE_BASE_BLIND PREMANIPULATIONAREAEASTCOUNTER2 MANIPULATIONAREAEASTCOUNTER2"
DOWN = "!MOVE_TORSO TORSODOWNPOSTURE"
TUCK = "!TUCK_ARMS ARMTUCKEDPOSTURE ARMTUCKEDPOSTURE"


def drive(to: str, speed: str, origin: str) -> str:
    return f"!MOVE_BASE_PARAM {to} {speed} {origin}"


NARROW = [drive("NEARAREADOORNARROWHALLWAY", "FAST", "PREMANIPULATIONAREAEASTCOUNTER2"),
          drive("NEARAREADOORNARROWRESTAURANT", "FAST", "NEARAREADOORNARROWHALLWAY"),
          drive("PREMANIPULATIONAREASOUTHTABLE4", "FAST", "NEARAREADOORNARROWRESTAURANT")]
WIDE_SLOW = [drive("NEARAREADOORWIDEHALLWAY", "SLOW", "PREMANIPULATIONAREAEASTCOUNTER2"),
             drive("NEARAREADOORWIDERESTAURANT", "SLOW", "NEARAREADOORWIDEHALLWAY"),
             drive("PREMANIPULATIONAREASOUTHTABLE4", "SLOW", "NEARAREADOORWIDERESTAURANT")]


@pytest.fixture(scope="module")
def door():
    return evaluate_problem(Sources("door"))


@pytest.fixture(scope="module")
def table4():
    return evaluate_problem(Sources("attend_table4"))


def actions(steps) -> list[str]:
    return [s.action for s in steps]


def test_nested_critical_path_takes_the_longest_member_of_a_parallel_block():
    # ( 0 [ 1 ( 2 3 ) ] 4 ): the block's members last 5 and 2 + 4 = 6, so the chain is 0 2 3 4 = 1 + 6 + 1
    node = Seq((0, Par((1, Seq((2, 3)))), 4))
    assert ex.nested_critical_path(node, [1.0, 5.0, 2.0, 4.0, 1.0]) == (8.0, (0, 2, 3, 4))
    # a tie goes to the first member
    assert ex.nested_critical_path(Par((0, 1)), [3.0, 3.0]) == (3.0, (0,))


def test_door_critical_path_adds_up_to_the_parallel_duration(door):
    e = ex.explain(door, "parallel")
    # M3's choice (Listing 6.3): blind, [torso down, tuck], narrow door, every drive FAST, 63.8 (74.5).
    # Its chain: blind 10.9211875 + torso down 19.0144878049 (longer than the tuck, 10.7535128205)
    # + FAST drives 18.3392 + 9.4315 + 6.0564 = 63.7627753049
    assert actions(e.critical_path) == [BLIND2, DOWN, *NARROW]
    assert e.path_total == pytest.approx(63.7627753049, abs=1e-9)
    assert e.path_total == pytest.approx(e.parallel, rel=1e-12) and round(e.parallel, 1) == 63.8
    assert round(e.sequential, 1) == 74.5 and e.n_steps == 6


def test_door_against_m1s_choice_and_the_runner_up(door):
    e = ex.explain(door, "parallel")
    m1, runner = e.contrasts
    # M1's choice: the 5-step plan, wide door, torso never lowered, all SLOW (102.2 = 10.9211875 + tuck
    # 10.7535128205 + 44.06175 + 10.1771052632 + 26.3236842105 = 102.2372397942)
    assert m1.roles == ("M1's choice",) and m1.n_steps == 5 and m1.parallel == pytest.approx(102.2372397942)
    assert actions(m1.only_chosen) == [DOWN, *NARROW] and actions(m1.only_rival) == WIDE_SLOW
    # the tuck is on both plans but on M1's critical path only (it runs beside the torso in the chosen plan)
    assert sorted(actions(m1.path_only_rival)) == sorted([TUCK, *WIDE_SLOW])
    # 102.2372397942 − 63.7627753049 = 38.4744644893, and so do the critical-path-only actions:
    # (10.7535128205 + 80.5625394737) − (19.0144878049 + 33.8271) = 38.4744644893
    assert m1.gap == pytest.approx(38.4744644893, abs=1e-9) and m1.path_gap == pytest.approx(m1.gap, abs=1e-9)
    # runner-up, 64.9 (75.7): the same plan through the door SLOW, 10.6 − 9.4315 = 1.1685 s longer
    assert runner.roles == ("runner-up",) and round(runner.parallel, 1) == 64.9
    assert actions(runner.only_chosen) == [NARROW[1]]
    assert actions(runner.only_rival) == [drive("NEARAREADOORNARROWRESTAURANT", "SLOW", "NEARAREADOORNARROWHALLWAY")]
    assert runner.gap == pytest.approx(1.1685, abs=1e-9) == runner.path_gap


def test_attend_table4_plan_b_against_plan_a(table4):
    e = ex.explain(table4, "parallel")
    fast = drive("PREMANIPULATIONAREASOUTHTABLE4", "FAST", "PREMANIPULATIONAREAEASTCOUNTER1")
    slow = drive("PREMANIPULATIONAREASOUTHTABLE4", "SLOW", "PREMANIPULATIONAREAEASTCOUNTER1")
    # plan B (thesis §4): blind 11.6365 + torso down 19.0144878049 + FAST 17.5291590909 = 48.1801468958
    assert actions(e.critical_path) == [BLIND1, DOWN, fast]
    assert e.path_total == pytest.approx(48.1801468958, abs=1e-9) == e.parallel
    # plan A is both M1's choice and the runner-up (49.3 < C's 57.6): one contrast with both roles.
    # A: 11.6365 + 10.7535128205 + 26.9018636364 = 49.2918764569, 1.1117295611 s longer than B
    (a,) = e.contrasts
    assert a.roles == ("M1's choice", "runner-up") and a.n_steps == 3
    assert actions(a.only_chosen) == [DOWN, fast] and actions(a.only_rival) == [slow]
    assert sorted(actions(a.path_only_rival)) == sorted([TUCK, slow])
    assert a.gap == pytest.approx(1.1117295611, abs=1e-9) == a.path_gap


@pytest.mark.parametrize("problem", ["door", "attend_table4"])
@pytest.mark.parametrize("mode", ["nested", "earliest"])
def test_every_plans_critical_path_adds_up(problem, mode):
    ev = evaluate_problem(Sources(problem), Settings(schedule=mode))
    for plan in ev.plans:
        path = ex.steps_of(plan, ex.critical_indices(plan, mode), mode)
        assert sum(s.duration for s in path) == pytest.approx(plan.parallel_in(mode), rel=1e-12)
        # a chain: each action starts when the one before it on the path ends
        for before, after in zip(path, path[1:]):
            assert after.start == pytest.approx(before.start + before.duration, rel=1e-12)


def test_m1_explained_against_the_runner_up_only(table4):
    e = ex.explain(table4, "steps")
    # M1 picks plan A (3 steps); the runner-up by steps is a 4-step plan, the first in planner order
    assert e.n_steps == 3 and [c.roles for c in e.contrasts] == [("runner-up",)]
    assert e.contrasts[0].n_steps == 4


def test_a_deviation_aware_choice_is_explained_too(table4):
    choice = sto.score_plans(table4.plans, Quantile(0.5), eligible=table4.eligible)
    e = ex.explain(table4, "quantile:0.5", choice)
    # thesis.csv gives no standard deviations (the thesis printed none), so every duration is exact and
    # the median of a plan's parallel duration is that duration: the median's choice is M3's (plan B, 48.2)
    assert e.metric == "quantile:0.5" and round(e.parallel, 1) == 48.2
    assert [c.roles for c in e.contrasts] == [("M1's choice", "runner-up")]


def test_evaluate_explain_text_and_json():
    r = CliRunner().invoke(main, ["evaluate", "--problem", "door", "--explain"])
    assert r.exit_code == 0, r.output
    assert "Why M3 (parallel) chooses plan #" in r.output and "critical path" in r.output.lower()
    assert "63.76  = the plan's parallel duration" in r.output
    r = CliRunner().invoke(main, ["evaluate", "--problem", "door", "--explain", "--format", "json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    path = doc["explain"]["critical_path"]
    assert sum(s["duration"] for s in path) == pytest.approx(doc["explain"]["parallel"], rel=1e-12)
    assert [c["roles"] for c in doc["explain"]["contrasts"]] == [["M1's choice"], ["runner-up"]]
    assert [s["step"] for s in path] == [1, 2, 4, 5, 6]  # the tuck, step 3, runs beside the torso
