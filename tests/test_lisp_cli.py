"""``plev find-plans`` with the Lisp of real domains: shipped names, warnings on stderr, and the
hardening rows of issue 11 that fall in the reader, the compiler and the evaluator (D2-D11):
each ends in a plan or in one positioned line with exit status 2, never a traceback."""

from __future__ import annotations

import time

import pytest
from click.testing import CliRunner

from plev_cli.cli import main


def run(*args: str):
    return CliRunner().invoke(main, list(args))


def write(tmp_path, text: str) -> str:
    path = tmp_path / "d.lisp"
    path.write_text(text)
    return str(path)


def test_shipped_names_for_domain_and_problem():
    by_name = run("find-plans", "race_restaurant", "door", "--format", "json")
    assert by_name.exit_code == 0 and '"problem": "DOOR"' in by_name.output


def test_warnings_are_printed_once_and_silenced_by_q(tmp_path):
    path = write(tmp_path, "(defdomain m ((:operator (!a) () () ()) (:method (go) ((p)) ((!a)) ((q)))))\n"
                           "(defproblem p m ((q)) ((go)))")
    loud = run("find-plans", path, path)
    quiet = run("-q", "find-plans", path, path)
    assert loud.exit_code == quiet.exit_code == 0
    assert loud.output.count(f"{path}:1:68: warning: method go: the last precondition has no task list") == 1
    assert "warning" not in quiet.output


def one_error(result) -> str:
    assert result.exit_code == 2 and "Traceback" not in result.output, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1, result.output
    return lines[0]


OPERATOR = "(defdomain d ((:operator (!a ?x) ({pre}) () () {cost})))\n(defproblem p d ((k 1)) ((!a ?x)))"


@pytest.mark.parametrize("pre, cost, message", [
    # D8: overflowing float results
    ("(assign ?x 1)", "(expt 2.0 5000)", "not a finite float"),
    ("(assign ?x 1)", "(float (expt 10 400))", "not a finite float"),
    ("(assign ?x 1)", "(sqrt (expt 10 400))", "not a finite float"),
    # D9, D10: integers beyond 1000 digits, refused before they are computed
    ("(assign ?x 1)", "(expt 10 5000)", "more than 1000 digits"),
    ("(assign ?x 1)", "(expt 10 100000000)", "more than 1000 digits"),
    # D11: a single float beyond its range
    ("(assign ?x 1)", "(* 1e30 1e30)", "beyond single-float range"),
])
def test_arithmetic_that_cannot_blow_up(tmp_path, pre, cost, message):
    path = write(tmp_path, OPERATOR.format(pre=pre, cost=cost))
    start = time.process_time()
    line = one_error(run("find-plans", path, path))
    assert line.startswith(f"{path}:1:") and message in line and time.process_time() - start < 5  # CPU: load-independent


def test_deep_and_chains_compile(tmp_path):
    # D2: (and (and ... (p) ...)) 190 levels deep (within the reader's 200) compiles and plans
    n = 190
    path = write(tmp_path, "(defdomain d ((:operator (!a) (" + "(and " * n + "(p)" + ")" * n + ") () ())))\n"
                           "(defproblem p d ((p)) ((!a)))")
    result = run("find-plans", path, path)
    assert result.exit_code == 0 and "(!A) 1.0" in result.output


def test_deep_bad_effect_is_reported(tmp_path):
    # D3: a bad effect nested 190 levels: a warning at load, one positioned error when applied
    n = 190
    path = write(tmp_path, "(defdomain d ((:operator (!a) () () (" + "(x " * n + "?y" + ")" * n + "))))\n"
                           "(defproblem p d () ((!a)))")
    result = run("-q", "find-plans", path, path)
    assert "bound neither by the head nor by the precondition" in one_error(result)


@pytest.mark.parametrize("method, message", [
    # D4: mixed numbers and symbols under the default order, an unbound comparator, #'car as comparator
    ("(:method (go) (:sort-by ?k ((key ?p ?k))) ((!go ?p)))", "is not a number"),
    ("(:method (go) (:sort-by ?k ?cmp ((key ?p ?k))) ((!go ?p)))", "variable ?CMP is unbound"),
    ("(:method (go) (:sort-by ?k #'car ((key ?p ?k))) ((!go ?p)))", "wrong number of arguments (2)"),
])
def test_sort_by_errors_are_positioned(tmp_path, method, message):
    path = write(tmp_path, f"(defdomain d ((:operator (!go ?p) () () () 0) {method}))\n"
                           "(defproblem p d ((key a 1) (key b x)) ((go)))")
    line = one_error(run("find-plans", path, path))
    assert line.startswith(f"{path}:1:") and message in line


def test_a_string_as_branch_label(tmp_path):
    # D5: a string where a branch label goes is a label, as a symbol would be
    path = write(tmp_path, '(defdomain d ((:operator (!a) () () ()) (:method (go) "first" () ((!a)))))\n'
                           "(defproblem p d () ((go)))")
    result = run("find-plans", path, path)
    assert result.exit_code == 0 and "(!A) 1.0" in result.output


def test_protection_of_nil_is_reported(tmp_path):
    # D6: (:protection ()) loads with a warning and fails, positioned, when the operator is applied
    path = write(tmp_path, "(defdomain d ((:operator (!a) () () ((:protection ())))))\n(defproblem p d () ((!a)))")
    assert "(:protection atom) takes one atom" in one_error(run("-q", "find-plans", path, path))


def test_helpers_of_a_separate_problem_file_are_loaded_too(tmp_path):
    # SHOP3 loads both files, so a defun in the problem file is defined when the domain plans
    domain = tmp_path / "d.lisp"
    problem = tmp_path / "p.lisp"
    domain.write_text("(defdomain d ((:operator (!a ?x) ((assign ?x (helper 2))) () () 0)))")
    problem.write_text("(defun helper (n) (* n 21))\n(defproblem p d () ((!a ?x)))")
    result = run("find-plans", str(domain), str(problem))
    assert result.exit_code == 0 and "(!A 42) 0" in result.output


def test_costs_beyond_single_range_stay_valid_json(tmp_path):
    # D11: two costs of 3e38 (each a single float) sum beyond single-float range; the sum is printed as
    # the double it is (about 6e38), never Infinity
    import json
    import math
    path = write(tmp_path, "(defdomain d ((:operator (!a) () () () 3e38)))\n(defproblem p d () ((!a) (!a)))")
    result = run("find-plans", path, path, "--format", "json")
    assert result.exit_code == 0 and "Infinity" not in result.output
    total = json.loads(result.output)["plans"][0]["total_cost"]
    assert math.isfinite(total) and total == pytest.approx(6e38, rel=1e-6)
