"""Exact switch points (plev_cli/sensitivity.py): the math on hand-made data, then chapter 7.

Expected numbers are derived by hand from thesis-results.md §1 (the durations, also shipped as
durations/thesis.csv) — every plan duration is linear in the varied quantity, so each switch point
is where two such lines cross.
"""

from fractions import Fraction as F

import pytest

from plev_cli import paths
from plev_cli.analysis.sensitivity import (
    ActionCost,
    Line,
    PlanShape,
    VaryError,
    affine,
    analyse,
    crossing,
    earliest_function,
    line,
    lower_envelope,
    nested_function,
    parse_range,
    parse_vary,
    pwl_max,
    pwl_sum,
    switch_points,
    winner_at,
)
from plev_cli.evaluator.durations import sources as durations
from plev_cli.evaluator.parallel.schedule import Par, Seq

# --------------------------------------------------------------------------- piecewise-linear math


def test_max_of_two_lines_has_one_break_where_they_cross():
    f = pwl_max([affine(line(0, 1)), affine(line(4, -1))])  # x and 4 − x cross at 2
    assert f.breaks == (F(2),)
    assert f.at(F(0)) == 4 and f.at(F(2)) == 2 and f.at(F(5)) == 5


def test_sum_of_maxima_is_convex_and_exact():
    f = pwl_sum([pwl_max([affine(line(0, 1)), affine(line(1))]), pwl_max([affine(line(0, -1)), affine(line(0))])])
    # max(x, 1) + max(−x, 0): breaks at 0 and 1; value 1 − x left of 0, 1 on [0, 1], x right of 1
    assert f.breaks == (F(0), F(1))
    assert [f.at(F(x)) for x in (-2, 0, F(1, 2), 3)] == [3, 1, 1, 3]


def test_nested_schedule_function():
    # ( 0 [ 1 2 ] ) with durations 2, x, 3: 2 + max(x, 3)
    f = nested_function(Seq((0, Par((1, 2)))), [line(2), line(0, 1), line(3)])
    assert f.breaks == (F(3),) and f.at(F(0)) == 5 and f.at(F(7)) == 9


def test_crossing_of_parallel_lines_is_none():
    assert crossing(line(0, 2), line(5, 2)) is None
    assert crossing(line(0, 2), line(6, -1)) == 2


def test_lower_envelope_names_every_switch_exactly():
    fs = [affine(line(10)), affine(line(0, 1)), affine(line(F(25, 2), F(-1, 2)))]
    # x < 12.5 − x/2 ⇔ x < 25/3 (where both are below 10); right of 25/3, 12.5 − x/2 is the smallest
    segs = lower_envelope(fs)
    assert [s.winner for s in segs] == [1, 2]
    assert switch_points(segs) == (F(25, 3),)


def test_lower_envelope_ties_go_to_the_smaller_key():
    fs = [affine(line(3)), affine(line(3))]
    assert [s.winner for s in lower_envelope(fs, keys=[1, 0])] == [1]


def test_lower_envelope_respects_the_range():
    fs = [affine(line(0, 1)), affine(line(5))]
    segs = lower_envelope(fs, lo=F(6), hi=F(9))
    assert [(s.lo, s.hi, s.winner) for s in segs] == [(F(6), F(9), 1)]
    assert winner_at(lower_envelope(fs), F(5)) == 1  # right of the switch at 5


def test_earliest_function_is_the_critical_path():
    # 0 → 2, 1 → 2; durations x, 3, 1: finish(2) = max(x, 3) + 1
    f = earliest_function(((), (), (0, 1)), [line(0, 1), line(3), line(1)])
    assert f.breaks == (F(3),)
    assert f.at(F(0)) == 4 and f.at(F(10)) == 11


# --------------------------------------------------------------------------- --vary / --range parsing


def test_parse_vary_kinds():
    assert parse_vary("!MOVE_BASE_PARAM * SLOW").kind == "shift"
    d = parse_vary("!move_base_param * slow - !MOVE_BASE_PARAM * FAST")
    assert d.kind == "diff" and d.reference.tokens == ("!MOVE_BASE_PARAM", "*", "FAST")
    assert parse_vary("length:!MOVE_BASE_PARAM NEARAREADOOR*HALLWAY").kind == "length"
    assert parse_vary("MOVE_TORSO").pattern.tokens == ("!MOVE_TORSO",)


