"""Record SHOP3 4.3.1's answers to find-plans' other modes for the cases in CASES.

    python tests/data/shop3/modes/record.py CORE ORACLE_TOOLS [CASE ...]

CORE is the shop3.core the oracle's setup.sh built, ORACLE_TOOLS the folder of its dump.lisp
(../shared/tools/shop3-oracle).  Each case's runs are one SBCL process: the domain and problem files
are loaded in SHOP-USER, then driver.lisp calls ``find-plans`` with each run's ``:which``,
``:optimize-cost`` and ``:plan-tree`` (``:verbose 0``, ``:time-limit 30``) and prints the plans (and
trees) as JSON; the answers are written to CASE.json beside this script."""

from __future__ import annotations

import gzip
import json
import subprocess
import sys
import tempfile
from pathlib import Path

LARGE = 1_000_000   # bytes of JSON above which a recording is written as CASE.json.gz

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[3]
SHARED = REPO.parent / "shared"

# the modes without and with branch and bound (B: the case's bound), and with trees
PLAIN = ["all nil nil", "shallowest nil nil", "all-shallowest nil nil", "id-first nil nil", "id-all nil nil"]
BNB = ["first t nil", "all t nil", "first B nil", "all B nil", "shallowest t nil", "all-shallowest t nil",
       "shallowest B nil", "all-shallowest B nil", "id-first t nil", "id-all t nil", "id-first B nil", "id-all B nil"]
TREES = ["first nil t", "all nil t", "first t t", "all t t", "all B t", "shallowest nil t", "all-shallowest t t",
         "id-all nil t"]
# iterative deepening again with SHOP3 undoing every state change on backtracking (see driver.lisp)
RETRACTED = ["id-first nil nil t", "id-all nil nil t", "id-first t nil t", "id-all t nil t", "id-first B nil t",
             "id-all B nil t", "id-all nil t t"]
PLAIN = PLAIN + RETRACTED[:2]
EVERY = PLAIN + BNB + TREES + RETRACTED[2:]

