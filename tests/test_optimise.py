"""The exact optimiser (optimise.py over the merged search space of space.py, frontiers of frontier.py):
the same choice, value and plan number as the exhaustive search, for every metric and both schedules, on
every shipped problem, on generated tours and on a domain built to have many equivalent search nodes;
admissible bounds; the merged space's counts equal the enumeration's."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given
from hypothesis import settings as hsettings
from hypothesis import strategies as st

from plev_cli import paths
from plev_cli.analysis.drives import world_geometry
from plev_cli.cli import main
from plev_cli.evaluator.choice.evaluation import DistinctPlan, Settings, choose, distinct_plans, evaluate_plan
from plev_cli.evaluator.choice.metrics import METRICS, SCHEDULE_MODES
from plev_cli.evaluator.choice.optimise import arcs, optimise, remaining, start_frontier
from plev_cli.evaluator.durations.sources import DurationTable, Estimate
from plev_cli.evaluator.parallel.parallelize import load_resources
from plev_cli.evaluator.pipeline import Sources, evaluate_problem, load_problem, plan_problem
from plev_cli.evaluator.tours import Tour, tour_problem
from plev_cli.shop2 import search
from plev_cli.shop2 import space as space_module
from plev_cli.shop2.space import explore

SHIPPED = paths.available_problems()
GEO = world_geometry(None)


def _write_tour(tmp_path, legs: int) -> str:
    path = tmp_path / f"tour{legs}.lisp"
    path.write_text(tour_problem(Tour(legs)))
    return str(path)


def _exhaustive(problem: str, unknown: str, world=None, table=None, resources=None, domain=None):
    return evaluate_problem(Sources(problem=problem, domain=domain, resources=resources),
                            Settings(unknown=unknown, large=None), world=world, table=table)


def _agree(full, problem: str, unknown: str, world=None, table=None, resources=None, domain=None) -> None:
    """The optimiser's choice for every metric and schedule is the exhaustive one: same plan, number,
    decompositions and value (exactly for M1 and earliest M3, within the tie tolerance otherwise)."""
    for schedule in SCHEDULE_MODES:
        settings = Settings(unknown=unknown, schedule=schedule, large=None)
        for m in METRICS:
            expected = choose(full.plans, m, settings)
            ev = evaluate_problem(Sources(problem=problem, domain=domain, resources=resources),
                                  replace(settings, prune=(m,)), world=world, table=table)
            assert ev.search.method == "optimise" and ev.search.prune == (m,)
            got = ev.chosen(m)
            if expected is None:
                assert got is None, (problem, schedule, m)
                continue
            want = full.plans[expected]
            where = (problem, unknown, schedule, m)
            assert got is not None and got.steps == want.steps, where
            assert got.number == want.number == expected + 1, where
            assert got.decompositions == want.decompositions, where
            assert got.value(m, schedule) == pytest.approx(want.value(m, schedule), rel=1e-12), where
            assert ev.decompositions == full.decompositions
            assert ev.search.distinct == len(full.plans)


@pytest.mark.parametrize("problem", SHIPPED)
@pytest.mark.parametrize("unknown", ["zero", "skip"])
def test_the_optimiser_chooses_what_the_exhaustive_search_does_on_every_shipped_problem(problem, unknown):
    world = GEO if unknown == "zero" else None  # tour_tables' table-to-table drives: estimated, or skipped
    _agree(_exhaustive(problem, unknown, world), problem, unknown, world)


@pytest.mark.parametrize("legs", [2, 3, 4, 6])  # 5 legs is tour_tables (tests/test_scenario.py)
def test_the_optimiser_chooses_what_the_exhaustive_search_does_on_generated_tours(tmp_path, legs):
    problem = _write_tour(tmp_path, legs)
    full = _exhaustive(problem, "zero", GEO)
    assert full.decompositions == 54 * 3 ** (legs - 1)  # the door's 54, then three ways per further leg
    _agree(full, problem, "zero", GEO)


@pytest.mark.parametrize("problem", ["door", "tour_tables", "pepper_mill4", "serve_pepper_mill4"])
def test_the_merged_space_counts_and_numbers_every_plan_as_the_enumeration_does(problem):
    loaded = load_problem(Sources(problem=problem))
    space = explore(loaded.program, loaded.problem)
    raw = [p.steps for p in search.find_plans(loaded.program, loaded.problem)]
    plans = distinct_plans(raw)
    assert space.decompositions() == len(raw)
    assert space.distinct(frozenset([0])) == len(plans)
    for number, plan in enumerate(plans, start=1):
        assert space.paths_spelling(plan.steps) == plan.count
        assert space.number(space.first_path(plan.steps)) == number
    assert space.first_path((("!NO_SUCH_STEP",),)) is None
    assert space.size == space.expanded + 1 - space.merged  # the root, and each child not merged


# --------------------------------------------------------------------------- bounds


def _all_paths(space):
    """Every root-to-leaf path of the merged space, in the planner's order (small spaces only)."""
    def walk(node, prefix):
        if space.leaf[node]:
            yield prefix + [(node, None)]
        for i, e in enumerate(space.edges[node]):
            yield from walk(e.child, prefix + [(node, i)])
    yield from walk(0, [])


