"""The thesis's results, end to end: domain + problem + durations/thesis.csv → plans, listings, choices.

Expected data come from the thesis (Appendix B, Listings 6.1–6.4, 7.1–7.2) and thesis-results.md §4, typed
in here.  Listings are written in the thesis's own shape notation (thesis-results §2, B.56:
``( BLIND PICK ( [CARRY TORSO] FAST ( [SIDE TORSO_UP] PLACE TUCK ) ) )``): ``(``/``)`` a sequential list,
``[``/``]`` a parallel one, every other token one action line exactly as the thesis prints it.  The
comparison is line for line with indentation aside.  OCR noise is fixed (ARMIUCKEDPOSTURE, COUNTERI,
missing ``!`` and ``_``, line wraps); the typo of §1 is fixed (B.21 prints FAST for the SLOW drive).

Listings the OCR lost (B.9, B.14, B.15, B.21, B.33, B.40, B.41, B.44, B.53 and the damaged B.47) are
rebuilt from the text's description of the plan (ch. 6 categories, thesis-results §4) with the headers of
§4 (derived ones marked there): they are marked ``lost`` below.
"""

from __future__ import annotations

import csv
import functools
import math
import re

import pytest

from plev_cli import paths
from plev_cli.evaluator.choice.evaluation import Settings
from plev_cli.evaluator.pipeline import Sources, evaluate_problem
from plev_cli.render.listing import listing_lines

# --------------------------------------------------------------------------- action lines, as printed

C1, C2 = "PREMANIPULATIONAREAEASTCOUNTER1", "PREMANIPULATIONAREAEASTCOUNTER2"
T = {i: f"PREMANIPULATIONAREASOUTHTABLE{i}" for i in range(1, 5)}
NH, NR = "NEARAREADOORNARROWHALLWAY", "NEARAREADOORNARROWRESTAURANT"
WH, WR = "NEARAREADOORWIDEHALLWAY", "NEARAREADOORWIDERESTAURANT"

ACTIONS = {
    "BLIND1": "-!MOVE_BASE_BLIND PREMANIPULATIONAREAEASTCOUNTER1 MANIPULATIONAREAEASTCOUNTER1- 11.6365",
    "BLIND2": "-!MOVE_BASE_BLIND PREMANIPULATIONAREAEASTCOUNTER2 MANIPULATIONAREAEASTCOUNTER2- 10.9211875",
    "TUCK": "-!TUCK_ARMS ARMTUCKEDPOSTURE ARMTUCKEDPOSTURE- 10.7535128205",
    "TORSO_DOWN": "-!MOVE_TORSO TORSODOWNPOSTURE- 19.0144878049",
    "TORSO_UP": "-!MOVE_TORSO TORSOUPPOSTURE- 21.7206086957",
    "CARRY": "-!MOVE_ARMS_TO_CARRYPOSTURE- 13.5361914894",
    "SIDE": "-!MOVE_ARM_TO_SIDE RIGHTARM1- 12.7538043478",
    "PICK": "-!PICK_FROM_TRAY PEPPERMILL RIGHTARM1- 22",
    "PLACE": "-!PLACE_ON_TRAY PEPPERMILL RIGHTARM1 TRAYAREARIGHT1- 33",
}
_DRIVES = {  # token: (to, speed, origin, duration as printed)
    "C1T1S": (T[1], "SLOW", C1, "9.8302608696"), "C1T1F": (T[1], "FAST", C1, "7.85908"),
    "C1T2S": (T[2], "SLOW", C1, "13.9501304348"), "C1T2F": (T[2], "FAST", C1, "10.14848"),
    "C1T3S": (T[3], "SLOW", C1, "21.361"), "C1T3F": (T[3], "FAST", C1, "15.4111538462"),
    "C1T4S": (T[4], "SLOW", C1, "26.9018636364"), "C1T4F": (T[4], "FAST", C1, "17.5291590909"),
    "C2NHS": (NH, "SLOW", C2, "26.0026"), "C2NHF": (NH, "FAST", C2, "18.3392"),
    "NHNRS": (NR, "SLOW", NH, "10.6"), "NHNRF": (NR, "FAST", NH, "9.4315"),
    "NRT4S": (T[4], "SLOW", NR, "8.2623"), "NRT4F": (T[4], "FAST", NR, "6.0564"),
    "C2WHS": (WH, "SLOW", C2, "44.06175"), "C2WHF": (WH, "FAST", C2, "27.4094736842"),
    "WHWRS": (WR, "SLOW", WH, "10.1771052632"), "WHWRF": (WR, "FAST", WH, "8.9860555556"),
    "WRT4S": (T[4], "SLOW", WR, "26.3236842105"), "WRT4F": (T[4], "FAST", WR, "15.959"),
}
for _tok, (_to, _speed, _from, _d) in _DRIVES.items():
    ACTIONS[_tok] = f"-!MOVE_BASE_PARAM {_to} {_speed} {_from}- {_d}"


