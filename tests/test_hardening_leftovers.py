"""Issue 20 row 12's last two: a BEL or ESC in a domain's symbol never reaches the terminal raw — in the
rich trees, tables and charts of ``show`` and ``gantt`` as in the listings and error lines (``\\x1b``,
``\\x07``); a cost that is not a number counts 1 (SHOP3's rule), and ``-v`` says so."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from plev_cli.cli import main

DOMAIN = ("(defdomain d ((:operator (!go ?x) () () ()) (:method (g) () ((!go |x\x1b[2Jy\x07z|)))))\n"
          "(defproblem p d () ((g)))\n")


@pytest.mark.parametrize("command", [("show", "--plan", "1"), ("gantt",), ("evaluate",), ("plan",)])
def test_no_control_character_reaches_the_output(tmp_path, command):
    path = tmp_path / "ctl.lisp"
    path.write_text(DOMAIN)
    result = CliRunner().invoke(main, ["-q", *command, "--domain", str(path), "--problem", str(path)])
    assert result.exit_code == 0, result.output
    assert "\x1b" not in result.output and "\x07" not in result.output
    assert "\\x1b[2J" in result.output   # the symbol is there, escaped (upper-cased in the listing)


@pytest.mark.parametrize("cost, shown", [('"five"', '"five"'), ("nil", "NIL"), ("(quote (a b))", "(A B)")])
def test_a_cost_that_is_not_a_number_counts_one_and_verbose_says_so(tmp_path, cost, shown):
    path = tmp_path / "cost.lisp"
    path.write_text(f"(defdomain d ((:operator (!go) () () () {cost}) (:operator (!b) () () () 2)\n"
                    " (:method (g) () ((!go) (!b)))))\n(defproblem p d () ((g)))\n")
    quiet = CliRunner().invoke(main, ["find-plans", str(path), str(path)])
    assert quiet.exit_code == 0 and "((!GO) 1 (!B) 2)" in quiet.output   # 1 + 2: the cost 3 of SHOP3
    assert "note" not in quiet.output
    verbose = CliRunner().invoke(main, ["-v", "find-plans", str(path), str(path)])
    note = f"{path}:1:15: note: the cost of operator !go is {shown}, not a number: counted as 1, as SHOP3 counts it"
    assert note in verbose.output.splitlines()