def _steps_and_effects(space, path):
    taken = [space.edges[c][k] for c, k in path if k is not None and space.edges[c][k].step is not None]
    return tuple(e.step for e in taken), [e.effects for e in taken]


def _check_bounds(problem: str, table) -> None:
    """At every prefix of every plan, the bound is at most the plan's value as the evaluator computes it."""
    loaded = load_problem(Sources(problem=problem))
    space, model = explore(loaded.program, loaded.problem), load_resources()
    arcs_ = arcs(space, table, model, "zero")
    rests = {m: remaining(space, arcs_, len(model.resources), m == "steps") for m in METRICS}  # per metric, not per path
    for path in _all_paths(space):
        steps, effects = _steps_and_effects(space, path)
        plan = evaluate_plan(0, DistinctPlan(steps, 1), effects, table, model)
        for schedule in SCHEDULE_MODES:
            for m in METRICS:
                rest = rests[m]
                frontier = start_frontier(m, schedule, len(model.resources), arcs_.collapse)
                value = plan.value(m, schedule)
                for node, k in path:
                    assert frontier.bound(rest[node]) <= value * (1 + 1e-12), (problem, m, schedule, steps)
                    if k is not None and arcs_.costs[node][k] is not None:
                        frontier = frontier.after(arcs_.costs[node][k])
                assert frontier.value() == pytest.approx(value, rel=1e-12)  # the frontier recomputes the plan


def _ground_steps(problem: str) -> list[tuple]:
    loaded = load_problem(Sources(problem=problem))
    space = explore(loaded.program, loaded.problem)
    return sorted({e.step for edges in space.edges for e in edges if e.step is not None})


DOOR_STEPS = _ground_steps("door")
# a few values drawn often, so that ties (which the exhaustive search breaks by plan order) come up
DURATION = st.one_of(st.sampled_from([0.0, 1.0, 2.5, 10.0]), st.floats(0.0, 60.0, allow_nan=False))


def _random_table(values) -> DurationTable:
    return DurationTable({(s[0], s[1:]): Estimate(v, None, 1, "csv") for s, v in zip(DOOR_STEPS, values)})


@hsettings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(DURATION, min_size=len(DOOR_STEPS), max_size=len(DOOR_STEPS)))
def test_bounds_are_admissible_and_the_choice_exact_for_any_durations(values):
    table = _random_table(values)
    _check_bounds("door", table)
    planned = plan_problem(Sources(problem="door"))
    full = evaluate_problem(Sources(problem="door"), Settings(large=None), table=table, planned=planned)
    _agree(full, "door", "zero", table=table)


