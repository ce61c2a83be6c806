"""``#.form`` (CLHS 2.4.8.6: "#.foo is read as the object resulting from the evaluation of the object
represented by foo"), evaluated by plev's own Lisp while a domain or problem file is read: its
whitelist and budgets hold, a refused call is a positioned error, and SHOP3's ``make-problem``
evaluated at read time defines the problem (as SHOP3's openstacks example problems are written)."""

from __future__ import annotations

import pytest

from plev_cli.errors import PlanningError, ReadError
from plev_cli.shop2.compiler import compile_domain
from plev_cli.shop2.model import load_source
from plev_cli.shop2.search import SearchOptions, find_plans

DOMAIN = "(defdomain d ((:operator (!a ?x) () () ())))\n"


def _source(tmp_path, text: str):
    path = tmp_path / "f.lisp"
    path.write_text(DOMAIN + text)
    return path, load_source(path)


def _steps(src, name: str):
    problem = next(p for p in src.problems if p.name == name)
    return [plan.steps for plan in find_plans(compile_domain(src.domains[0]), problem, SearchOptions(which="all"))]


@pytest.mark.parametrize("form, step", [
    ("#.(+ 1 2)", ("!A", 3)),                                  # the value read in the form's place
    ("#.(list 'x (* 2 3))", ("!A", ("X", 6))),                 # a list value is read as that list
    ("#.(string-upcase \"ab\")", ("!A", "AB")),
    ("#.(let ((n 4)) (loop for i from 0 below n sum i))", ("!A", 6)),
])
def test_the_value_is_read_in_place_of_the_form(tmp_path, form, step):
    _, src = _source(tmp_path, f"(defproblem p d () ((!a {form})))\n")
    assert _steps(src, "P") == [(step,)]


def test_make_problem_at_read_time_defines_the_problem(tmp_path):
    _, src = _source(tmp_path, "#.(make-problem 'p1 'd '((on a b)) '((!a #.(* 3 3))))\n")
    (problem,) = src.problems
    assert problem.name == "P1" and problem.domain_name == "D"
    assert _steps(src, "P1") == [(("!A", 9),)]


@pytest.mark.parametrize("form, column, message", [
    ('#.(merge-pathnames "x.pddl" *load-truename*)', 27, "function MERGE-PATHNAMES is not allowed"),
    ('#.(open "x")', 27, "function OPEN is not allowed"),
    ("#.(loop)", 27, "steps"),
])
def test_a_refused_or_endless_form_is_a_positioned_error(tmp_path, form, column, message):
    path = tmp_path / "f.lisp"
    path.write_text(DOMAIN + f"(defproblem p d () ((!a {form})))\n")
    with pytest.raises((PlanningError, ReadError)) as e:
        load_source(path)
    assert str(e.value).startswith(f"{path}:2:{column}: ") and message in str(e.value), str(e.value)
