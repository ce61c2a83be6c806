"""``plev scenario tour`` (evaluator/tours.py): tours of K legs through the shipped restaurant."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from plev_cli import paths
from plev_cli.cli import main
from plev_cli.evaluator.tours import Tour, tour_problem
from plev_cli.shop2 import loader
from plev_cli.shop2.space import explore


def _load(path):
    domain, problem = loader.load(paths.DEFAULT_DOMAIN, path)
    return loader.compile_program(domain), problem


def test_five_legs_from_counter_two_are_tour_tables(tmp_path):
    path = tmp_path / "t5.lisp"
    path.write_text(tour_problem(Tour(5)))
    _, mine = _load(path)
    _, shipped = _load(paths.resolve_problem("tour_tables"))
    assert mine.state == shipped.state and mine.tasks == shipped.tasks and mine.domain_name == "RACE_RESTAURANT"


@pytest.mark.parametrize("start,first", [("counter2", 54), ("counter1", 3)])
@pytest.mark.parametrize("legs", [1, 2, 4])
def test_the_decompositions_multiply_by_three_per_leg(tmp_path, start, first, legs):
    # counter 2: the door's 54 (thesis-results §4); counter 1: table 4 is in the same room, 3 ways (a blind
    # motion, then slow; or the driving posture, then fast or slow).  Each further leg from a premanipulation
    # area: slow in the arms' driving posture, or the full driving posture, then fast or slow: 3.
    tour = Tour(legs, start)
    path = tmp_path / f"{tour.name}.lisp"
    path.write_text(tour_problem(tour))
    program, problem = _load(path)
    assert explore(program, problem).decompositions() == tour.decompositions() == first * 3 ** (legs - 1)


def test_the_destinations_go_round_and_never_repeat_back_to_back():
    dests = Tour(12).destinations
    assert dests[:5] == ("preManipulationAreaSouthTable4", "preManipulationAreaSouthTable1",
                         "preManipulationAreaSouthTable3", "preManipulationAreaSouthTable2",
                         "preManipulationAreaEastCounter1")
    assert dests[5:10] == dests[:5] and all(a != b for a, b in zip(dests, dests[1:]))


def test_the_command_writes_standard_output_or_a_file(tmp_path):
    r = CliRunner().invoke(main, ["scenario", "tour", "--legs", "3"])
    assert r.exit_code == 0 and r.stdout == tour_problem(Tour(3))
    out = tmp_path / "t3.lisp"
    r = CliRunner().invoke(main, ["scenario", "tour", "--legs", "3", "--start", "counter1", "--out", str(out)])
    assert r.exit_code == 0 and r.stdout == "" and out.read_text() == tour_problem(Tour(3, "counter1"))
    assert r.stderr == f"plev: wrote {out} (problem, a tour of 3 legs)\n"  # the one 'wrote' line (issue 19.5)
    assert [p.name for p in tmp_path.iterdir()] == ["t3.lisp"]  # no temporary file left
    quiet = CliRunner().invoke(main, ["-q", "scenario", "tour", "--legs", "3", "--out", str(out)])
    assert quiet.exit_code == 0 and quiet.stderr == ""


@pytest.mark.parametrize("args,message", [
    (["--legs", "0"], "plev: error: --legs: a tour has at least one leg, not 0\n"),
    (["--legs", "2", "--start", "kitchen"], "plev: error: --start: start 'kitchen' is not one of counter1, counter2\n"),
])
def test_option_mistakes_are_one_line_and_write_nothing(tmp_path, args, message):
    out = tmp_path / "never.lisp"
    r = CliRunner().invoke(main, ["scenario", "tour", *args, "--out", str(out)])
    assert r.exit_code == 2 and r.stderr == message and not out.exists()
