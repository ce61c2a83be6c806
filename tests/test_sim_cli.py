"""``plev execute`` and ``plev learn`` through click's CliRunner, and the issue's acceptance: learning from
an empty store in the simulated restaurant makes the thesis's choices (thesis-results.md §4)."""

from __future__ import annotations

import csv
import json

import pytest
from click.testing import CliRunner

from plev_cli import paths
from plev_cli.cli import main
from plev_cli.evaluator.choice.evaluation import Settings
from plev_cli.evaluator.durations.sources import TxxStore
from plev_cli.evaluator.pipeline import Sources, evaluate_problem

# one xdist worker runs this module (pytest --dist loadgroup): the learned fixture (every plan of five
# scenarios executed twice) is computed once
pytestmark = pytest.mark.xdist_group("sim_cli")

DT = "0.1"  # a coarse physics step keeps the suite fast
SCENARIOS = ("attend_table1", "attend_table2", "attend_table3", "attend_table4", "door")


def _plev(*args):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


@pytest.fixture(scope="module")
def learned(tmp_path_factory):
    """Every plan of each scenario executed twice, starting from an empty store."""
    store = tmp_path_factory.mktemp("learn") / "exp.sqlite"
    outputs = {}
    for problem in SCENARIOS:
        res = _plev("learn", "--problem", problem, "--runs", "2", "--explore", "all", "--store", str(store), "--durations", "none",
                    "--dt", DT, "--seed", "11", "--format", "json")
        assert res.exit_code == 0, res.output
        outputs[problem] = json.loads(res.stdout)
    return store, outputs


def _choice(store, problem, metric):
    ev = evaluate_problem(Sources(problem=problem, store=str(store)), Settings())
    plan = ev.chosen(metric)
    assert plan.known, f"{problem}: the choice still has unknown actions"
    return plan.steps


def _plan_a(table: int) -> tuple:
    c1 = "PREMANIPULATIONAREAEASTCOUNTER1"
    return (("!MOVE_BASE_BLIND", c1, "MANIPULATIONAREAEASTCOUNTER1"),
            ("!TUCK_ARMS", "ARMTUCKEDPOSTURE", "ARMTUCKEDPOSTURE"),
            ("!MOVE_BASE_PARAM", f"PREMANIPULATIONAREASOUTHTABLE{table}", "SLOW", c1))


@pytest.mark.parametrize("table", [1, 2, 3])
def test_tables_1_to_3_plan_a_under_every_metric(learned, table):
    store, _ = learned
    for metric in ("steps", "sequential", "parallel"):
        assert _choice(store, f"attend_table{table}", metric) == _plan_a(table), metric


def test_table4_m1_m2_plan_a_m3_plan_b(learned):
    store, _ = learned
    assert _choice(store, "attend_table4", "steps") == _plan_a(4)
    assert _choice(store, "attend_table4", "sequential") == _plan_a(4)
    b = _choice(store, "attend_table4", "parallel")  # B = blind, [torso down, tuck], drive FAST (4 steps)
    assert len(b) == 4 and ("!MOVE_TORSO", "TORSODOWNPOSTURE") in b and b[-1][2] == "FAST"


def test_door_m1_wide_door_5_steps_m3_narrow_door_torso_first(learned):
    store, _ = learned
    s = _choice(store, "door", "steps")
    assert len(s) == 5 and any("NEARAREADOORWIDEHALLWAY" in step for step in s)
    a = _choice(store, "door", "parallel")
    assert any("NEARAREADOORNARROWHALLWAY" in step for step in a)
    first_drive = next(i for i, step in enumerate(a) if step[0] == "!MOVE_BASE_PARAM")
    assert ("!MOVE_TORSO", "TORSODOWNPOSTURE") in a[:first_drive]


def test_learning_rounds_report_every_plan_executed(learned):
    _, outputs = learned
    door = outputs["door"]
    assert [r["run"] for r in door["rounds"]] == [1, 2]
    assert all(r["executed"] == 27 for r in door["rounds"])  # thesis: 27 distinct door plans
    first = outputs[SCENARIOS[0]]["rounds"][0]  # learned first, from the empty store: every action costs 0
    assert first["predicted"] == 0.0 and first["unknown_actions"] == 3