def expand(header: str, shape: str) -> list[str]:
    return [header] + [tok if tok in "()[]" else ACTIONS[tok] for tok in shape.split()]


def steps_of(lines: list[str]) -> tuple[tuple[str, ...], ...]:
    """The plan steps a listing shows (its action lines, durations dropped)."""
    out = []
    for line in lines[1:]:
        if line in "()[]":
            continue
        words = line.rsplit("- ", 1)[0].strip("-")
        out.append(tuple(words.split()))
    return tuple(out)


# --------------------------------------------------------------------------- the thesis's listings

def _attend(t: int, a: str, b: str, c: str) -> dict:
    return {
        "A": (f"attend_table{t}", a, f"( BLIND1 TUCK C1T{t}S )"),
        "B": (f"attend_table{t}", b, f"( BLIND1 ( [ TORSO_DOWN TUCK ] C1T{t}F ) )"),
        "C": (f"attend_table{t}", c, f"( BLIND1 ( [ TORSO_DOWN TUCK ] C1T{t}S ) )"),
    }


AT = {t: _attend(t, *h) for t, h in {
    1: ("Plan with 32.2 (32.2) cost and 3 steps:", "Plan with 38.5 (49.3) cost and 4 steps:",
        "Plan with 40.5 (51.2) cost and 4 steps:"),
    2: ("Plan with 36.3 (36.3) cost and 3 steps:", "Plan with 40.8 (51.6) cost and 4 steps:",
        "Plan with 44.6 (55.4) cost and 4 steps:"),
    3: ("Plan with 43.8 (43.8) cost and 3 steps:", "Plan with 46.1 (56.8) cost and 4 steps:",
        "Plan with 52.0 (62.8) cost and 4 steps:"),
    4: ("Plan with 49.3 (49.3) cost and 3 steps:", "Plan with 48.2 (58.9) cost and 4 steps:",
        "Plan with 57.6 (68.3) cost and 4 steps:"),
}.items()}

