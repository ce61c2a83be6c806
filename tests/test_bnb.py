"""Branch and bound inside the planner's search (optimise.Partial / Incumbent / bound_extender, the fallback of
``--prune``): the bounds are sound lower bounds of every completion; and ``plev evaluate --prune`` (the exact
optimiser, tests/test_optimise.py) chooses exactly what the exhaustive search does."""

from __future__ import annotations

import json
import math
import random
from dataclasses import replace

import pytest
from click.testing import CliRunner
from test_evaluate import BLIND, FAST4, LEFT_SIDE, PLAN_A, PLAN_B, SLOW4, TORSO, TUCK, evaluate, table

from plev_cli import paths
from plev_cli.analysis.drives import world_geometry
from plev_cli.cli import main
from plev_cli.evaluator.choice.evaluation import Settings, choose
from plev_cli.evaluator.choice.metrics import METRICS
from plev_cli.evaluator.choice.optimise import SLACK, Incumbent, Partial, bound_extender
from plev_cli.evaluator.parallel.parallelize import load_resources
from plev_cli.evaluator.pipeline import Sources, evaluate_problem

SHIPPED = paths.available_problems()
MODEL = load_resources()


# --------------------------------------------------------------------------- the bounds by hand


def _accumulate(steps, lookup=None, settings=Settings(prune=("parallel",))):
    """Partial plans along ``steps`` with a bound that never prunes (no incumbent value yet)."""
    extend = bound_extender(lookup if lookup is not None else table(), MODEL, Incumbent(settings))
    acc = Partial(loads=(0.0,) * len(MODEL.resources))
    out = [acc]
    for s in steps:
        acc = extend(acc, s)
        out.append(acc)
    return out


def test_partial_bounds_by_hand():
    # plan B of attend table 4: BLIND (holds all), TORSO (torso), TUCK (both arms), FAST (holds all)
    *_, b = _accumulate(PLAN_B)
    assert b.steps == 4
    # M2: 11.6365 + 19.0144878049 + 10.7535128205 + 17.5291590909 = 58.9336597163
    assert b.bound("sequential") == pytest.approx(58.9336597163, abs=1e-12)  # exact: fsum, no slack
    # M3: the torso's load is blind + torso + fast = 48.1801468958 (the arms': blind + tuck + fast = 39.92),
    # which here is exactly the parallel duration of ( BLIND ( [TORSO TUCK] FAST ) )
    assert b.bound("parallel") == pytest.approx(48.1801468958 * (1 - SLACK), abs=1e-12)
    assert b.bound("steps") == 4.0


def test_internal_operators_add_nothing():
    steps = (BLIND, ("!!INC_CNT", "1"), TUCK)
    accs = _accumulate(steps)
    assert accs[2] == accs[1] and accs[3].steps == 2


def test_bounds_grow_as_steps_are_added():
    accs = _accumulate((BLIND, TORSO, TUCK, SLOW4))
    for m in METRICS:
        values = [a.bound(m) for a in accs]
        assert values == sorted(values)


def _extend_along(metric, best, steps, durations=None):
    inc = Incumbent(Settings(prune=(metric,)))
    inc.best[metric] = best
    extend = bound_extender(durations if durations is not None else table(), MODEL, inc)
    acc = Partial(loads=(0.0,) * len(MODEL.resources))
    out = []
    for s in steps:
        acc = extend(acc, s)
        out.append(acc)
        if acc is None:
            break
    return out


def test_the_sequential_bound_prunes_ties_and_above_but_not_below():
    a_seq = math.fsum([11.6365, 10.7535128205, 26.9018636364])  # plan A (blind, tuck, SLOW), eq. 5.1
    # the same three steps again: an exact tie, which the earlier plan wins → pruned at the last step
    assert _extend_along("sequential", a_seq, PLAN_A)[-1] is None
    # FAST instead of SLOW: 11.6365 + 10.7535128205 + 17.5291590909 = 39.92 < 49.29, kept
    assert _extend_along("sequential", a_seq, (BLIND, TUCK, FAST4))[-1] is not None
    # blind + torso + tuck = 41.40 is already below, FAST4 then makes 58.93 ≥ 49.29: pruned there
    accs = _extend_along("sequential", a_seq, PLAN_B)
    assert len(accs) == 4 and accs[2] is not None and accs[3] is None


