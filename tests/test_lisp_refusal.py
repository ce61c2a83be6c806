"""What a domain file's Lisp may not do, and the budgets.  A call of a function plev's Lisp lacks
(a file, a program, code loading, SHOP3's planner) is refused when planning reaches it, as SHOP3
runs a call only then: one positioned line at the call, exit status 2, nothing executed; the same
file plans when no path reaches the call.  The forms that cannot be written safely at all (eval of
a string, intern into a package, funcall of a computed function, a call in #.) are refused at load.  A
helper that loops or recurses forever stops with a positioned error within a second (the budgets
of plev_cli.shop2.lisp.runtime)."""

from __future__ import annotations

import time

import pytest
from click.testing import CliRunner

from plev_cli.cli import main
from plev_cli.shop2.lisp.runtime import DEPTH_LIMIT, STEP_LIMIT

PROBLEM = """
(defdomain d ((:operator (!r ?r) ((assign ?r (helper))) () () 0)))
(defproblem p d () ((!r ?r)))"""


def plan(tmp_path, helper: str):
    path = tmp_path / "domain.lisp"
    path.write_text(helper + PROBLEM)
    result = CliRunner().invoke(main, ["find-plans", str(path), str(path)])
    return path, result


def one_error_line(result) -> str:
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1, result.output
    return lines[0]


@pytest.mark.parametrize("helper, column, message", [
    # calls outside the whitelist, reached by the operator's assign: the position is the call's
    # opening parenthesis
    ('(defun helper () (open "{created}" :direction :output :if-does-not-exist :create))', 18,
     "function OPEN is not allowed"),
    ('(defun helper () (sb-ext:run-program "/bin/touch" (list "{created}")))', 18,
     "function SB-EXT:RUN-PROGRAM is not allowed"),
    ('(defun helper () (run-program "/bin/touch" (list "{created}")))', 18, "function RUN-PROGRAM is not allowed"),
    ('(defun helper () (eval (read-from-string "(open \\"{created}\\")")))', 24,
     "function READ-FROM-STRING is not allowed"),
    ('(defun helper () (eval "(open {created})"))', 18, "eval of a string is not allowed"),
    ('(defun helper () (intern "X" :keyword))', 18, "intern into a package is not allowed"),
    ('(defun helper () (funcall (intern "OPEN") "{created}"))', 27,
     "funcall of a function computed at run time is not allowed"),
    ('(defun helper () (setf *features* nil))', 24, "*FEATURES* is not a local variable"),
    ('(defun helper () (load "{created}"))', 18, "function LOAD is not allowed"),
    # #. runs its form in plev's Lisp at read time (CLHS 2.4.8.6): the call is refused at its position
    ('(defun helper () #.(open "{created}"))', 20, "function OPEN is not allowed"),
    ('(defun helper () #.(run-program "/bin/touch" (list "{created}")))', 20, "function RUN-PROGRAM is not allowed"),
])
def test_refused_nothing_executed(tmp_path, helper, column, message):
    created = tmp_path / "created-by-the-domain"
    path, result = plan(tmp_path, helper.replace("{created}", str(created)))
    line = one_error_line(result)
    assert line.startswith(f"{path}:1:{column}: ") and message in line, line
    assert not created.exists()


def test_a_symbol_built_at_run_time_must_name_an_allowed_function(tmp_path):
    # the function argument is a variable, so the check happens when it is called
    path, result = plan(tmp_path, '(defun helper () (let ((f (intern "OPEN"))) (funcall f "x")))')
    line = one_error_line(result)
    assert line.startswith(f"{path}:2:35: ") and "function OPEN is not allowed" in line


def test_a_symbol_built_at_run_time_naming_a_whitelisted_function_works(tmp_path):
    path, result = plan(tmp_path, '(defun helper () (let ((f (intern "MAX"))) (funcall f 1 7 3)))')
    assert result.exit_code == 0 and "(!R 7) 0" in result.output


