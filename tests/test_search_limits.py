"""Limits of the search and of proofs (issue 11.3), and the memo's exactness (issue 12.3).

Expectations are derived by hand from the domains in each test (the derivation is in the
comment); limits are the documented constants of plev_cli.shop2.search/prover."""

from __future__ import annotations

import sys
import time
import tracemalloc

import pytest
from shop2_text import program_and_problem, source_of

from plev_cli.errors import PlanningError
from plev_cli.shop2.prover import PROOF_DEPTH_LIMIT
from plev_cli.shop2.search import SearchOptions, SearchStats, find_plans
from plev_cli.shop2.tasks import NESTING_LIMIT


def load(text: str):
    """The compiled domain and first problem of a SHOP2 text (read through a real file)."""
    return program_and_problem(text)


def run(text: str, **options):
    """(plans as step tuples, stats) of a search with the given options."""
    program, problem = load(text)
    stats = SearchStats()
    plans = [p.steps for p in find_plans(program, problem, SearchOptions(stats=stats, **options))]
    return plans, stats


LEFT_RECURSION = """
(defdomain lr ((:operator (!a) () () ()) (:method (g) () ((g) (!a)))))
(defproblem p lr () ((g)))
"""


def _peak_bytes(text: str, **options) -> int:
    tracemalloc.start()
    try:
        run(text, **options)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_left_recursion_ends_at_the_depth_limit_without_a_plan():
    # (g) → ((g) (!a)) forever: every level is a method expansion, so the only node at depth
    # 2000 is cut, once, and nothing else is left to try
    plans, stats = run(LEFT_RECURSION, depth_limit=2000)
    assert plans == []
    assert stats.depth_cutoffs == 1 and stats.stopped == "depth-limit"
    assert stats.expansions == 2000


def test_left_recursion_costs_memory_linear_in_depth():
    # the network at depth d is (g) followed by d (!a): copied per level it would cost d²/2
    # cells (4× for 2× the depth); shared, the cost per level is constant (2×, plus noise)
    small = _peak_bytes(LEFT_RECURSION, depth_limit=4000)
    large = _peak_bytes(LEFT_RECURSION, depth_limit=8000)
    assert large < 2.6 * small


BRANCHING = """
(defdomain br ((:operator (!a) () () ()) (:operator (!b) () () ())
  (:method (g) () ((!a) (g)))
  (:method (g) () ((!b) (g)))))
(defproblem p br () ((g)))
"""


def test_branching_recursion_without_state_change_stops_at_the_loop_check():
    # after (!a) or (!b) the state and the network are the root's again: both children are cut
    start = time.process_time()
    plans, stats = run(BRANCHING)
    assert time.process_time() - start < 5  # CPU seconds: the work, not the machine's load
    assert plans == [] and stats.stopped == "loop-check" and stats.loop_cutoffs == 2


def test_the_loop_check_keeps_the_plans_that_leave_the_loop():
    # (g): method 1 gives ((!a) (g)); after (!a) the node repeats the root and is cut.
    # Method 2 gives ((!b)): the one plan.
    text = """
(defdomain esc ((:operator (!a) () () ()) (:operator (!b) () () ())
  (:method (g) () ((!a) (g)))
  (:method (g) () ((!b)))))
(defproblem p esc () ((g)))
"""
    plans, stats = run(text)
    assert plans == [(("!B",),)]
    assert stats.loop_cutoffs == 1 and stats.stopped == "loop-check"
    # without the check the same search runs down to the depth limit: (!a)^k (!b) for k < limit/2
    plans, stats = run(text, loop_check=False, depth_limit=40)
    assert len(plans) == 20 and plans[-1] == (("!B",),) and stats.stopped == "depth-limit"


def test_a_search_without_limits_reports_nothing_stopped():
    plans, stats = run("(defdomain d ((:operator (!a) () () ()) (:method (g) () ((!a)))))\n"
                       "(defproblem p d () ((g)))")
    assert plans == [(("!A",),)] and stats.stopped == ""


def test_plans_stream_in_memory_independent_of_their_number():
    # 16 tasks (c), each done by (!x) or (!y): 2^16 plans.  Taken one at a time, the memory
    # in use after 16,000 plans must be what it was after 4,000 (Python's free lists keep up to
    # 2,000 objects of a kind, so the first thousands are not compared).
    program, problem = load("(defdomain m ((:operator (!x) () () ()) (:operator (!y) () () ())"
                            " (:method (c) () ((!x))) (:method (c) () ((!y)))))\n"
                            f"(defproblem p m () ({' '.join(['(c)'] * 16)}))")
    in_use = {}
    tracemalloc.start()
    try:
        for count, _plan in enumerate(find_plans(program, problem, SearchOptions()), 1):
            if count in (4000, 16000):
                in_use[count] = tracemalloc.get_traced_memory()[0]
            if count == 16000:
                break
    finally:
        tracemalloc.stop()
    assert in_use[16000] < 1.2 * in_use[4000]