@pytest.mark.parametrize("text,col", [
    ("warp:!MOVE_TORSO", 1),
    ("diff:!MOVE_TORSO", 6),
    ("!MOVE_BASE_PARAM * SLOW - !MOVE_BASE_PARAM *", 1),
    ("!MOVE_BASE_PARAM * SLOW - !MOVE_BASE_PARAM * S*", 1),
    ("", 1),
])
def test_parse_vary_errors_point_at_the_option(text, col):
    with pytest.raises(VaryError) as e:
        parse_vary(text)
    assert str(e.value).startswith(f"--vary:1:{col}: ")


def test_parse_range():
    assert parse_range("0:20") == (0, 20)
    assert parse_range(":2.5") == (None, F(5, 2))
    for bad in ("5", "3:1", "a:2"):
        with pytest.raises(VaryError):
            parse_range(bad)


# --------------------------------------------------------------------------- chapter 7 on hand-built plans

TABLE = durations.load_csv(paths.DEFAULT_DURATIONS)  # thesis-results.md §1
SLOW_MINUS_FAST = parse_vary("!MOVE_BASE_PARAM * SLOW - !MOVE_BASE_PARAM * FAST")

BLIND1 = ("!MOVE_BASE_BLIND", "PREMANIPULATIONAREAEASTCOUNTER1", "MANIPULATIONAREAEASTCOUNTER1")
TUCK = ("!TUCK_ARMS", "ARMTUCKEDPOSTURE", "ARMTUCKEDPOSTURE")
DOWN, UP = ("!MOVE_TORSO", "TORSODOWNPOSTURE"), ("!MOVE_TORSO", "TORSOUPPOSTURE")
CARRY, SIDE = ("!MOVE_ARMS_TO_CARRYPOSTURE",), ("!MOVE_ARM_TO_SIDE", "RIGHTARM1")
PICK, PLACE = ("!PICK_FROM_TRAY", "PEPPERMILL", "RIGHTARM1"), ("!PLACE_ON_TRAY", "PEPPERMILL", "RIGHTARM1", "TRAYAREARIGHT1")


def drive(table: int, speed: str):
    return ("!MOVE_BASE_PARAM", f"PREMANIPULATIONAREASOUTHTABLE{table}", speed, "PREMANIPULATIONAREAEASTCOUNTER1")


def shape(index, steps, schedule) -> PlanShape:
    acts = []
    for op, *args in steps:
        est = TABLE.get(op, tuple(args))
        acts.append(ActionCost(op, tuple(args), est.mean, est.known))
    return PlanShape(index, tuple(acts), schedule)


def attend_plans(t: int):
    """Thesis §4 attend table: A = blind, tuck, SLOW; B = blind, [down, tuck], FAST; C = the same SLOW."""
    nested = Seq((0, Seq((Par((1, 2)), 3))))
    return [shape(0, [BLIND1, TUCK, drive(t, "SLOW")], Seq((0, 1, 2))),
            shape(1, [BLIND1, DOWN, TUCK, drive(t, "FAST")], nested),
            shape(2, [BLIND1, DOWN, TUCK, drive(t, "SLOW")], nested)]


def pepper_plans(t: int):
    """Thesis §4 pepper mill: A = blind, tuck, SLOW; B = Listing B.56's nine steps and structure
    ( BLIND PICK ( [CARRY DOWN] FAST ( [SIDE UP] PLACE TUCK ) ) )."""
    b = [BLIND1, PICK, CARRY, DOWN, drive(t, "FAST"), SIDE, UP, PLACE, TUCK]
    nested = Seq((0, 1, Seq((Par((2, 3)), 4, Seq((Par((5, 6)), 7, 8))))))
    return [shape(0, [BLIND1, TUCK, drive(t, "SLOW")], Seq((0, 1, 2))), shape(1, b, nested)]


def mean(step) -> F:
    return F(TABLE.get(step[0], step[1:]).mean)


def test_attend_table_switch_points():
    # With slow = fast + Δ:  A = blind + tuck + fast + Δ,  B_par = blind + max(down, tuck) + fast,
    # B_seq = blind + down + tuck + fast.
    # parallel:   A = B_par ⇔ Δ = max(down, tuck) − tuck = 19.0144878049 − 10.7535128205 = 8.2609749844
    # sequential: A = B_seq ⇔ Δ = down = 19.0144878049
    # (thesis, by regression over tables 1–4: 8.32 s and 18.93 s)
    for t in (1, 2, 3, 4):  # the fast drive's own duration cancels: the same Δ* for every table
        a = analyse(attend_plans(t), SLOW_MINUS_FAST, TABLE.get)
        assert switch_points(a.envelopes["parallel"]) == (mean(DOWN) - mean(TUCK),)
        assert switch_points(a.envelopes["sequential"]) == (mean(DOWN),)
        assert [s.winner for s in a.envelopes["parallel"]] == [0, 1]
        assert a.envelopes["steps"][0].winner == 0 and len(a.envelopes["steps"]) == 1
    assert round(float(mean(DOWN) - mean(TUCK)), 2) == 8.26 and round(float(mean(DOWN)), 2) == 19.01


