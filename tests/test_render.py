"""Listing format, JSON shape and the plan/evaluate commands on hand-made plans (tests/test_evaluate.py)."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner
from test_evaluate import BLIND, LEFT_SIDE, PLAN_A, PLAN_B, PLAN_C, SLOW4, TUCK, evaluate

from plev_cli.api import choosing
from plev_cli.cli import main
from plev_cli.evaluator.choice.evaluation import Settings
from plev_cli.render.json import evaluation_json
from plev_cli.render.listing import listing, listing_lines, seconds

# thesis-results.md §2: the listing of attend table 4, plan B (Listing 6.2 / B.19), exactly.
B19 = """\
Plan with 48.2 (58.9) cost and 4 steps:
(
  -!MOVE_BASE_BLIND PREMANIPULATIONAREAEASTCOUNTER1 MANIPULATIONAREAEASTCOUNTER1- 11.6365
  (
    [
      -!MOVE_TORSO TORSODOWNPOSTURE- 19.0144878049
      -!TUCK_ARMS ARMTUCKEDPOSTURE ARMTUCKEDPOSTURE- 10.7535128205
    ]
    -!MOVE_BASE_PARAM PREMANIPULATIONAREASOUTHTABLE4 FAST PREMANIPULATIONAREAEASTCOUNTER1- 17.5291590909
  )
)"""

# Listing B.20 (plan A for attend table 4), OCR noise removed.
B20 = """\
Plan with 49.3 (49.3) cost and 3 steps:
(
  -!MOVE_BASE_BLIND PREMANIPULATIONAREAEASTCOUNTER1 MANIPULATIONAREAEASTCOUNTER1- 11.6365
  -!TUCK_ARMS ARMTUCKEDPOSTURE ARMTUCKEDPOSTURE- 10.7535128205
  -!MOVE_BASE_PARAM PREMANIPULATIONAREASOUTHTABLE4 SLOW PREMANIPULATIONAREAEASTCOUNTER1- 26.9018636364
)"""


def test_listing_format_exactly_as_the_thesis():
    ev = evaluate([PLAN_A, PLAN_B, PLAN_C])
    assert listing(ev.plans[1]) == B19
    assert listing(ev.plans[0]) == B20


@pytest.mark.parametrize("x, text", [(22.0, "22"), (7.85908, "7.85908"), (10.7535128205, "10.7535128205"),
                                     (33.0, "33"), (0.0, "0"), (26.9018636364, "26.9018636364")])
def test_action_durations_print_with_12_significant_digits(x, text):
    assert seconds(x) == text


def test_unknown_actions_are_flagged_in_the_listing():
    ev = evaluate([(BLIND, TUCK, LEFT_SIDE, SLOW4)])
    lines = listing_lines(ev.plans[0])
    assert lines[0] == "Plan with 49.3 (49.3) cost and 4 steps (1 unknown action costed 0):"
    assert "  -!MOVE_ARM_TO_SIDE LEFTARM1- 0 (unknown)" in lines


def test_json_has_the_documented_shape():
    ev = evaluate([PLAN_A, PLAN_B, PLAN_C])
    doc = json.loads(json.dumps(evaluation_json(ev)))
    assert doc["problem"] == "attend_table4" and doc["domain"] == "race_restaurant"
    # plans are named by number from 1 in planner order: A is #1, B #2, C #3
    assert doc["best"] == {"steps": 1, "sequential": 1, "parallel": 2}
    assert [p["plan"] for p in doc["plans"]] == [1, 2, 3]
    b = doc["plans"][1]
    assert {"plan", "steps", "n_steps", "sequential", "parallel", "parallel_earliest", "actions", "schedule"} <= set(b)
    assert b["n_steps"] == 4 and [s[0] for s in b["steps"]] == [a["op"] for a in b["actions"]]  # plan B, 4 actions
    assert b["steps"][1] == ["!MOVE_TORSO", "TORSODOWNPOSTURE"]
    assert b["parallel"] == pytest.approx(48.1801468958) and b["sequential"] == pytest.approx(58.9336597163)
    assert b["schedule"] == {"seq": [0, {"seq": [{"par": [1, 2]}, 3]}]}
    assert b["actions"][1] == {"op": "!MOVE_TORSO", "args": ["TORSODOWNPOSTURE"], "duration": 19.0144878049,
                               "std": None, "known": True, "source": "csv"}
    assert set(b["actions"][0]) >= {"op", "args", "duration", "std", "known"}
    assert b["rank"] == 1 and doc["plans"][0]["rank"] == 2


@pytest.fixture
def fake_pipeline(monkeypatch):
    """Let the commands run on the hand-made evaluation instead of planning (the CLI layer only)."""
    calls = []

    def fake(sources, settings, **kw):
        calls.append((sources, settings, kw))
        return evaluate([PLAN_A, PLAN_B, PLAN_C, (BLIND, TUCK, LEFT_SIDE, SLOW4)], settings)

    monkeypatch.setattr(choosing, "evaluate_problem", fake)   # what api.evaluate, and so plan/evaluate, call
    return calls


def test_plan_prints_every_plan_sorted_by_parallel_duration(fake_pipeline):
    r = CliRunner().invoke(main, ["plan", "--problem", "attend_table4"])
    assert r.exit_code == 0, r.output
    headers = [line for line in r.stdout.splitlines() if line.startswith("Plan #")]
    # planner order A #1, B #2, C #3, the unknown plan #4; listed by parallel duration, each header numbered
    assert headers == ["Plan #2 with 48.2 (58.9) cost and 4 steps:", "Plan #1 with 49.3 (49.3) cost and 3 steps:",
                       "Plan #4 with 49.3 (49.3) cost and 4 steps (1 unknown action costed 0):",
                       "Plan #3 with 57.6 (68.3) cost and 4 steps:"]
    assert B19.replace("Plan with", "Plan #2 with") in r.stdout
    assert fake_pipeline[0][0].problem == "attend_table4"
    assert "no --problem" not in r.stderr


def test_without_problem_the_door_scenario_is_used_and_said_with_v(fake_pipeline):
    r = CliRunner().invoke(main, ["evaluate"])
    assert r.exit_code == 0, r.output
    assert r.stderr == ""  # quiet by default
    r = CliRunner().invoke(main, ["-v", "evaluate"])
    assert "using the shipped 'door' scenario" in r.stderr
    assert fake_pipeline[0][0].problem is None


def test_evaluate_prints_the_chosen_listing_and_the_choices_table(fake_pipeline):
    r = CliRunner().invoke(main, ["evaluate", "--problem", "x", "--metric", "parallel", "--unknown", "skip"])
    assert r.exit_code == 0, r.output
    assert B19.replace("Plan with", "Plan #2 with") in r.stdout
    assert "M1 steps" in r.stdout and "M3 parallel" in r.stdout
    assert fake_pipeline[0][1] == Settings(unknown="skip", schedule="nested", plan_limit=10_000)  # --plan-limit default


def test_evaluate_json(fake_pipeline):
    r = CliRunner().invoke(main, ["evaluate", "--problem", "x", "--metric", "M2", "--format", "json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["metric"] == "sequential"
    # zero policy: the unknown plan (#4) ties A's sequential 49.29 but A (#1) is earlier
    assert doc["best"] == {"steps": 1, "sequential": 1, "parallel": 2}
    assert doc["plans"][3]["known"] is False
    assert doc["savings"]["parallel"]["parallel"] == pytest.approx(49.2918764569 - 48.1801468958)


def test_plan_json(fake_pipeline):
    r = CliRunner().invoke(main, ["plan", "--problem", "x", "--format", "json", "--schedule", "earliest"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert len(doc["plans"]) == 4 and doc["schedule_mode"] == "earliest"


def test_bad_metric_is_a_usage_error(fake_pipeline):
    r = CliRunner().invoke(main, ["evaluate", "--problem", "x", "--metric", "fastest"])
    assert r.exit_code == 2
    assert r.stderr.startswith("plev: error: ") and "fastest" in r.stderr and len(r.stderr.splitlines()) == 1


def test_difference_note_names_the_earlier_steps():
    from test_evaluate import EFFECTS, Eff, table

    from plev_cli.evaluator.choice.evaluation import DistinctPlan, evaluate_plans
    from plev_cli.evaluator.parallel.parallelize import load_resources
    from plev_cli.render.listing import difference_note
    # 0 torso (19.01 s) ∥ 1 arm to side; 2 tuck waits only for 1 (same arms).  Nested: ( ( [0 1] 2 ) ) =
    # max(19.0144878049, 1) + 10.7535128205 = 29.7680006254; earliest: 2 starts at 1 s, ends 11.75 < 19.01.
    side = ("!MOVE_ARM_TO_SIDE", "RIGHTARM1")
    torso = ("!MOVE_TORSO", "TORSODOWNPOSTURE")
    effects = {torso: EFFECTS[torso], side: Eff(), TUCK: Eff()}
    durations = table({side: 1.0})
    ev = evaluate_plans("x", "y", [DistinctPlan((torso, side, TUCK), 1)], lambda s: [effects[t] for t in s],
                        durations, load_resources())
    p = ev.plans[0]
    assert p.parallel == pytest.approx(19.0144878049 + 10.7535128205)
    assert p.earliest.makespan == pytest.approx(19.0144878049)
    assert difference_note(p) == ("Earliest-start schedule: 19.0 s instead of 29.8 s (critical path: steps 1; "
                                  "starts earlier: step 3 at 1.0 s instead of 19.0 s)")
    assert difference_note(evaluate([PLAN_B]).plans[0]) is None


def test_estimated_actions_are_flagged_in_the_listing_and_the_table():
    from rich.console import Console
    from test_evaluate import table

    from plev_cli.evaluator.durations.sources import Estimate
    from plev_cli.render.tables import choices_table
    # the left arm's move estimated at 2 s (a made-up figure; only the flagging is tested)
    durations = table().overlay(type(table())({(LEFT_SIDE[0], LEFT_SIDE[1:]): Estimate(2.0, 0.5, 3, "estimate")}))
    ev = evaluate([(BLIND, TUCK, LEFT_SIDE, SLOW4)], durations=durations)
    lines = listing_lines(ev.plans[0])
    # 11.6365 + 10.7535128205 + 2 + 26.9018636364 = 51.2918764569; nothing parallel (all hold the arms)
    assert lines[0] == "Plan with 51.3 (51.3) cost and 4 steps (1 estimated duration):"
    assert "  -!MOVE_ARM_TO_SIDE LEFTARM1- 2 (estimated)" in lines
    console = Console(width=120, record=True)
    console.print(choices_table(ev))
    assert "est." in console.export_text()  # the known column: estimated, not measured


def test_pruned_metrics_are_not_computed_rows():
    from rich.console import Console

    from plev_cli.render.tables import choices_table
    ev = evaluate([PLAN_A, PLAN_B, PLAN_C], Settings(prune=("parallel",)))
    assert dict(ev.choices) == {"steps": None, "sequential": None, "parallel": 1}
    console = Console(width=120, record=True)
    console.print(choices_table(ev))
    out = console.export_text()
    assert out.count("not computed") == 2 and "none eligible" not in out
    assert evaluation_json(ev)["best"] == {"steps": None, "sequential": None, "parallel": 2}


def test_each_duration_says_where_it_came_from_in_text_and_json():
    from test_evaluate import table

    from plev_cli.evaluator.durations.sources import DurationTable, Estimate
    from plev_cli.render.listing import sources_note
    # the tuck learned from the store (a made-up 9.5 s), the left arm unknown, the rest from the CSV
    learned = DurationTable({(TUCK[0], TUCK[1:]): Estimate(9.5, 0.2, 12, "store")})
    ev = evaluate([(BLIND, TUCK, LEFT_SIDE, SLOW4)], durations=table().overlay(learned))
    lines = listing_lines(ev.plans[0])
    assert "  -!TUCK_ARMS ARMTUCKEDPOSTURE ARMTUCKEDPOSTURE- 9.5 (store)" in lines
    assert "  -!MOVE_ARM_TO_SIDE LEFTARM1- 0 (unknown)" in lines
    assert "  -!MOVE_BASE_BLIND PREMANIPULATIONAREAEASTCOUNTER1 MANIPULATIONAREAEASTCOUNTER1- 11.6365" in lines
    assert sources_note(ev.plans) == ("Duration sources (actions listed): csv 2, store 1, unknown 1; unmarked "
                                      "durations come from the durations CSV.")
    doc = evaluation_json(ev)
    assert [a["source"] for a in doc["plans"][0]["actions"]] == ["csv", "store", "unknown", "csv"]
    assert sources_note(evaluate([PLAN_A]).plans) is None  # all from the CSV: nothing to say