# name: (base, domain file, problem file, problem, bound, runs, what it covers)
CASES: dict[str, tuple[str, str, str, str, str, list[str], str]] = {
    "routes-ring": ("here", "routes.lisp", "routes.lisp", "RING", "13", EVERY,
                    "recursive trips over a cycle: plans of depth 4-8, costs 12-20; depth first's first is neither shallowest nor cheapest"),
    "routes-two-trips": ("here", "routes.lisp", "routes.lisp", "TWO-TRIPS", "8", EVERY,
                         "two recursive trips in sequence: the cheapest plan is deeper than the shallowest"),
    "routes-nowhere": ("here", "routes.lisp", "routes.lisp", "NOWHERE", "5", PLAIN + ["first t nil", "id-first t nil", "all nil t", "id-first t nil t"],
                       "no plan: every mode returns none, iterative deepening ends when the space is exhausted"),
    "shopping-groceries": ("here", "shopping.lisp", "shopping.lisp", "GROCERIES", "9", EVERY,
                           "54 plans of 3-4 steps with integer costs 7-13: branch and bound prunes, ties at the optimum"),
    "shopping-mixed-types": ("here", "shopping.lisp", "shopping.lisp", "MIXED-TYPES", "4", EVERY,
                             "24 plans whose totals tie across Lisp types (9/2 and 4.5, 5 and 5.0): SHOP3 compares costs with EQL"),
    "shopping-free-lunch": ("here", "shopping.lisp", "shopping.lisp", "FREE-LUNCH", "0", EVERY,
                            "a plan of cost 0: :first with :optimize-cost stops at once"),
    "growing-from-zero": ("here", "growing.lisp", "growing.lisp", "GROW-FROM-ZERO", "2",
                          ["id-first nil nil", "id-first B nil", "id-first nil t", "id-first nil nil t", "id-first B nil t"],
                          "a method that recurses without end: only iterative deepening returns"),
    "growing-twice": ("here", "growing.lisp", "growing.lisp", "GROW-TWICE", "3",
                      ["id-first nil nil", "id-first B nil", "id-first nil t", "id-first nil nil t", "id-first B nil t"],
                      "two such tasks: iterative deepening's first depth with plans has four"),
    "log-tiny-4": ("shared", "conformance/logistic/logistic.lisp", "conformance/logistic/logistic-small.lisp", "LOG-TINY-4",
                   "7.0", EVERY, "SHOP3's logistics domain: 6 plans of 8 steps, float costs 6.0-8.0"),
    "f21-nearest": ("shared", "conformance/features/f21-defun-helpers.lisp", "conformance/features/f21-defun-helpers.lisp",
                    "F21-NEAREST", "8", EVERY, "helper-computed costs 4, 8, 14 on one-step plans"),
    "f16-alternative-method": ("shared", "conformance/features/f16-protection.lisp",
                               "conformance/features/f16-protection.lisp", "F16-ALTERNATIVE-METHOD", "1", PLAIN + TREES,
                               "a method that fails below and the next one that plans: trees after backtracking"),
    "f18-count": ("shared", "conformance/features/f18-head-vars-recursion.lisp",
                  "conformance/features/f18-head-vars-recursion.lisp", "F18-COUNT", "3", PLAIN + TREES,
                  "counting down by recursion: a deep tree with empty reductions"),
    "f14-top-unordered": ("shared", "conformance/features/f14-ordered-unordered.lisp",
                          "conformance/features/f14-ordered-unordered.lisp", "F14-TOP-UNORDERED", "2", PLAIN + TREES,
                          "unordered top tasks: each order a plan; tree roots in the problem's order"),
    "door": ("repo", "shop2_domains/race_restaurant.lisp", "problems/door.lisp", "DOOR", "6", EVERY,
             "the thesis's door scenario: 54 plans (27 distinct) of 5-6 steps, costs 5.0 and 6.0; trees with many tried methods"),
}


def _path(base: str, name: str) -> Path:
    return {"here": HERE, "shared": SHARED, "repo": REPO}[base] / name


def record(core: str, tools: str, name: str) -> dict[str, object]:
    base, domain, problem_file, problem, bound, runs, covers = CASES[name]
    dom, prob = _path(base, domain), _path(base, problem_file)
    lines = ["(in-package :shop-user)", f'(load "{Path(tools) / "dump.lisp"}")', f'(load "{HERE / "driver.lisp"}")',
             f'(load "{dom}")']
    if prob != dom:
        lines.append(f'(load "{prob}")')
    for run in runs:
        which, opt, tree, *retract = run.replace("B", bound).split()
        lines.append(f"(mo-run '{problem} :{which} {opt} {tree} 30 {retract[0] if retract else 'nil'})")
    with tempfile.NamedTemporaryFile("w", suffix=".lisp", delete=False) as script:
        script.write("\n".join(lines) + "\n")
    out = subprocess.run(["sbcl", "--core", core, "--non-interactive", "--no-userinit", "--load", script.name],
                         capture_output=True, text=True, timeout=900).stdout
    answers = [json.loads(line[7:]) for line in out.splitlines() if line.startswith("ORACLE ")]
    assert len(answers) == len(runs), f"{name}: {len(answers)} answers for {len(runs)} runs"
    return {"base": base, "domain_file": domain, "problem_file": problem_file, "problem": problem,
            "covers": covers, "runs": answers}


def main(argv: list[str]) -> None:
    core, tools, *names = argv
    for name in names or list(CASES):
        text = (json.dumps(record(core, tools, name), indent=1) + "\n").encode()
        if len(text) > LARGE:   # a large recording (door's trees: 71 MB) is kept gzipped
            (HERE / f"{name}.json.gz").write_bytes(gzip.compress(text, 9, mtime=0))
        else:
            (HERE / f"{name}.json").write_bytes(text)
        print(name)


if __name__ == "__main__":
    main(sys.argv[1:])
