"""Finished subtrees replayed (plev_cli/shop2/reuse.py): the search over a DAG finds exactly the
plans of the search over the tree — the same steps, costs and order, under every limit.

The reference is the same search with ``reuse=False`` (every node searched again), which the
conformance suites pin to SHOP3's recorded outputs; the plan counts of the RACE problems are
the thesis's arithmetic (54 decompositions of the door, three drives per further leg)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shop2_text import program_and_problem

from plev_cli import paths
from plev_cli.evaluator.tours import Tour, tour_problem
from plev_cli.shop2.compiler import compile_domain
from plev_cli.shop2.loader import load
from plev_cli.shop2.search import SearchOptions, SearchStats, find_plans

DOMAIN = paths.DEFAULT_DOMAIN


def _plans(program, problem, **options):
    stats = SearchStats()
    plans = [(p.steps, p.costs, p.total_cost) for p in find_plans(program, problem,
                                                                  SearchOptions(stats=stats, **options))]
    return plans, stats


def _both(program, problem, **options):
    (with_reuse, stats), (without, plain) = (_plans(program, problem, reuse=True, **options),
                                             _plans(program, problem, reuse=False, **options))
    assert with_reuse == without
    assert stats.stopped == plain.stopped
    assert plain.reused == 0
    return with_reuse, stats


@pytest.mark.parametrize("name", paths.available_problems())
def test_every_shipped_problem_has_the_same_plans_with_and_without_reuse(name):
    domain, problem = load(DOMAIN, paths.resolve_problem(name))
    _both(compile_domain(domain), problem)


@pytest.mark.parametrize("legs", [1, 2, 3, 5])
def test_tours_have_the_same_plans_and_their_count_is_54_times_3_per_further_leg(tmp_path, legs):
    path = tmp_path / "tour.lisp"
    path.write_text(tour_problem(Tour(legs)))
    domain, problem = load(DOMAIN, path)
    plans, stats = _both(compile_domain(domain), problem)
    assert len(plans) == 54 * 3 ** (legs - 1)
    if legs > 1:   # the legs after the first start from states that earlier alternatives reached
        assert stats.reused > 0


def test_replay_stops_at_the_plan_limit_exactly():
    domain, problem = load(DOMAIN, paths.resolve_problem("tour_tables"))
    program = compile_domain(domain)
    full, _ = _plans(program, problem, reuse=False)
    for limit in (1, 7, 55, 1000):
        plans, stats = _both(program, problem, plan_limit=limit)
        assert plans == full[:limit] and stats.stopped == "plan-limit"


def test_depth_limits_cut_the_same_plans_with_and_without_reuse():
    domain, problem = load(DOMAIN, paths.resolve_problem("door"))
    program = compile_domain(domain)
    counts = set()
    for limit in range(1, 40):   # the door's deepest decomposition is within 40 levels
        plans, _ = _both(program, problem, depth_limit=limit)
        counts.add(len(plans))
    assert 0 in counts and 54 in counts and len(counts) > 2   # the limits cut at several depths


DEEP_DEAD_END = """
(defdomain dd (
  (:operator (!a) () () ())
  (:operator (!never) ((impossible)) () ())
  (:method (top) () ((!a) (x)))
  (:method (top) () ((pad) (x)))
  (:method (pad) () ((!a) (!a)))
  (:method (x) () ((!a)))
  (:method (x) () ((d1)))
  (:method (d1) () ((d2)))
  (:method (d2) () ((d3)))
  (:method (d3) () ((!never)))))
(defproblem p dd () ((top)))
"""


def test_a_dead_end_deeper_than_the_plans_keeps_its_depth_for_the_replay():
    # the node [x] is reached at depth 2 (after one !a) and again at depth 4 (pad's two !a); below
    # it the plan branch ends one level down, the dead end d1 → d2 → d3 → (!never) four levels
    # down.  At depth limit 8 the second [x] would reach level 8: the plain search cuts there, so
    # the replay must not skip that cut (both find (!a !a) and (!a !a !a), and report the limit)
    program, problem = program_and_problem(DEEP_DEAD_END)
    plans, stats = _both(program, problem, depth_limit=8)
    assert [len(steps) for steps, _, _ in plans] == [2, 3] and stats.stopped == "depth-limit"
    plans, stats = _both(program, problem, depth_limit=9)
    assert [len(steps) for steps, _, _ in plans] == [2, 3] and stats.stopped == "" and stats.reused == 1


LOOPING = """
(defdomain loops (
  (:operator (!on ?x) ((off ?x)) ((off ?x)) ((on ?x)))
  (:operator (!off ?x) ((on ?x)) ((on ?x)) ((off ?x)))
  (:operator (!done ?x) ((on ?x)) () ((done ?x)))
  (:method (flip ?x) ((off ?x)) ((!on ?x) (flip ?x)) ((on ?x)) ((!off ?x) (flip ?x)))
  (:method (flip ?x) ((on ?x)) ((!done ?x)))
  (:method (both) () (:unordered (flip a) (flip b)))))
