"""A tidy-up SHOP2 domain and problem, generated: a robot puts N objects away in any order.

Each object lies at its own spot and belongs in its own cupboard (spots, cupboards and the robot's
start all differ), so putting one away is always six steps: move to the spot, pick the object up,
move to its cupboard, open it, place the object, close it.  The top method chooses which misplaced
object comes next (one reduction per object), so there are N! plans of 6·N steps each (N = 7: 5,040
plans of 42 steps).  Written for bench/bench_tidyup.py; nothing here comes from another project.
"""

from __future__ import annotations

from math import factorial

DOMAIN = """\
(defdomain tidyup
  ((:operator (!move ?from ?to) ((robot-at ?from)) ((robot-at ?from)) ((robot-at ?to)))
   (:operator (!pick ?o ?l) ((robot-at ?l) (at ?o ?l) (hand-empty))
              ((at ?o ?l) (hand-empty)) ((holding ?o)))
   (:operator (!open ?c) ((robot-at ?c) (closed ?c)) ((closed ?c)) ((open ?c)))
   (:operator (!place ?o ?c) ((robot-at ?c) (holding ?o) (open ?c))
              ((holding ?o)) ((at ?o ?c) (hand-empty) (put-away ?o)))
   (:operator (!close ?c) ((robot-at ?c) (open ?c)) ((open ?c)) ((closed ?c)))
   (:method (goto ?to)
     here ((robot-at ?to)) ()
     there ((robot-at ?from)) ((!move ?from ?to)))
   (:method (put-away ?o)
     ((at ?o ?spot) (home ?o ?c))
     (:ordered (goto ?spot) (!pick ?o ?spot) (goto ?c) (!open ?c) (!place ?o ?c) (!close ?c)))
   (:method (tidy)
     some ((object ?o) (not (put-away ?o)))
     (:ordered (put-away ?o) (tidy))
     none () ())))
"""


def problem(n: int) -> str:
    """The problem with ``n`` objects, named ``tidy-N``."""
    facts = ["(robot-at door)", "(hand-empty)"]
    for i in range(1, n + 1):
        facts += [f"(object o{i})", f"(at o{i} spot{i})", f"(home o{i} cupboard{i})", f"(closed cupboard{i})"]
    return f"(defproblem tidy-{n} tidyup\n  ({' '.join(facts)})\n  ((tidy)))\n"


def plan_count(n: int) -> int:
    """How many plans the problem has: one per order of the objects."""
    return factorial(n)


def plan_length(n: int) -> int:
    """Steps in every plan: six per object."""
    return 6 * n