_N1 = "( BLIND2 ( [ TORSO_DOWN TUCK ] C2NH{} NHNR{} NRT4{} ) )"  # category 1.1
_W1 = "( BLIND2 ( [ TORSO_DOWN TUCK ] C2WH{} WHWR{} WRT4{} ) )"  # category 1.2
_N2 = "( BLIND2 TUCK C2NHS TORSO_DOWN NHNR{} NRT4{} )"  # category 2.1
_W21 = "( BLIND2 TUCK C2WHS TORSO_DOWN WHWR{} WRT4{} )"  # category 2.2.1
_W22 = "( BLIND2 TUCK C2WHS WHWRS TORSO_DOWN WRT4{} )"  # category 2.2.2
DOOR = {  # plan letter: (header, shape); the thesis's order (sorted by parallel duration)
    "A": ("Plan with 63.8 (74.5) cost and 6 steps:", _N1.format("F", "F", "F")),
    "B": ("Plan with 64.9 (75.7) cost and 6 steps:", _N1.format("F", "S", "F")),
    "C": ("Plan with 66.0 (76.7) cost and 6 steps:", _N1.format("F", "F", "S")),
    "D": ("Plan with 67.1 (77.9) cost and 6 steps:", _N1.format("F", "S", "S")),
    "E": ("Plan with 71.4 (82.2) cost and 6 steps:", _N1.format("S", "F", "F")),
    "F": ("Plan with 72.6 (83.3) cost and 6 steps:", _N1.format("S", "S", "F")),
    "G": ("Plan with 73.6 (84.4) cost and 6 steps:", _N1.format("S", "F", "S")),
    "H": ("Plan with 74.8 (85.6) cost and 6 steps:", _N1.format("S", "S", "S")),
    "I": ("Plan with 82.2 (82.2) cost and 6 steps:", _N2.format("F", "F")),  # lost
    "J": ("Plan with 82.3 (93.0) cost and 6 steps:", _W1.format("F", "F", "F")),
    "K": ("Plan with 83.3 (83.3) cost and 6 steps:", _N2.format("S", "F")),
    "L": ("Plan with 83.5 (94.2) cost and 6 steps:", _W1.format("F", "S", "F")),
    "M": ("Plan with 84.4 (84.4) cost and 6 steps:", _N2.format("F", "S")),
    "N": ("Plan with 85.6 (85.6) cost and 6 steps:", _N2.format("S", "S")),
    "O": ("Plan with 92.7 (103.4) cost and 6 steps:", _W1.format("F", "F", "S")),
    "P": ("Plan with 93.8 (104.6) cost and 6 steps:", _W1.format("F", "S", "S")),  # lost
    "Q": ("Plan with 98.9 (109.7) cost and 6 steps:", _W1.format("S", "F", "F")),  # lost
    "R": ("Plan with 100.1 (110.9) cost and 6 steps:", _W1.format("S", "S", "F")),
    "S": ("Plan with 102.2 (102.2) cost and 5 steps:", "( BLIND2 TUCK C2WHS WHWRS WRT4S )"),
    "T": ("Plan with 109.3 (120.1) cost and 6 steps:", _W1.format("S", "F", "S")),  # lost
    "U": ("Plan with 109.7 (109.7) cost and 6 steps:", _W21.format("F", "F")),
    "V": ("Plan with 110.5 (121.3) cost and 6 steps:", _W1.format("S", "S", "S")),
    "W": ("Plan with 110.9 (110.9) cost and 6 steps:", _W22.format("F")),  # damaged
    "X": ("Plan with 110.9 (110.9) cost and 6 steps:", _W21.format("S", "F")),
    "Y": ("Plan with 120.1 (120.1) cost and 6 steps:", _W21.format("F", "S")),
    "Z": ("Plan with 121.3 (121.3) cost and 6 steps:", _W21.format("S", "S")),
    "AA": ("Plan with 121.3 (121.3) cost and 6 steps:", _W22.format("S")),
}
DOOR_LETTERS = list(DOOR)

_PM_B = "( BLIND1 PICK ( [ CARRY TORSO_DOWN ] C1T{}F ( [ SIDE TORSO_UP ] PLACE TUCK ) ) )"
PEPPER = {
    1: ("Plan with 126.0 (152.3) cost and 9 steps:", _PM_B.format(1)),
    2: ("Plan with 128.3 (154.6) cost and 9 steps:", _PM_B.format(2)),
    3: ("Plan with 133.5 (159.8) cost and 9 steps:", _PM_B.format(3)),
    4: ("Plan with 135.7 (161.9) cost and 9 steps:", _PM_B.format(4)),
}
SERVE_A = ("serve_pepper_mill4", "Plan with 84.0 (84.0) cost and 5 steps:", "( BLIND1 TUCK C1T4S SIDE PICK )")
SERVE_B = ("serve_pepper_mill4", "Plan with 91.9 (118.2) cost and 7 steps:",
           "( BLIND1 PICK ( [ CARRY TORSO_DOWN ] C1T4F ( [ SIDE TORSO_UP ] ) ) )")