@pytest.mark.parametrize("helper, message", [
    ("(defun helper () (loop while t do (+ 1 1)))", f"more than {STEP_LIMIT:,} steps"),
    ("(defun helper () (spin 0)) (defun spin (n) (spin2 (+ n 1))) (defun spin2 (n) (spin n))",
     f"nested deeper than {DEPTH_LIMIT}"),
    ("(defun helper () (let ((i 0)) (dotimes (k 100000000) (incf i))))", f"more than {STEP_LIMIT:,} steps"),
    ("(defun helper () (labels ((down (n) (+ 1 (down n)))) (down 1)))", f"nested deeper than {DEPTH_LIMIT}"),
])
def test_budgets_stop_runaway_helpers_within_a_second(tmp_path, helper, message):
    start = time.process_time()
    path, result = plan(tmp_path, helper)
    elapsed = time.process_time() - start  # this process's CPU: a loaded machine does not count
    line = one_error_line(result)
    assert line.startswith(f"{path}:2:35: ") and message in line, line
    assert elapsed < 1.0 + 1.0   # one second of budget, plus the CLI's start on a busy machine


def test_arithmetic_beyond_the_bounds_is_a_positioned_error(tmp_path):
    path, result = plan(tmp_path, "(defun helper () (expt 10 5000))")
    line = one_error_line(result)
    assert line.startswith(f"{path}:2:35: ") and "more than 1000 digits" in line


REACHED_OR_NOT = """
(defun save (x) (with-open-file (out "{created}" :direction :output) (print x out)))
(defdomain d
  ((:operator (!keep ?x) () () ((kept ?x)))
   (:operator (!save ?x ?r) ((assign ?r (save '?x))) () ())
   (:method (store ?x) ((save-wanted)) ((!save ?x ?r)) () ((!keep ?x)))))
(defproblem p d ({facts}) ((store a)))"""


@pytest.mark.parametrize("facts", ["", "(save-wanted)"])
def test_a_refused_call_fails_at_the_call_only_when_planning_reaches_it(tmp_path, facts):
    created = tmp_path / "created-by-the-domain"
    path = tmp_path / "domain.lisp"
    path.write_text(REACHED_OR_NOT.replace("{created}", str(created)).replace("{facts}", facts))
    result = CliRunner().invoke(main, ["find-plans", str(path), str(path)])
    if facts:   # the method's first branch runs !save, whose assign calls the helper
        line = one_error_line(result)
        assert line == f"{path}:2:17: function WITH-OPEN-FILE is not allowed: a domain file cannot read or " \
                       f"write files", line
    else:       # the second branch: the helper is loaded and never called
        assert result.exit_code == 0 and "((!KEEP A) 1.0)" in result.output, result.output
    assert not created.exists()


def test_verbose_lists_the_refused_calls_that_were_loaded_and_not_run(tmp_path):
    path = tmp_path / "domain.lisp"
    path.write_text(REACHED_OR_NOT.replace("{facts}", "") + '\n(defun replan () (find-plans (quote p) :which :all))')
    result = CliRunner().invoke(main, ["-v", "find-plans", str(path), str(path)])
    assert result.exit_code == 0, result.output
    notes = [line for line in result.output.splitlines() if "loaded and not run" in line]
    assert [n.split(": note: ")[0] for n in notes] == [f"{path}:2:17", f"{path}:8:18"], notes
    assert "WITH-OPEN-FILE" in notes[0] and "SHOP3's planner entry point" in notes[1]


def test_format_to_anything_but_t_nil_or_a_standard_stream_is_refused_when_evaluated(tmp_path):
    created = tmp_path / "created-by-the-domain"
    path, result = plan(tmp_path, f'(defun helper () (format "{created}" "x"))')
    line = one_error_line(result)
    assert line.startswith(f"{path}:2:35: ") and "is not an output stream" in line, line
    assert not created.exists()