def test_bounds_are_admissible_on_a_tour_with_estimated_drives(tmp_path):
    from_csv = evaluate_problem(Sources(problem=_write_tour(tmp_path, 2)), Settings(large=None), world=GEO)
    _check_bounds(_write_tour(tmp_path, 2), from_csv.durations)


# --------------------------------------------------------------------------- many equivalent nodes

# Two lanes per leg, decomposed in either order and interleaved (:unordered), each lane fast (prepare, then
# go: two steps) or slow (one step), then a step that needs both lanes.  Every way through a leg ends in the
# same state and network, and so does every interleaving in between: the space merges most of its nodes.
LANES = """
(defdomain lanes
  ((:operator (!left_prep ?x) () () ((left_ready ?x)))
   (:operator (!left_fast ?x) ((left_ready ?x)) ((left_ready ?x)) ((left_done ?x)))
   (:operator (!left_slow ?x) () () ((left_done ?x)))
   (:operator (!right_prep ?x) () () ((right_ready ?x)))
   (:operator (!right_fast ?x) ((right_ready ?x)) ((right_ready ?x)) ((right_done ?x)))
   (:operator (!right_slow ?x) () () ((right_done ?x)))
   (:operator (!sync ?x) ((left_done ?x) (right_done ?x)) () ((synced ?x)))
   (:method (left ?x) () ((!left_prep ?x) (!left_fast ?x)))
   (:method (left ?x) () ((!left_slow ?x)))
   (:method (right ?x) () ((!right_prep ?x) (!right_fast ?x)))
   (:method (right ?x) () ((!right_slow ?x)))
   (:method (leg ?x) () ((:unordered (left ?x) (right ?x)) (!sync ?x)))))

(defproblem three_legs lanes () ((leg a) (leg b) (leg c)))
"""
LANE_RESOURCES = {"resources": ["left", "right"], "default": "all", "operators": {
    **{f"!{side}_{kind}": {"uses": [side]} for side in ("left", "right") for kind in ("prep", "fast", "slow")},
    "!sync": {"uses": "all"}}}
# M2: the left lane is faster prepared (1 + 2 < 4); the right lane ties (1 + 2 = 3), so the order of the
# plans decides; M1 prefers the slow lanes (one step each); M3 runs the lanes side by side.
LANE_DURATIONS = {"!LEFT_PREP": 1.0, "!LEFT_FAST": 2.0, "!LEFT_SLOW": 4.0, "!RIGHT_PREP": 1.0, "!RIGHT_FAST": 2.0,
                  "!RIGHT_SLOW": 3.0, "!SYNC": 1.0}


def test_merging_equivalent_nodes_never_drops_the_optimum(tmp_path):
    domain = tmp_path / "lanes.lisp"
    domain.write_text(LANES)
    resources = tmp_path / "lanes.json"
    resources.write_text(json.dumps(LANE_RESOURCES))
    table = DurationTable({(op, (x,)): Estimate(d, None, 1, "csv") for op, d in LANE_DURATIONS.items()
                           for x in ("A", "B", "C")})
    loaded = load_problem(Sources(problem=str(domain), domain=str(domain)))
    space = explore(loaded.program, loaded.problem)
    # per leg, the lanes' steps interleave in C(4,2) = 6 ways when both are fast, C(3,1) = 3 when one is,
    # 2 when neither is: 14 ways, 14**3 = 2744 plans, all distinct; the graph grows with the legs instead
    assert space.decompositions() == 14 ** 3 and space.size < 100 and space.merged > 0
    full = _exhaustive(str(domain), "zero", table=table, resources=str(resources), domain=str(domain))
    assert len(full.plans) == 14 ** 3
    _agree(full, str(domain), "zero", table=table, resources=str(resources), domain=str(domain))
    model = load_resources(resources)
    for schedule in SCHEDULE_MODES:  # without bounds for the remaining network only merging cuts the search
        settings = Settings(schedule=schedule, large=None)
        found = optimise(space, table, model, settings, METRICS, bounds=False)
        assert found.merged > space.size  # (node, frontier) pairs merged into a dominating one
        for m in METRICS:
            want = full.plans[choose(full.plans, m, settings)]
            got = found.plans[found.choices[m]]
            assert (got.steps, got.number) == (want.steps, want.number), (schedule, m)


