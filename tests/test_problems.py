"""The shipped problem files are written by problems/generate.py from one description of the
restaurant; a hand edit of one file (or of the description without regenerating) fails here."""

from __future__ import annotations

import importlib.util
import sys

from plev_cli.paths import PROBLEMS, available_problems


def _generator():
    spec = importlib.util.spec_from_file_location("generate_problems", PROBLEMS / "generate.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module   # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def test_committed_problem_files_are_what_the_generator_writes(capsys):
    assert _generator().main(["--check"]) == 0, capsys.readouterr().out


def test_every_scenario_has_a_file_and_every_file_a_scenario():
    names = {s.name for s in _generator().SCENARIOS}
    assert names == set(available_problems())