def test_the_parallel_bound_prunes_above_and_keeps_rounding_ties():
    a_par = 11.6365 + 10.7535128205 + 26.9018636364  # plan A: every step holds the arms
    # the same plan: the bound is the arms' load lowered by SLACK, so a tie within rounding is kept
    assert _extend_along("parallel", a_par, PLAN_A)[-1] is not None
    # a SLOW drive 1 s longer: the load 50.29 > 49.29 → pruned
    longer = table({SLOW4: 27.9018636364})
    assert _extend_along("parallel", a_par, PLAN_A, longer)[-1] is None


def test_skip_prunes_unknown_actions_and_unknown_plans_never_set_the_bound():
    skip = Settings(unknown="skip", prune=("parallel",))
    acc = Partial(loads=(0.0,) * len(MODEL.resources))
    assert bound_extender(table(), MODEL, Incumbent(skip))(acc, LEFT_SIDE) is None  # no completion is eligible
    ev = evaluate([(BLIND, TUCK, LEFT_SIDE, SLOW4), PLAN_A])
    unknown_plan, plan_a = ev.plans
    inc = Incumbent(skip)
    inc.offer(unknown_plan)
    assert inc.best == {"parallel": None}  # not eligible: it must not tighten the bound
    inc.offer(plan_a)
    assert inc.best["parallel"] == pytest.approx(plan_a.parallel)
    zero = Incumbent(Settings(unknown="zero", prune=("parallel",)))
    zero.offer(unknown_plan)  # under zero the plan competes (its unknown action costs 0)
    assert zero.best["parallel"] == pytest.approx(unknown_plan.parallel)


# --------------------------------------------------------------------------- the shipped problems

_CACHE: dict = {}


def _exhaustive(problem: str, unknown: str = "zero", schedule: str = "nested", world=None):
    """The exhaustive evaluation; the unknown-action policy only changes the choices, so ``skip`` re-chooses
    over the plans of ``zero`` (evaluate.choose, as evaluate_problem does) instead of planning again."""
    key = (problem, schedule, world is not None)
    if key not in _CACHE:
        _CACHE[key] = evaluate_problem(Sources(problem=problem), Settings(schedule=schedule), world=world)
    ev = _CACHE[key]
    settings = Settings(unknown=unknown, schedule=schedule)
    return replace(ev, settings=settings, choices={m: choose(ev.plans, m, settings) for m in METRICS})


def _steps(ev, metric):
    plan = ev.chosen(metric)
    return None if plan is None else plan.steps


@pytest.mark.parametrize("problem", SHIPPED)
def test_bounds_never_exceed_any_plans_metrics_under_either_schedule(problem):
    ev = _exhaustive(problem)
    lookup = ev.durations
    for plan in ev.plans:
        final = _accumulate(plan.steps, lookup)[-1]
        for acc in _accumulate(plan.steps, lookup):  # every prefix bounds the whole plan
            assert acc.bound("steps") <= plan.n_steps
            assert acc.bound("sequential") <= plan.sequential
            assert acc.bound("parallel") <= plan.parallel
            assert acc.bound("parallel") <= plan.earliest.makespan
        assert final.steps == plan.n_steps


@pytest.mark.parametrize("problem", SHIPPED)
@pytest.mark.parametrize("unknown", ["zero", "skip"])
def test_pruned_choices_equal_the_exhaustive_ones_on_every_shipped_problem(problem, unknown):
    full = _exhaustive(problem, unknown)
    for prune in [(m,) for m in METRICS] + [("sequential", "parallel")]:
        ev = evaluate_problem(Sources(problem=problem), Settings(unknown=unknown, prune=prune))
        for m in prune:
            assert _steps(ev, m) == _steps(full, m), (problem, unknown, prune, m)
        assert {p.steps for p in ev.plans} <= {p.steps for p in full.plans}  # only plans of the full search
        assert ev.search.plans <= full.search.plans and ev.search.prune == prune
        assert all(ev.choices[m] is None for m in METRICS if m not in prune)  # not computed


def test_pruning_explores_fewer_plans_on_the_door():
    full = _exhaustive("door")
    ev = evaluate_problem(Sources(problem="door"), Settings(prune=("parallel",)))
    assert full.search.pruned == 0 and full.search.plans == 54  # thesis-results §4: 54 decompositions
    assert ev.search.pruned > 0 and ev.search.plans < 54