def test_attend_table_present_difference_and_choice():
    a = analyse(attend_plans(4), SLOW_MINUS_FAST, TABLE.get)
    # table 4: Δ = 26.9018636364 − 17.5291590909 = 9.3727045455 > 8.26, so M3 picks B (thesis §4)
    assert a.current == (mean(drive(4, "SLOW")) - mean(drive(4, "FAST")),)
    assert winner_at(a.envelopes["parallel"], a.current[0]) == 1
    assert winner_at(a.envelopes["sequential"], a.current[0]) == 0
    # the domain keeps the varied SLOW drive non-negative: Δ ≥ −fast
    assert a.lo == -mean(drive(4, "FAST")) and a.hi is None


def test_pepper_mill_switch_points():
    # A = blind + tuck + fast + Δ;  B_par = blind + pick + max(carry, down) + fast + max(side, up) + place + tuck
    # parallel:   Δ* = pick + down + up + place            = 22 + 19.0144878049 + 21.7206086957 + 33 = 95.7350965006
    # sequential: Δ* = pick + carry + down + side + up + place
    #                = 22 + 13.5361914894 + 19.0144878049 + 12.7538043478 + 21.7206086957 + 33 = 122.0250923378
    # (thesis, by regression: 96.16 s and 121.0 s)
    a = analyse(pepper_plans(4), SLOW_MINUS_FAST, TABLE.get)
    par = mean(PICK) + max(mean(CARRY), mean(DOWN)) + max(mean(SIDE), mean(UP)) + mean(PLACE)
    seq = mean(PICK) + mean(CARRY) + mean(DOWN) + mean(SIDE) + mean(UP) + mean(PLACE)
    assert switch_points(a.envelopes["parallel"]) == (par,)
    assert switch_points(a.envelopes["sequential"]) == (seq,)
    assert (round(float(par), 2), round(float(seq), 2)) == (95.74, 122.03)


def test_shift_moves_the_switch_by_the_present_difference():
    # shifting only table 4's SLOW drive: switch at Δ* − Δ(table 4) = 8.2609749844 − 9.3727045455 < 0
    a = analyse(attend_plans(4), parse_vary("!MOVE_BASE_PARAM PREMANIPULATIONAREASOUTHTABLE4 SLOW"))
    want = mean(DOWN) - mean(TUCK) - (mean(drive(4, "SLOW")) - mean(drive(4, "FAST")))
    assert switch_points(a.envelopes["parallel"]) == (want,)
    assert a.current == (0,)


def test_pattern_matching_nothing_is_an_error():
    with pytest.raises(VaryError, match="matches no action"):
        analyse(attend_plans(1), parse_vary("!FLY"))


def test_unknown_reference_is_an_error():
    plans = [shape(0, [("!MOVE_BASE_PARAM", "X", "SLOW", "Y")], Seq((0,)))]
    with pytest.raises(VaryError, match="has no duration"):
        analyse(plans, SLOW_MINUS_FAST, TABLE.get)


def test_the_thesis_door_model_by_two_points():
    # Fig. 7.2 draws each plan's whole duration as a line through its narrow-door point (d = 4.6 m) and its
    # wide-door point (d = 9.5 m).  From §1's durations:
    #   S  (no torso, all SLOW): wide 10.9211875 + 10.7535128205 + 44.06175 + 10.1771052632 + 26.3236842105
    #      = 102.2372397942; at the narrow door (door attribute removed) with 26.0026 + 10.6 + 8.2623: 66.5396003205
    #   A  (torso first, all FAST): narrow par 10.9211875 + 19.0144878049 + 18.3392 + 9.4315 + 6.0564 = 63.7627753049,
    #      seq + 10.7535128205 = 74.5162881254; wide par 10.9211875 + 19.0144878049 + 27.4094736842 + 8.9860555556
    #      + 15.959 = 82.2902045447, seq 93.0437173652
    # Where the lines cross: 3.81 m (parallel) and 6.88 m (sequential) — the thesis says 4.18 m and 7.04 m.
    # Its numbers follow if S's narrow point used the FAST traverse 9.4315 instead of 10.6 (S_n = 65.3711003205):
    # 4.17 m and 7.04 m (docs/beyond.md).
    def through(y1, y2):
        b = (F(y2) - F(y1)) / F("4.9")
        return affine(Line(F(y1) - F("4.6") * b, b))
    s_wide = F("102.2372397942")
    for s_narrow, want in ((F("66.5396003205"), (3.81, 6.88)), (F("65.3711003205"), (4.17, 7.04))):
        s = through(s_narrow, s_wide)
        par = switch_points(lower_envelope([s, through("63.7627753049", "82.2902045447")]))
        seq = switch_points(lower_envelope([s, through("74.5162881254", "93.0437173652")]))
        assert (round(float(par[0]), 2), round(float(seq[0]), 2)) == want