def _listings() -> dict:
    out = {}
    n = 1
    for t in range(1, 5):
        order = ["B", "A", "C"] if t == 4 else ["A", "B", "C"]  # B.19 is plan B, B.20 plan A
        for letter in order:
            out[f"B.{n}"] = AT[t][letter]
            n += 1
        choices = ["A", "A", "B" if t == 4 else "A"]  # min steps, shortest sequential, shortest parallel
        for letter in choices:
            out[f"B.{n}"] = AT[t][letter]
            n += 1
    for letter in DOOR_LETTERS:  # B.25 .. B.51
        out[f"B.{n}"] = ("door",) + DOOR[letter]
        n += 1
    for letter in ("S", "A", "A"):  # B.52 min steps, B.53 shortest sequential (lost), B.54 shortest parallel
        out[f"B.{n}"] = ("door",) + DOOR[letter]
        n += 1
    for t in range(1, 5):  # B.55 .. B.62
        out[f"B.{n}"] = (f"pepper_mill{t}",) + AT[t]["A"][1:]
        out[f"B.{n + 1}"] = (f"pepper_mill{t}",) + PEPPER[t]
        n += 2
    assert n == 63
    out["6.1"] = AT[1]["A"]
    out["6.2"] = AT[4]["B"]
    out["6.3"] = ("door",) + DOOR["A"]
    out["6.4"] = ("door",) + DOOR["S"]
    out["7.1"] = SERVE_A
    out["7.2"] = SERVE_B
    return out


LISTINGS = _listings()

# Which metric's choice a listing shows (the "Plan with minimum amount of steps / shortest sequential /
# shortest parallel duration" listings), under the thesis's rule for unknown actions (none of these
# problems has one; the pepper mill's choices are tested below under both rules).
CHOICE_LISTINGS = {
    "B.4": "steps", "B.5": "sequential", "B.6": "parallel",  # attend table 1
    "B.10": "steps", "B.11": "sequential", "B.12": "parallel",  # attend table 2
    "B.16": "steps", "B.17": "sequential", "B.18": "parallel",  # attend table 3
    "B.22": "steps", "B.23": "sequential", "B.24": "parallel",  # attend table 4
    "B.52": "steps", "B.53": "sequential", "B.54": "parallel",  # door
    "6.1": "parallel", "6.2": "parallel", "6.3": "parallel", "6.4": "steps",
}


# --------------------------------------------------------------------------- running the pipeline


@functools.cache
def run(problem: str, unknown: str = "zero", durations: str | None = None):
    return evaluate_problem(Sources(problem=problem, durations=durations), Settings(unknown=unknown))


def find(ev, steps):
    for p in ev.plans:
        if p.steps == steps:
            return p
    shown = "\n".join(" ".join(" ".join(s) for s in p.steps) for p in ev.plans)
    raise AssertionError(f"no plan with steps {steps}; the planner found:\n{shown}")


@pytest.mark.parametrize("name", list(LISTINGS))
def test_listing_reproduced_line_for_line(name):
    problem, header, shape = LISTINGS[name]
    expected = expand(header, shape)
    ev = run(problem)   # a listing is one plan's: the same under either policy for unknown actions
    plan = find(ev, steps_of(expected))
    assert [line.strip() for line in listing_lines(plan)] == expected


@pytest.mark.parametrize("name", list(CHOICE_LISTINGS))
def test_choice_listings_are_the_metrics_choices(name):
    problem, header, shape = LISTINGS[name]
    ev = run(problem)
    chosen = ev.chosen(CHOICE_LISTINGS[name])
    assert chosen is not None and chosen.steps == steps_of(expand(header, shape))


# --------------------------------------------------------------------------- thesis-results §4 numbers


def _rounded(p):
    return (p.n_steps, round(p.parallel, 1), round(p.sequential, 1))


@pytest.mark.parametrize("t", [1, 2, 3, 4])
def test_attend_table_plans_and_choices(t):
    ev = run(f"attend_table{t}")
    assert len(ev.plans) == 3
    expected = {letter: expand(h, s) for letter, (_, h, s) in AT[t].items()}
    plans = {letter: find(ev, steps_of(lines)) for letter, lines in expected.items()}
    header = {letter: lines[0] for letter, lines in expected.items()}
    for letter, p in plans.items():
        assert f"Plan with {_rounded(p)[1]:.1f} ({_rounded(p)[2]:.1f}) cost and {p.n_steps} steps:" == header[letter]
    a, b = plans["A"].index, plans["B"].index
    assert ev.choices["steps"] == a and ev.choices["sequential"] == a
    assert ev.choices["parallel"] == (b if t == 4 else a)  # table 4: M3 picks B