# --------------------------------------------------------------------------- the command


def test_a_large_space_is_optimised_by_default_and_says_so(tmp_path):
    problem = tmp_path / "tour7.lisp"
    problem.write_text(tour_problem(Tour(7)))  # 54 * 3**6 = 39366 decompositions > Settings.large
    r = CliRunner().invoke(main, ["evaluate", "--problem", str(problem), "--estimate-unknown"])
    assert r.exit_code == 0, r.output
    assert "The plan space is large (39366 decompositions): optimised instead of enumerated" in r.stdout
    r = CliRunner().invoke(main, ["evaluate", "--problem", str(problem), "--estimate-unknown", "--format", "json"])
    doc = json.loads(r.stdout)
    assert doc["search"]["automatic"] and doc["search"]["method"] == "optimise"
    assert doc["search"]["expansions"] > 0 and doc["search"]["merged"] > 0
    chosen = next(p for p in doc["plans"] if p["plan"] == doc["best"]["parallel"])  # "best" names plan numbers
    assert {"plan", "sequential", "parallel"} <= set(chosen) and chosen["plan"] >= 1
    assert all(doc["best"][m] is not None for m in METRICS)


def test_prune_keeps_the_plan_numbers_of_the_exhaustive_listing():
    full = json.loads(CliRunner().invoke(main, ["evaluate", "--problem", "door", "--format", "json"]).stdout)
    for metric in ("steps", "sequential", "parallel"):
        r = CliRunner().invoke(main, ["evaluate", "--problem", "door", "--prune", "--metric", metric,
                                      "--format", "json"])
        doc = json.loads(r.stdout)
        mine = next(p for p in doc["plans"] if p["plan"] == doc["best"][metric])
        theirs = full["plans"][full["best"][metric] - 1]   # the full listing is in planner order, #1 first
        assert mine["plan"] == theirs["plan"] == full["best"][metric] == doc["best"][metric]
        assert mine["actions"] == theirs["actions"]
    text = CliRunner().invoke(main, ["evaluate", "--problem", "door", "--prune"]).stdout
    assert text.startswith(f"M3 (parallel) chooses plan #{full['best']['parallel']} of 27:")


def test_a_domain_with_internal_operators_falls_back_to_the_planners_branch_and_bound(tmp_path):
    domain = tmp_path / "lanes.lisp"  # a leg notes (!!note ?x), an internal operator, before its lanes
    domain.write_text(LANES.replace("(:method (leg ?x) () ((:unordered", "(:operator (!!note ?x) () () ())\n"
                                    "   (:method (leg ?x) () ((!!note ?x) (:unordered"))
    resources = tmp_path / "lanes.json"
    resources.write_text(json.dumps(LANE_RESOURCES))
    table = DurationTable({(op, (x,)): Estimate(d, None, 1, "csv") for op, d in LANE_DURATIONS.items()
                           for x in ("A", "B", "C")})
    sources = Sources(problem=str(domain), domain=str(domain), resources=str(resources))
    full = evaluate_problem(sources, Settings(large=None), table=table)
    for m in METRICS:
        ev = evaluate_problem(sources, Settings(prune=(m,)), table=table)
        assert ev.search.method == "branch-and-bound" and all(p.number is None for p in ev.plans)
        assert ev.chosen(m).steps == full.chosen(m).steps


def test_a_plan_the_count_is_too_large_for_keeps_no_number(monkeypatch):
    monkeypatch.setattr(space_module, "SET_LIMIT", 0)  # no set of nodes may be counted over
    ev = evaluate_problem(Sources(problem="door"), Settings(prune=("parallel",)))
    full = _exhaustive("door", "zero")
    assert ev.chosen("parallel").steps == full.chosen("parallel").steps
    assert ev.chosen("parallel").number is None and ev.search.distinct is None