def test_the_tour_with_estimated_drives():
    geo = world_geometry(None)
    full = _exhaustive("tour_tables", world=geo)
    assert full.search.plans == 54 * 3 ** 4  # the door's 54, times 3 for each of the four further legs
    assert full.estimated  # the table-to-table drives
    for m in ("sequential", "parallel"):
        ev = evaluate_problem(Sources(problem="tour_tables"), Settings(prune=(m,)), world=geo)
        assert _steps(ev, m) == _steps(full, m)
        assert ev.chosen(m).value(m) == full.chosen(m).value(m)
        assert ev.search.plans < full.search.plans / 10


# --------------------------------------------------------------------------- a generated problem


def _generated_tour(tmp_path, seed: int) -> str:
    """The door scenario followed by a seeded random visit of two more areas (the plan counts multiply)."""
    areas = ["preManipulationAreaSouthTable1", "preManipulationAreaSouthTable2", "preManipulationAreaSouthTable3",
             "preManipulationAreaEastCounter1"]
    visit = random.Random(seed).sample(areas, 2)
    text = (paths.PROBLEMS / "door.lisp").read_text()
    old = "((drive_to preManipulationAreaSouthTable4)))"
    assert text.count(old) == 1
    tasks = " ".join(f"(drive_to {a})" for a in ["preManipulationAreaSouthTable4", *visit])
    path = tmp_path / f"tour{seed}.lisp"
    path.write_text(text.replace("(defproblem door", f"(defproblem tour{seed}").replace(old, f"({tasks}))"))
    return str(path)


@pytest.mark.parametrize("seed", [1, 2])
def test_pruned_choices_equal_the_exhaustive_ones_on_a_generated_tour(tmp_path, seed):
    problem = _generated_tour(tmp_path, seed)
    geo = world_geometry(None)
    for schedule in ("nested", "earliest"):
        for unknown in ("zero", "skip"):
            full = _exhaustive(problem, unknown, schedule, geo)
            assert full.search.plans == 54 * 3 * 3
            for m in METRICS:
                ev = evaluate_problem(Sources(problem=problem), Settings(unknown=unknown, schedule=schedule,
                                                                         prune=(m,)), world=geo)
                assert _steps(ev, m) == _steps(full, m), (seed, schedule, unknown, m)
                assert ev.search.plans < full.search.plans


# --------------------------------------------------------------------------- the command


def test_evaluate_prune_json():
    full = json.loads(CliRunner().invoke(main, ["evaluate", "--problem", "door", "--format", "json"]).stdout)
    r = CliRunner().invoke(main, ["evaluate", "--problem", "door", "--prune", "--format", "json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["best"]["steps"] is None and doc["best"]["sequential"] is None
    chosen = next(p for p in doc["plans"] if p["plan"] == doc["best"]["parallel"])["actions"]
    assert chosen == next(p for p in full["plans"] if p["plan"] == full["best"]["parallel"])["actions"]  # plan A, Listing 6.3
    assert doc["search"]["prune"] == ["parallel"] and doc["search"]["pruned"] > 0
    assert full["search"] == {"plans": 54, "pruned": 0, "expansions": full["search"]["expansions"], "prune": [],
                              "method": "exhaustive", "merged": 0, "automatic": False, "distinct": None}
    assert doc["search"]["method"] == "optimise" and doc["search"]["distinct"] == 27  # chapter 6.2: 27 plans


def test_evaluate_prune_text_and_errors():
    r = CliRunner().invoke(main, ["evaluate", "--problem", "door", "--prune", "--metric", "M2"])
    assert r.exit_code == 0, r.output
    assert "M2 (sequential) chooses plan" in r.stdout and " with 63.8 (74.5) cost and 6 steps:" in r.stdout
    assert "not computed" in r.stdout and "Optimised exactly for sequential over the merged search space" in r.stdout
    bad = CliRunner().invoke(main, ["evaluate", "--problem", "door", "--prune", "--metric", "quantile:0.9"])
    assert bad.exit_code == 2 and bad.stderr.startswith("plev: error: --prune: ") and len(bad.stderr.splitlines()) == 1