DOOR_TABLE = [  # thesis-results §4, sorted by parallel duration: (steps, parallel, sequential)
    (6, 63.8, 74.5), (6, 64.9, 75.7), (6, 66.0, 76.7), (6, 67.1, 77.9), (6, 71.4, 82.2), (6, 72.6, 83.3),
    (6, 73.6, 84.4), (6, 74.8, 85.6), (6, 82.2, 82.2), (6, 82.3, 93.0), (6, 83.3, 83.3), (6, 83.5, 94.2),
    (6, 84.4, 84.4), (6, 85.6, 85.6), (6, 92.7, 103.4), (6, 93.8, 104.6), (6, 98.9, 109.7), (6, 100.1, 110.9),
    (5, 102.2, 102.2), (6, 109.3, 120.1), (6, 109.7, 109.7), (6, 110.5, 121.3), (6, 110.9, 110.9),
    (6, 110.9, 110.9), (6, 120.1, 120.1), (6, 121.3, 121.3), (6, 121.3, 121.3),
]


def test_door_27_distinct_plans_with_the_thesis_durations():
    ev = run("door")
    assert len(ev.plans) == 27
    assert [_rounded(p) for p in ev.ranking()] == DOOR_TABLE
    assert ev.decompositions >= 27


def test_door_choices():
    ev = run("door")
    s = find(ev, steps_of(expand(*DOOR["S"])))
    a = find(ev, steps_of(expand(*DOOR["A"])))
    assert ev.choices["steps"] == s.index  # M1: the 5-step plan S, 102.2
    assert ev.choices["sequential"] == a.index and ev.choices["parallel"] == a.index  # M2 = M3 = A
    # what A saves against S, by hand: S = 10.9211875 + 10.7535128205 + 44.06175 + 10.1771052632 + 26.3236842105
    s_total = 10.9211875 + 10.7535128205 + 44.06175 + 10.1771052632 + 26.3236842105  # 102.2372398
    a_par = 10.9211875 + 19.0144878049 + 18.3392 + 9.4315 + 6.0564  # 63.7627753049
    assert ev.saving("parallel").parallel == pytest.approx(s_total - a_par)  # 38.47 s
    assert ev.saving("sequential").sequential == pytest.approx(s_total - a_par - 10.7535128205)


def test_door_parallel_equals_sequential_exactly_when_nothing_is_parallel():
    # thesis-results §3: category 2 plans (torso lowered between drives) have nothing parallel
    ev = run("door")
    for letter in "IKMNUWXYZ" + "S":
        p = find(ev, steps_of(expand(*DOOR[letter])))
        assert p.parallel == pytest.approx(p.sequential)
    for letter in ("AA",):
        p = find(ev, steps_of(expand(*DOOR[letter])))
        assert p.parallel == pytest.approx(p.sequential)


@pytest.mark.parametrize("t", [1, 2, 3, 4])
def test_pepper_mill_among_fully_known_plans(t):
    ev = run(f"pepper_mill{t}", "skip")
    a = find(ev, steps_of(expand(*AT[t]["A"][1:])))
    b = find(ev, steps_of(expand(*PEPPER[t])))
    assert a.known and b.known
    assert dict(ev.choices) == {"steps": a.index, "sequential": a.index, "parallel": a.index}


LEFT_ARM = "LEFTARM1"


def _left_arm(plan) -> bool:
    return any(LEFT_ARM in step[1:] for step in plan.steps)


