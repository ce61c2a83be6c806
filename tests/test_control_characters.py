"""Issue 20 row 12: a BEL or ESC in a domain's symbol never reaches the terminal raw — in the rich trees,
tables and charts of ``show`` and ``gantt`` as in the listings and error lines (``\\x1b``, ``\\x07``)."""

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
