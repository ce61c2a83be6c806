"""One plan identity (issue 10.2): a plan's number is its position in the planner's order of distinct
plans, from 1, and every command names the same plan by the same number — exhaustive or pruned."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from plev_cli.cli import main
from plev_cli.paths import available_problems

METRICS = ("steps", "sequential", "parallel")
DT = "0.05"


def _json(*args: str) -> dict:
    r = CliRunner().invoke(main, [*args, "--format", "json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


def _steps(plan: dict) -> list:
    return [[a["op"], *a["args"]] for a in plan["actions"]]


@pytest.mark.parametrize("problem", [p for p in available_problems() if p != "tour_tables"])
def test_plan_evaluate_prune_and_gantt_agree_on_every_shipped_problem(problem):
    full = _json("evaluate", "--problem", problem)
    # the exhaustive listing is in planner order: plan k stands at position k
    assert [p["plan"] for p in full["plans"]] == list(range(1, len(full["plans"]) + 1))
    listed = _json("plan", "--problem", problem)
    assert {p["plan"]: _steps(p) for p in listed["plans"]} == {p["plan"]: _steps(p) for p in full["plans"]}
    for metric in METRICS:
        number = full["best"][metric]
        steps = _steps(full["plans"][number - 1])
        pruned = _json("evaluate", "--problem", problem, "--prune", "--metric", metric)
        assert pruned["best"][metric] == number
        assert _steps(next(p for p in pruned["plans"] if p["plan"] == number)) == steps
        gantt = _json("gantt", "--problem", problem, "--metric", metric)
        assert gantt["chosen"] == number and [c["plan"] for c in gantt["charts"]] == [number]


def test_execute_and_learn_name_the_plan_as_evaluate_does(tmp_path):
    full = _json("evaluate", "--problem", "door")     # the default store of a test is empty
    number = full["best"]["parallel"]
    executed = _json("execute", "--problem", "door", "--dt", DT, "--store", str(tmp_path / "a.sqlite"))
    assert executed["plan"] == number
    chosen = _json("execute", "--problem", "door", "--plan", "13", "--dt", DT, "--store", str(tmp_path / "b.sqlite"))
    assert chosen["plan"] == 13 and [[a["op"], *a["args"]] for a in chosen["actions"]] == \
        _steps(full["plans"][12])
    learned = _json("learn", "--problem", "door", "--runs", "1", "--dt", DT, "--store", str(tmp_path / "c.sqlite"))
    assert learned["rounds"][0]["plan"] == number   # round 1 chooses with the same durations as evaluate