@pytest.mark.parametrize("t", [1, 4])
def test_pepper_mill_unknown_actions_are_flagged_under_zero(t):
    # thesis-results §7: the plan sets hold left-arm variants, and the thesis prints no left-arm durations.
    # Under "unknown costs 0" exactly those plans are flagged, their left-arm actions (and only those)
    # unknown at 0 s.  The zeros do not undercut plan A here: every left-arm variant still drives blind
    # (11.6 s), lowers and raises the torso (19.0 + 21.7 s), one after the other (the blind drive holds
    # every resource, the torso moves the torso): at least 52.3 s, above A's 32.2 / 49.3 s (§4).
    ev = run(f"pepper_mill{t}", "zero")
    a = find(ev, steps_of(expand(*AT[t]["A"][1:])))
    assert sum(map(_left_arm, ev.plans)) == 2, [p.steps for p in ev.plans]
    for p in ev.plans:
        assert p.known is not _left_arm(p), p.steps
        unknown = [(x.duration, x.source) for x in p.actions if not x.known]
        assert len(unknown) == sum(LEFT_ARM in x.args for x in p.actions) and set(unknown) <= {(0.0, "unknown")}
    assert dict(ev.choices) == {"steps": a.index, "sequential": a.index, "parallel": a.index}


def test_serve_pepper_mill_under_zero_chooses_the_unknown_left_arm_twin():
    # thesis-results §7: "Under the rule 'an unknown action costs 0' such a plan looks cheapest (the
    # left-arm twin of A_s would cost 49.3 against 84.0)": M2 and M3 choose it, and it is flagged.
    ev = run("serve_pepper_mill4", "zero")
    twin = find(ev, tuple(tuple(a.replace("RIGHTARM1", LEFT_ARM) for a in s) for s in steps_of(expand(*SERVE_A[1:]))))
    assert not twin.known and round(twin.parallel, 1) == round(twin.sequential, 1) == 49.3
    assert ev.choices["sequential"] == ev.choices["parallel"] == twin.index


def test_serve_pepper_mill_among_fully_known_plans():
    ev = run("serve_pepper_mill4", "skip")
    a = find(ev, steps_of(expand(*SERVE_A[1:])))
    find(ev, steps_of(expand(*SERVE_B[1:])))
    assert dict(ev.choices) == {"steps": a.index, "sequential": a.index, "parallel": a.index}


# --------------------------------------------------------------------------- changed durations


@pytest.fixture(scope="module")
def fast_as_slow(tmp_path_factory):
    """A copy of thesis.csv where every FAST drive takes as long as the SLOW drive of the same path."""
    with open(paths.DEFAULT_DURATIONS, newline="") as f:
        rows = list(csv.DictReader(f))
    slow = {}
    for r in rows:
        words = r["arguments"].split()
        if r["operator"] == "!MOVE_BASE_PARAM" and words[1] == "SLOW":
            slow[(words[0], words[2])] = r["mean"]
    changed = 0
    for r in rows:
        words = r["arguments"].split()
        if r["operator"] == "!MOVE_BASE_PARAM" and words[1] == "FAST":
            r["mean"] = slow[(words[0], words[2])]
            changed += 1
    assert changed == 10
    path = tmp_path_factory.mktemp("durations") / "fast_as_slow.csv"
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["operator", "arguments", "mean", "std", "n"], lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    return str(path)


def test_fast_as_slow_attend_table4_m3_switches_to_a(fast_as_slow):
    ev = run("attend_table4", "zero", fast_as_slow)
    a = find(ev, steps_of(expand(*AT[4]["A"][1:])))
    b = find(ev, steps_of(expand(*AT[4]["B"][1:])))
    # by hand: B = 11.6365 + 19.0144878049 + 26.9018636364 = 57.5528514413 > A = 49.2918764569
    assert b.parallel == pytest.approx(57.5528514413)
    assert a.parallel == pytest.approx(49.2918764569)
    assert dict(ev.choices) == {"steps": a.index, "sequential": a.index, "parallel": a.index}


