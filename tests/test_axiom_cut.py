"""Which axiom activation a branch's commit belongs to (SHOP3 4.3.1's theorem prover, read off the
oracle: ../shared/tools/shop3-oracle/run.sh on the domain below, answers in the comments).

An axiom commits to the first branch whose body holds: when the caller's remaining goals then fail,
its later branches are not tried.  SHOP3 signals the commit and the innermost axiom proof running
takes it, so a branch whose body is itself proved by an axiom commits that inner axiom, and the
outer axiom goes on to its next branch.  The last branch here calls ``(<= :kw 1)``: reaching it is
an error, which tells that the branch was tried."""

from __future__ import annotations

import pytest
from shop2_text import program_and_problem

from plev_cli.errors import PlanningError
from plev_cli.shop2.search import SearchOptions, find_plans

DOMAIN = """
(defdomain axh (
  (:operator (!op ?x) () () ())
  (:- (ch ?x) b1 ((kw2 ?x)) tested ((call <= ?x 1)))
  (:- (kw2 :kw) nil)
  (:- (ci ?x) b1 ((val ?x)) tested ((call <= ?x 1)))
  (:- (cj ?x) b1 ((kw3 ?x)) tested ((call <= ?x 1)))
  (:- (kw3 :kw) ((val :kw)))
  (:- (cl ?x) b1 () tested ((call <= ?x 1)))
  (:- (ax ?v) b1 ((assign ?v 1)) b2 ((assign ?v 2)))
  (:method (t1) ((ch :kw) (call = 1 2)) ((!op t1)))
  (:method (t2) ((ci :kw) (call = 1 2)) ((!op t2)))
  (:method (t3) ((cj :kw) (call = 1 2)) ((!op t3)))
  (:method (t5) ((cl :kw) (call = 1 2)) ((!op t5)))
  (:method (t6) ((ax ?v) (call = ?v 2)) ((!op ?v)))))
"""


def _plans(task: str) -> list:
    program, problem = program_and_problem(DOMAIN + f"(defproblem p axh ((val :kw)) (({task})))\n")
    return list(find_plans(program, problem, SearchOptions(which="all")))


@pytest.mark.parametrize("task", ["t1", "t3"])
def test_a_body_proved_by_another_axiom_does_not_commit_its_own_axiom(task):
    # SHOP3: status error, "The value :KW is not of type REAL" (the tested branch ran)
    with pytest.raises(PlanningError, match="not a number"):
        _plans(task)


@pytest.mark.parametrize("task", ["t2", "t5", "t6"])
def test_a_body_of_facts_or_nothing_commits(task):
    # SHOP3: complete, 0 plans (t6: the branch binding ?v to 2 is never tried)
    assert _plans(task) == []