(defproblem p loops ((off a) (off b)) ((both)))
"""


def test_a_domain_that_loops_gives_the_same_plans_and_cuts_with_and_without_reuse():
    # flip toggles forever; the loop check cuts a node that repeats its ancestor, and a subtree
    # with a cut below it is never kept, so reuse replays only what holds on every path
    program, problem = program_and_problem(LOOPING)
    plans, stats = _both(program, problem)
    assert plans and stats.stopped == "loop-check"


# --------------------------------------------------------------------------- random domains

CONSTANTS = ("a", "b")
PREDICATES = ("p", "q", "r")


@st.composite
def _domains(draw) -> str:
    """Small domains whose task hierarchy is acyclic (task k calls only tasks above k), so every
    search ends; unordered networks and reorderings of toggles make equal nodes on many paths."""
    atom = st.tuples(st.sampled_from(PREDICATES), st.sampled_from(CONSTANTS + ("?x",)))
    literal = st.tuples(st.booleans(), atom)

    def cond(lits):
        return " ".join(f"({p} {x})" if pos else f"(not ({p} {x}))" for pos, (p, x) in lits)

    ops = []
    for k in range(3):
        pre = draw(st.lists(literal, max_size=2))
        dels = draw(st.lists(atom, max_size=2))
        adds = draw(st.lists(atom, max_size=2))
        cost = draw(st.sampled_from(["", " 1", " 2.5", " 3"]))
        ops.append(f"(:operator (!o{k} ?x) ({cond(pre)}) ({' '.join(f'({p} {x})' for p, x in dels)}) "
                   f"({' '.join(f'({p} {x})' for p, x in adds)}){cost})")
    methods = []
    for k in range(3):
        for _ in range(draw(st.integers(1, 2))):
            branches = []
            for _ in range(draw(st.integers(1, 2))):
                pre = cond(draw(st.lists(literal, max_size=2)))
                subtasks = [f"(!o{draw(st.integers(0, 2))} {draw(st.sampled_from(CONSTANTS + ('?x',)))})"
                            for _ in range(draw(st.integers(0, 2)))]
                subtasks += [f"(t{j} {draw(st.sampled_from(CONSTANTS + ('?x',)))})"
                             for j in draw(st.lists(st.integers(k + 1, 3), max_size=2)) if j < 3]
                order = draw(st.sampled_from(["", ":unordered "]))
                branches.append(f"({pre}) ({order}{' '.join(subtasks)})")
            methods.append(f"(:method (t{k} ?x) {' '.join(branches)})")
    facts = draw(st.lists(st.tuples(st.sampled_from(PREDICATES), st.sampled_from(CONSTANTS)), max_size=4))
    tasks = " ".join(f"(t{draw(st.integers(0, 2))} {draw(st.sampled_from(CONSTANTS))})"
                     for _ in range(draw(st.integers(1, 3))))
    return (f"(defdomain rnd ({' '.join(ops + methods)}))\n"
            f"(defproblem pr rnd ({' '.join(f'({p} {x})' for p, x in facts)}) (:unordered {tasks}))\n")


@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(_domains())
def test_random_domains_have_the_same_plans_with_and_without_reuse(text):
    program, problem = program_and_problem(text)
    plans, _ = _both(program, problem)
    for limit in (1, 3):
        _both(program, problem, plan_limit=limit)
    for depth in (2, 4):
        _both(program, problem, depth_limit=depth)
    _both(program, problem, which="first")
    _both(program, problem, encoding="plain")


def test_the_time_limit_stops_a_long_replay():
    # 2^12 plans, all but the first few replayed: the four (a-or-b) choices of each later level
    # lead to equal nodes, so the search expands a few dozen nodes and replays the rest; the clock
    # must still be read while plans are replayed
    levels = 12
    text = ("(defdomain two ((:operator (!a) () () ()) (:operator (!b) () () ())"
            " (:method (c) () ((!a))) (:method (c) () ((!b)))))\n"
            f"(defproblem p two () ({' '.join(['(c)'] * levels)}))\n")
    program, problem = program_and_problem(text)
    plans, stats = _plans(program, problem, time_limit=1e-9)
    assert stats.stopped == "time-limit" and len(plans) < 2 ** levels
    plans, stats = _plans(program, problem)
    assert len(plans) == 2 ** levels and stats.reused > 0 and stats.expansions < 100


# --------------------------------------------------------------------------- facts in another order

def _tidyup(n: int) -> str:
    """bench/tidyup.py's domain and problem with ``n`` objects."""
    spec = importlib.util.spec_from_file_location("tidyup", Path(__file__).resolve().parent.parent / "bench" / "tidyup.py")
    assert spec is not None and spec.loader is not None
    tidyup = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tidyup)
    return tidyup.DOMAIN + tidyup.problem(n)


def test_the_same_facts_in_another_order_replay_where_no_query_reads_their_order():
    # putting o1 then o2 away, or o2 then o1, leaves the same facts in another order; below, every
    # query meets at most one fact of a changing predicate (the robot's place, an object's place),
    # so the subtree found once is replayed: n! plans of 6n steps, as without reuse
    program, problem = program_and_problem(_tidyup(5))
    plans, stats = _both(program, problem)
    assert len(plans) == 120 and {len(steps) for steps, _, _ in plans} == {30}
    assert stats.reused > 0


ORDER_READ = """
(defdomain order-read (
  (:operator (!put ?o) ((loose ?o)) ((loose ?o)) ((put ?o)))
  (:operator (!say ?o) () () ())
  (:method (put-all) ((loose ?o)) (:ordered (!put ?o) (put-all)) () ())
  (:method (report) ((put ?o)) ((!say ?o)))
  (:method (top) () (:ordered (put-all) (report)))))
(defproblem p order-read ((loose a) (loose b) (loose c)) ((top)))
"""


def test_a_subtree_that_reads_the_facts_order_is_replayed_only_for_the_same_order():
    # report has one reduction per put fact, in the facts' order, which depends on the order the
    # objects were put: nodes with the same facts in another order have different plans below
    program, problem = program_and_problem(ORDER_READ)
    plans, _ = _both(program, problem)
    assert len(plans) == 6 * 3
    assert len({tuple(steps[3:]) for steps, _, _ in plans}) == 3
    _both(program, problem, encoding="plain")