# --------------------------------------------------------------------------- chapter 7 through the CLI
DIFF = "!MOVE_BASE_PARAM * SLOW - !MOVE_BASE_PARAM * FAST"


def run_json(*args):
    import json

    from click.testing import CliRunner

    from plev_cli.cli import main
    r = CliRunner().invoke(main, ["sensitivity", *args, "--format", "json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.output)


def plan_ops(doc, index):
    """The plan's steps ([operator, argument, ...] each); its n_steps says how many."""
    plan = doc["plans"][str(index)]
    assert plan["n_steps"] == len(plan["steps"])
    return plan["steps"]


@pytest.mark.parametrize("t", [1, 2, 3, 4])
def test_cli_attend_table(t):
    doc = run_json("--problem", f"attend_table{t}", "--vary", DIFF)
    # derived in test_attend_table_switch_points: Δ* = down − tuck (parallel), Δ* = down (sequential)
    assert doc["metrics"]["parallel"]["switch_points"] == [float(mean(DOWN) - mean(TUCK))]
    assert doc["metrics"]["sequential"]["switch_points"] == [float(mean(DOWN))]
    assert doc["metrics"]["steps"]["switch_points"] == []
    assert doc["current"] == [float(mean(drive(t, "SLOW")) - mean(drive(t, "FAST")))]
    first, last = doc["metrics"]["parallel"]["segments"]
    assert len(plan_ops(doc, first["plan"])) == 3 and len(plan_ops(doc, last["plan"])) == 4


def test_cli_pepper_mill():
    # --unknown skip: the left-arm plans have no durations (thesis-results §7)
    doc = run_json("--problem", "pepper_mill4", "--vary", DIFF, "--unknown", "skip")
    par = mean(PICK) + max(mean(CARRY), mean(DOWN)) + max(mean(SIDE), mean(UP)) + mean(PLACE)
    seq = mean(PICK) + mean(CARRY) + mean(DOWN) + mean(SIDE) + mean(UP) + mean(PLACE)
    assert doc["metrics"]["parallel"]["switch_points"] == [float(par)]  # 95.74 s
    assert doc["metrics"]["sequential"]["switch_points"] == [float(seq)]  # 122.03 s


DOOR_WORLD = str(__import__("pathlib").Path(__file__).parent / "data" / "door_world.json")
TO_DOORS = "!MOVE_BASE_PARAM NEARAREADOOR*HALLWAY * PREMANIPULATIONAREAEASTCOUNTER2"
# the two-point driving model (test_estimate.py): SLOW a_s + b_s·d, FAST a_f + b_f·d
B_S = (F(44.06175) - F(26.0026)) / (F(9.5) - F(4.6))
A_S = F(26.0026) - F(4.6) * B_S


def test_cli_door_wide_door_moves():
    # Only door 2 (wide) moves: d2 = x; door 1 stays at 4.6 m with its measured drives.
    # S = blind + tuck + (a_s + b_s·x) + 10.1771052632 + 26.3236842105, A_seq = 74.5162881254 (narrow, FAST)
    # S = A_seq ⇔ x = (A_seq − blind − tuck − 36.5007894737 − a_s) / b_s = 1.978 m.
    # Parallel: A_par = 63.7627753049 < S(0) = 67.2246 and < the wide all-FAST plan 64.705 + 1.851·x: no switch.
    doc = run_json("--problem", "door", "--world", DOOR_WORLD, "--fit", TO_DOORS,
                   "--vary", "length:!MOVE_BASE_PARAM NEARAREADOORWIDEHALLWAY * PREMANIPULATIONAREAEASTCOUNTER2")
    blind = mean(("!MOVE_BASE_BLIND", "PREMANIPULATIONAREAEASTCOUNTER2", "MANIPULATIONAREAEASTCOUNTER2"))
    a_seq = blind + mean(DOWN) + mean(TUCK) + F(18.3392) + F(9.4315) + F(6.0564)
    x = (a_seq - blind - mean(TUCK) - F(10.1771052632) - F(26.3236842105) - A_S) / B_S
    seq = doc["metrics"]["sequential"]
    assert seq["switch_points"] == pytest.approx([float(x)], abs=1e-9)
    assert len(plan_ops(doc, seq["segments"][0]["plan"])) == 5  # S, the five-step plan, below 1.98 m
    assert doc["metrics"]["parallel"]["switch_points"] == []
    assert doc["current"] == [9.5]


def test_cli_door_both_doors_at_the_same_distance():
    # Both doors at x (both counter 2 → door drives x metres long).  S − A_par = 12.75 s + (slow(x) − fast(x)),
    # S − A_seq = 2.0 s + (slow(x) − fast(x)): S never wins for x ≥ 0 — its remaining legs through the wide door
    # (36.5 s SLOW) cost more than A's (15.5 s FAST).  The only switch is where the fitted lines give
    # slow(x) = fast(x), x = (a_f − a_s)/(b_s − b_f) = 0.4225 m, between plans driving the first leg SLOW or FAST.
    doc = run_json("--problem", "door", "--world", DOOR_WORLD, "--vary", f"length:{TO_DOORS}")
    b_f = (F(27.4094736842) - F(18.3392)) / (F(9.5) - F(4.6))
    a_f = F(18.3392) - F(4.6) * b_f
    x0 = float((a_f - A_S) / (B_S - b_f))
    for m in ("parallel", "sequential"):
        assert doc["metrics"][m]["switch_points"] == pytest.approx([x0], abs=1e-9)
        assert all(len(plan_ops(doc, s["plan"])) == 6 for s in doc["metrics"][m]["segments"])
    assert sorted(doc["current"]) == [4.6, 9.5]


@pytest.mark.parametrize("args,start", [
    (["--vary", "warp:x"], "plev: error: --vary: unknown kind"),
    (["--vary", "!MOVE_TORSO", "--range", "5:1"], "plev: error: --range: empty range"),
    (["--vary", "!MOVE_TORSO", "--out", "x.jpg"], "plev: error: --out: cannot write jpg"),
    (["--vary", "length:!MOVE_BASE_PARAM", "--world", "/nonexistent/w.json"], "/nonexistent/w.json: no such file"),
    (["--vary", "!FLY"], "plev: error: --vary: !FLY matches no action"),
])
def test_cli_errors_are_one_line_exit_2(args, start, tmp_path):
    from click.testing import CliRunner

    from plev_cli.cli import main
    r = CliRunner().invoke(main, ["sensitivity", "--problem", "attend_table4", *args])
    assert r.exit_code == 2 and r.output.startswith(start) and r.output.count("\n") == 1, r.output


def test_cli_text_output_names_the_switch_points():
    from click.testing import CliRunner

    from plev_cli.cli import main
    r = CliRunner().invoke(main, ["sensitivity", "--problem", "attend_table1", "--vary", DIFF])
    assert r.exit_code == 0, r.output
    assert "M3 (parallel) — switch points: 8.26 s" in r.output
    assert "M2 (sequential) — switch points: 19.01 s" in r.output
    assert "M1 (steps) — switch points: none" in r.output


def test_cli_door_torso_shift_is_piecewise_linear():
    # Shift x on !MOVE_TORSO TORSODOWNPOSTURE.  Plan A (narrow door, all FAST, Listing 6.3) runs the torso in
    # parallel with the tuck: A_par(x) = blind + max(down + x, tuck) + 18.3392 + 9.4315 + 6.0564, with a break
    # at x = tuck − down = −8.2609749844.  S (no torso) stays 102.2372397942.  For x ≥ −8.26,
    # A_par = 63.7627753049 + x, so S wins from x = 102.2372397942 − 63.7627753049 = 38.4744644893 s.
    doc = run_json("--problem", "door", "--metric", "parallel", "--vary", "!MOVE_TORSO TORSODOWNPOSTURE")
    blind = mean(("!MOVE_BASE_BLIND", "PREMANIPULATIONAREAEASTCOUNTER2", "MANIPULATIONAREAEASTCOUNTER2"))
    s = blind + mean(TUCK) + F(44.06175) + F(10.1771052632) + F(26.3236842105)
    a = blind + mean(DOWN) + F(18.3392) + F(9.4315) + F(6.0564)
    assert doc["metrics"]["parallel"]["switch_points"] == [float(s - a)]
    last = doc["metrics"]["parallel"]["segments"][-1]["plan"]
    assert len(plan_ops(doc, last)) == 5  # S
    assert doc["domain"] == [float(-mean(DOWN)), None]