def test_an_axiom_that_never_ends_stops_at_the_proof_depth_limit_with_its_position():
    text = """(defdomain la ((:operator (!a) ((loop x)) () ())
  (:- (loop ?x) ((loop ?x)))))
(defproblem p la () ((!a)))"""
    with pytest.raises(PlanningError) as e:
        run(text)
    message = str(e.value)
    assert f"deeper than {PROOF_DEPTH_LIMIT} goals" in message
    assert ":2:" in message.split(": ")[0] + ":"   # the axiom's line


def test_deep_finite_proofs_need_no_raised_recursion_limit():
    # (reach n0) walks a chain of 3000 facts through the axiom: far deeper than Python's
    # default 1000 frames; the proof must succeed and leave the interpreter's limit as it was
    facts = " ".join(f"(next n{i} n{i + 1})" for i in range(3000))
    text = f"""(defdomain ch ((:operator (!go) ((reach n0)) () ())
  (:- (reach ?x) ((end ?x)) ((next ?x ?y) (reach ?y)))))
(defproblem p ch ({facts} (end n3000)) ((!go)))"""
    limit = sys.getrecursionlimit()
    plans, _ = run(text)
    assert plans == [(("!GO",),)]
    assert sys.getrecursionlimit() == limit


def test_the_time_limit_holds_inside_one_long_proof():
    # one precondition joining four predicates of 60 facts: 60^4 ≈ 13 million candidates, all
    # inside a single proof; the search must stop at the limit, not after the proof
    facts = " ".join(f"(n {i})" for i in range(60))
    text = f"""(defdomain j ((:operator (!a) ((n ?a) (n ?b) (n ?c) (n ?d) (eval nil)) () ())))
(defproblem p j ({facts}) ((!a)))"""
    start = time.perf_counter()
    plans, stats = run(text, time_limit=0.3)
    assert time.perf_counter() - start < 5
    assert plans == [] and stats.stopped == "time-limit"


def test_memoised_answers_follow_the_order_of_the_facts():
    # SEMANTICS 2: all answers come oldest fact first.  (!touch a) deletes and adds (at a) back,
    # so the same facts come back in another order, (at b) (at a): the second (pick) must
    # take b first, although the state's content is the same as for the first (pick).
    text = """
(defdomain o ((:operator (!touch ?x) () ((at ?x)) ((at ?x)))
  (:operator (!go ?x) () () ())
  (:method (pick) ((at ?x)) ((!go ?x)))))
(defproblem p o ((at a) (at b)) ((pick) (!touch a) (pick)))
"""
    plans, _ = run(text, which="first")
    assert plans == [(("!GO", "A"), ("!TOUCH", "A"), ("!GO", "B"))]


def test_memoised_not_is_answered_again_when_the_state_changes():
    # (!put) adds (busy); afterwards (not (busy)) must fail: the second (free) has no method
    # whose precondition holds, so the only plan does (free) once before (!put)
    text = """
(defdomain n ((:operator (!put) () () ((busy)))
  (:operator (!ok) () () ())
  (:method (free) ((not (busy))) ((!ok)))
  (:method (both) () ((free) (!put) (free)))
  (:method (once) () ((free) (!put)))))
(defproblem p n () ((once)))
(defproblem q n () ((both)))
"""
    plans, _ = run(text)
    assert plans == [(("!OK",), ("!PUT",))]
    program, _ = load(text)
    src_q = load_source_text(text)[1]
    assert [p.steps for p in find_plans(program, src_q, SearchOptions())] == []


def load_source_text(text: str):
    return source_of(text).problems


def test_a_network_nested_past_the_limit_stops_with_the_methods_position():
    # (g) → (:unordered (:ordered (g) (!a)) (!b)): each reduction of the inner (g) puts a new
    # unordered list inside the ordered one, two levels deeper every time, until NESTING_LIMIT
    text = """(defdomain nest ((:operator (!a) () () ()) (:operator (!b) () () ())
  (:method (g) () (:unordered (:ordered (g) (!a)) (!b)))))
(defproblem p nest () ((g)))"""
    with pytest.raises(PlanningError) as e:
        run(text)
    assert f"deeper than the limit of {NESTING_LIMIT} levels" in str(e.value)
    assert ":2:" in str(e.value)   # the method's line