def test_execute_door_measured_within_5_percent_of_learned_prediction(learned, tmp_path):
    store, _ = learned
    before = {s.operator + " " + " ".join(s.arguments): s.stored for s in TxxStore(store).stats()}
    log = tmp_path / "run.csv"
    res = _plev("execute", "--sim", "--problem", "door", "--store", str(store), "--log", str(log), "--dt", DT,
                "--seed", "99", "--format", "json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["succeeded"]
    assert abs(out["measured_total"] - out["predicted_total"]) <= 0.05 * out["predicted_total"]
    acts = out["actions"]
    torso = next(a for a in acts if a["op"] == "!MOVE_TORSO")
    tuck = next(a for a in acts if a["op"] == "!TUCK_ARMS")
    assert torso["start"] < tuck["end"] and tuck["start"] < torso["end"]  # they overlap in time
    # the log and the store got the same rows
    with open(log, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["operator"] for r in rows] and all(r["outcome"] == "success" for r in rows)
    after = {s.operator + " " + " ".join(s.arguments): s.stored for s in TxxStore(store).stats()}
    for r in rows:
        key = r["operator"] + " " + r["arguments"]
        assert after[key] == before.get(key, 0) + sum(1 for q in rows if q["operator"] + " " + q["arguments"] == key)


def test_execute_text_output_and_plan_option(tmp_path):
    res = _plev("execute", "--problem", "attend_table1", "--plan", "1", "--dt", DT, "--no-noise")
    assert res.exit_code == 0, res.output
    assert "Plan #1" in res.output and "Total: predicted" in res.output


def test_execute_errors_exit_2():
    res = _plev("execute", "--problem", "attend_table1", "--plan", "99", "--dt", DT)
    assert res.exit_code == 2 and "distinct plans" in res.output
    res = _plev("execute", "--problem", "no_such_problem", "--dt", DT)
    assert res.exit_code == 2
    assert len(res.output.strip().splitlines()) == 1 and "no such problem or file" in res.output
    res = _plev("execute", "--no-sim", "--problem", "door")  # --no-sim is gone (it only failed)
    assert res.exit_code == 2 and "No such option '--no-sim'" in res.output
    for command, metric in (("execute", "fastest"), ("learn", "quantile:0.9")):
        res = _plev(command, "--problem", "door", "--metric", metric, "--runs" if command == "learn" else "--dt",
                    "1" if command == "learn" else DT)
        assert res.exit_code == 2 and res.output.startswith("plev: error: --metric: ")
        assert len(res.output.strip().splitlines()) == 1


def test_record_writes_a_top_down_png_and_a_gantt(tmp_path):
    res = _plev("execute", "--problem", "attend_table2", "--dt", DT, "--record", str(tmp_path / "rec"))
    assert res.exit_code == 0, res.output
    for name in ("world.png", "gantt.png"):
        data = (tmp_path / "rec" / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_same_seed_same_log_through_the_cli(tmp_path):
    logs = []
    for name, seed in (("a", "5"), ("b", "5"), ("c", "6")):
        log = tmp_path / f"{name}.csv"
        res = _plev("execute", "--problem", "attend_table3", "--dt", DT, "--seed", seed, "--log", str(log))
        assert res.exit_code == 0, res.output
        logs.append(log.read_text())
    assert logs[0] == logs[1] != logs[2]
    assert logs[0].splitlines()[0] == "operator,arguments,start,end,outcome,duration,run"


def test_earliest_start_schedule_through_the_cli():
    res = _plev("execute", "--problem", "door", "--schedule", "earliest", "--dt", DT, "--format", "json",
                "--durations", str(paths.DEFAULT_DURATIONS))
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["schedule"] == "earliest" and out["succeeded"]


def test_learning_the_chosen_plan_explores_unseen_actions_then_settles(tmp_path):
    store = tmp_path / "exp.sqlite"
    res = _plev("learn", "--problem", "door", "--runs", "8", "--store", str(store), "--durations", "none",
                "--dt", DT, "--seed", "5", "--format", "json")
    assert res.exit_code == 0, res.output
    rounds = json.loads(res.stdout)["rounds"]
    assert rounds[0]["predicted"] == 0.0 and rounds[0]["unknown_actions"] == 6  # nothing known: all cost 0
    assert all(r["outcome"] == "success" for r in rounds)
    last = rounds[-3:]
    assert len({r["plan"] for r in last}) == 1 and all(r["unknown_actions"] == 0 for r in last)
    for r in last:
        assert abs(r["measured"] - r["predicted"]) <= 0.05 * r["predicted"]
    ev = evaluate_problem(Sources(problem="door", store=str(store)), Settings())
    settled = ev.plans[last[-1]["plan"] - 1].steps
    assert any("NEARAREADOORNARROWHALLWAY" in step for step in settled)


def test_gui_without_a_display_is_a_one_line_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    res = _plev("execute", "--problem", "attend_table1", "--gui", "--dt", DT)
    assert res.exit_code == 2 and "no display" in res.output


def test_learn_with_two_workers_gives_the_same_store_and_choices_as_one(tmp_path):
    """Issue 12.4: two problems learned together, each round's two executions in two processes."""
    stores, outputs = [], []
    for workers in ("1", "2"):
        store = tmp_path / f"workers{workers}.sqlite"
        res = _plev("learn", "--problem", "door", "--problem", "attend_table4", "--runs", "20", "--workers", workers,
                    "--store", str(store), "--dt", DT, "--seed", "7", "--format", "json")
        assert res.exit_code == 0, res.output
        stores.append([s.to_json() for s in TxxStore(store).stats()])
        doc = json.loads(res.stdout)
        outputs.append([{k: v for k, v in p.items() if k not in ("store", "durations")} for p in doc["problems"]])
    assert stores[0] == stores[1] and outputs[0] == outputs[1]
    door, table4 = outputs[0]
    assert [r["run"] for r in door["rounds"]] == list(range(1, 21)) and len(table4["rounds"]) == 20
    # thesis-results.md §4, as learned from an empty store: M3 takes the narrow door, torso down first
    settled = evaluate_problem(Sources(problem="door", store=str(tmp_path / "workers2.sqlite")), Settings())
    assert any("NEARAREADOORNARROWHALLWAY" in step for step in settled.chosen("parallel").steps)