def test_fast_as_slow_door(fast_as_slow):
    ev = run("door", "zero", fast_as_slow)
    s = find(ev, steps_of(expand(*DOOR["S"])))
    # Every narrow-door plan of category 1.1 now costs what H did (all SLOW):
    # 10.9211875 + 19.0144878049 + 26.0026 + 10.6 + 8.2623 = 74.8005753049 parallel, + 10.7535128205 sequential;
    # category 2.1 (torso at the door, nothing parallel) costs the same 85.5540881254 sequentially.
    narrow_par = 10.9211875 + 19.0144878049 + 26.0026 + 10.6 + 8.2623
    narrow_seq = narrow_par + 10.7535128205
    cat11 = [find(ev, steps_of(expand(*DOOR[x]))) for x in "ABCDEFGH"]
    cat21 = [find(ev, steps_of(expand(*DOOR[x]))) for x in "IKMN"]
    for p in cat11:
        assert p.parallel == pytest.approx(narrow_par) and p.sequential == pytest.approx(narrow_seq)
    assert ev.choices["steps"] == s.index
    # M3: the earliest (planner order) of the eight tied category-1.1 plans
    assert ev.choices["parallel"] == min(p.index for p in cat11)
    assert ev.chosen("parallel").parallel == pytest.approx(narrow_par)
    # M2: categories 1.1 and 2.1 tie at narrow_seq; the earliest of them in planner order
    assert ev.chosen("sequential").sequential == pytest.approx(narrow_seq)
    assert ev.choices["sequential"] == min(p.index for p in cat11 + cat21)
    # what the choices save against S: 102.2372398 - 74.8005753049 = 27.4366644951 in parallel
    assert ev.saving("parallel").parallel == pytest.approx(s.sequential - narrow_par)
    assert math.isclose(s.sequential, 102.2372397942, abs_tol=1e-9)


# --------------------------------------------------------------------------- the commands, end to end


def test_make_demo_command_chooses_listing_6_3():
    from click.testing import CliRunner

    from plev_cli.cli import main

    r = CliRunner().invoke(main, ["evaluate", "--problem", "door", "--metric", "parallel"])
    assert r.exit_code == 0, r.output
    # the CLI names the plan in the header ("Plan #8 with …"); the thesis's listing has no number
    lines = [re.sub(r"^Plan #\d+ with", "Plan with", line.strip()) for line in r.stdout.splitlines()]
    expected = expand(*DOOR["A"])  # Listing 6.3
    start = lines.index(expected[0])
    assert lines[start:start + len(expected)] == expected


def test_plan_command_json_from_another_directory(tmp_path, monkeypatch):
    import json

    from click.testing import CliRunner

    from plev_cli.cli import main

    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(main, ["-v", "plan", "--format", "json"])
    assert r.exit_code == 0, r.output
    assert "using the shipped 'door' scenario" in r.stderr
    doc = json.loads(r.stdout)
    assert doc["problem"] == "door" and len(doc["plans"]) == 27
    ranked = sorted(doc["plans"], key=lambda p: p["rank"])
    assert [(p["n_steps"], round(p["parallel"], 1), round(p["sequential"], 1)) for p in ranked] == DOOR_TABLE
    by_number = {p["plan"]: p for p in doc["plans"]}
    best = by_number[doc["best"]["parallel"]]
    assert round(best["parallel"], 1) == 63.8 and best["n_steps"] == 6
    assert by_number[doc["best"]["steps"]]["n_steps"] == 5


def test_unknown_problem_is_one_line_and_exit_2():
    from click.testing import CliRunner

    from plev_cli.cli import main

    r = CliRunner().invoke(main, ["plan", "--problem", "no_such_problem"])
    assert r.exit_code == 2
    assert r.stdout == ""
    assert len(r.stderr.strip().splitlines()) == 1
    assert r.stderr.startswith("plev: error: --problem: no such problem or file no_such_problem")


def test_bad_resource_model_is_one_line_and_exit_2(tmp_path):
    from click.testing import CliRunner

    from plev_cli.cli import main

    bad = tmp_path / "res.json"
    bad.write_text('{"resources": ["base"], "default": "all",\n "operators": {"!MOVE_TORSO": {"uses": ["torsoo"]}}}')
    r = CliRunner().invoke(main, ["evaluate", "--problem", "door", "--resources", str(bad)])
    assert r.exit_code == 2 and r.stdout == ""
    # line 2, column 32: the "uses" key of !MOVE_TORSO
    assert r.stderr.strip() == f"{bad}:2:32: unknown resource 'torsoo'; the model declares base"
