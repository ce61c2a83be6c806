"""The evaluator (Algorithm 2) on hand-made plans of the attend-table-4 scenario with truthful hand-written
step effects (no domain or interpreter needed); durations are the thesis's (thesis-results.md §1).

The fixtures here are reused by tests/test_render.py."""

from __future__ import annotations

import json
from dataclasses import dataclass

import pytest

from plev_cli.evaluator.choice.choose import choose
from plev_cli.evaluator.choice.evaluation import Settings, distinct_plans, evaluate_plans
from plev_cli.evaluator.choice.metrics import METRICS, Deadline, Quantile, ThesisMetric
from plev_cli.evaluator.durations.sources import DurationTable, Estimate
from plev_cli.evaluator.parallel.parallelize import _Locator, load_resources, parse_resources
from plev_cli.evaluator.parallel.schedule import Par, Seq


@dataclass(frozen=True)
class Eff:
    reads: tuple = ()
    absent: tuple = ()
    adds: tuple = ()
    dels: tuple = ()


BLIND = ("!MOVE_BASE_BLIND", "PREMANIPULATIONAREAEASTCOUNTER1", "MANIPULATIONAREAEASTCOUNTER1")
TORSO = ("!MOVE_TORSO", "TORSODOWNPOSTURE")
TUCK = ("!TUCK_ARMS", "ARMTUCKEDPOSTURE", "ARMTUCKEDPOSTURE")
FAST4 = ("!MOVE_BASE_PARAM", "PREMANIPULATIONAREASOUTHTABLE4", "FAST", "PREMANIPULATIONAREAEASTCOUNTER1")
SLOW4 = ("!MOVE_BASE_PARAM", "PREMANIPULATIONAREASOUTHTABLE4", "SLOW", "PREMANIPULATIONAREAEASTCOUNTER1")
LEFT_SIDE = ("!MOVE_ARM_TO_SIDE", "LEFTARM1")  # no duration in the thesis

DURATIONS = {
    BLIND: 11.6365, TORSO: 19.0144878049, TUCK: 10.7535128205, FAST4: 17.5291590909, SLOW4: 26.9018636364,
}

AT_MAN = ("ROBOTAT", "TRIXI1", "MANIPULATIONAREAEASTCOUNTER1")
AT_PRE = ("ROBOTAT", "TRIXI1", "PREMANIPULATIONAREAEASTCOUNTER1")
AT_T4 = ("ROBOTAT", "TRIXI1", "PREMANIPULATIONAREASOUTHTABLE4")
TORSO_UP = ("HASTORSOPOSTURE", "TORSO1", "TORSOUPPOSTURE")
TORSO_DOWN = ("HASTORSOPOSTURE", "TORSO1", "TORSODOWNPOSTURE")
ARMS_UNTUCKED = ("HASARMPOSTURE", "ARMS1", "ARMUNTUCKEDPOSTURE")
ARMS_TUCKED = ("HASARMPOSTURE", "ARMS1", "ARMTUCKEDPOSTURE")

EFFECTS = {
    BLIND: Eff(reads=(AT_MAN,), dels=(AT_MAN,), adds=(AT_PRE,)),
    TORSO: Eff(reads=(TORSO_UP,), dels=(TORSO_UP,), adds=(TORSO_DOWN,)),
    TUCK: Eff(reads=(ARMS_UNTUCKED,), dels=(ARMS_UNTUCKED,), adds=(ARMS_TUCKED,)),
    FAST4: Eff(reads=(AT_PRE, TORSO_DOWN, ARMS_TUCKED), absent=(("ON", "?OBJ", "?AREA"),),
               dels=(AT_PRE,), adds=(AT_T4,)),
    SLOW4: Eff(reads=(AT_PRE, ARMS_TUCKED), dels=(AT_PRE,), adds=(AT_T4,)),
    LEFT_SIDE: Eff(reads=(ARMS_TUCKED,), dels=(ARMS_TUCKED,), adds=(("HASARMPOSTURE", "LEFTARM1", "SIDE"),)),
}

PLAN_A = (BLIND, TUCK, SLOW4)  # B.20
PLAN_B = (BLIND, TORSO, TUCK, FAST4)  # B.19
PLAN_C = (BLIND, TORSO, TUCK, SLOW4)  # B.21


def table(overrides: dict | None = None) -> DurationTable:
    entries = {(s[0], s[1:]): Estimate(m, None, 0, "csv") for s, m in {**DURATIONS, **(overrides or {})}.items()}
    return DurationTable(entries)


def effects_of(steps):
    return [EFFECTS[tuple(s)] for s in steps]


def evaluate(raw_plans, settings: Settings = Settings(), durations: DurationTable | None = None):
    plans = distinct_plans(raw_plans)
    return evaluate_plans("attend_table4", "race_restaurant", plans, effects_of,
                          durations if durations is not None else table(), load_resources(), settings,
                          decompositions=len(raw_plans))


# By hand from thesis-results §1:
A_SEQ = 11.6365 + 10.7535128205 + 26.9018636364  # 49.2918764569, nothing parallel
B_PAR = 11.6365 + 19.0144878049 + 17.5291590909  # 48.1801468958, [TORSO TUCK] takes the torso
B_SEQ = 11.6365 + 19.0144878049 + 10.7535128205 + 17.5291590909  # 58.9336597163
C_PAR = 11.6365 + 19.0144878049 + 26.9018636364  # 57.5528514413
C_SEQ = B_SEQ - 17.5291590909 + 26.9018636364  # 68.3063642618


def test_distinct_plans_keep_first_occurrence_and_count_decompositions():
    raw = [PLAN_A, PLAN_B, PLAN_A, PLAN_C, PLAN_B, PLAN_B]
    d = distinct_plans(raw)
    assert [p.steps for p in d] == [PLAN_A, PLAN_B, PLAN_C]
    assert [p.count for p in d] == [2, 3, 1]


def test_internal_operators_do_not_make_plans_distinct():
    raw = [PLAN_A, (BLIND, ("!!INC_CNT", "1"), TUCK, SLOW4)]
    d = distinct_plans(raw)
    assert len(d) == 1 and d[0].count == 2


def test_attend_table_4_metrics_and_choices():
    ev = evaluate([PLAN_A, PLAN_B, PLAN_C])
    a, b, c = ev.plans
    assert (a.n_steps, b.n_steps, c.n_steps) == (3, 4, 4)
    assert a.sequential == pytest.approx(A_SEQ) and a.parallel == pytest.approx(A_SEQ)
    assert b.parallel == pytest.approx(B_PAR) and b.sequential == pytest.approx(B_SEQ)
    assert c.parallel == pytest.approx(C_PAR) and c.sequential == pytest.approx(C_SEQ)
    # thesis-results §4, table 4: 49.3 (49.3), 48.2 (58.9), 57.6 (68.3)
    assert [(round(p.parallel, 1), round(p.sequential, 1)) for p in ev.plans] == [
        (49.3, 49.3), (48.2, 58.9), (57.6, 68.3)]
    assert b.schedule == Seq((0, Seq((Par((1, 2)), 3))))
    assert dict(ev.choices) == {"steps": 0, "sequential": 0, "parallel": 1}  # M1 A, M2 A, M3 B
    assert ev.saving("parallel").parallel == pytest.approx(A_SEQ - B_PAR)  # 1.1117295611
    assert ev.saving("parallel").sequential == pytest.approx(A_SEQ - B_SEQ)  # negative: B is longer in sequence
    assert ev.saving("steps").parallel == 0.0
    assert [p.index for p in ev.ranking()] == [1, 0, 2]
    assert ev.decompositions == 3


def test_fast_as_slow_changes_the_parallel_choice_as_arithmetic_predicts():
    # Every FAST drive as slow as SLOW: B's parallel becomes 11.6365 + 19.0144878049 + 26.9018636364 = 57.55
    # > A's 49.29, so M3 picks A; B and C now tie on every metric and B (earlier) ranks first of the two.
    ev = evaluate([PLAN_A, PLAN_B, PLAN_C], durations=table({FAST4: 26.9018636364}))
    assert ev.plans[1].parallel == pytest.approx(C_PAR)
    assert dict(ev.choices) == {"steps": 0, "sequential": 0, "parallel": 0}


def test_ties_go_to_the_earlier_plan_in_planner_order():
    # C listed before B, and both made equally long: M3 must pick C (index 0).
    ev = evaluate([PLAN_C, PLAN_B], durations=table({FAST4: 26.9018636364}))
    assert ev.choices["parallel"] == 0 and ev.choices["sequential"] == 0 and ev.choices["steps"] == 0


def test_durations_within_the_tie_tolerance_are_ties():
    # C's drive 1e-9 s longer than B's: far below TIE (1e-9 relative of ~57 s), so a tie and C (earlier) wins.
    ev = evaluate([PLAN_C, PLAN_B], durations=table({FAST4: 26.9018636364 - 1e-9}))
    assert ev.choices["parallel"] == 0 and ev.choices["sequential"] == 0
    # 1e-6 s is no tie: B wins
    ev = evaluate([PLAN_C, PLAN_B], durations=table({FAST4: 26.9018636364 - 1e-6}))
    assert ev.choices["parallel"] == 1


UNKNOWN_PLAN = (BLIND, TUCK, LEFT_SIDE, SLOW4)  # LEFT_SIDE has no duration


def test_unknown_zero_costs_0_and_flags_the_plan():
    ev = evaluate([PLAN_B, UNKNOWN_PLAN, PLAN_A], Settings(unknown="zero"))
    u = ev.plans[1]
    assert not u.known and u.unknown_actions == (2,)
    assert u.actions[2].duration == 0.0 and u.actions[2].source == "unknown"
    assert u.sequential == pytest.approx(A_SEQ)  # the unknown action adds 0
    # M1 is plan A (3 steps); M2: A and U tie at A_SEQ, U is earlier → U (the unknown plan gets explored)
    assert dict(ev.choices) == {"steps": 2, "sequential": 1, "parallel": 0}


def test_unknown_skip_compares_only_fully_known_plans():
    ev = evaluate([PLAN_B, UNKNOWN_PLAN, PLAN_A], Settings(unknown="skip"))
    assert dict(ev.choices) == {"steps": 2, "sequential": 2, "parallel": 0}
    assert not ev.eligible(ev.plans[1]) and ev.eligible(ev.plans[0])


def test_skip_with_no_known_plan_chooses_none():
    ev = evaluate([UNKNOWN_PLAN], Settings(unknown="skip"))
    assert dict(ev.choices) == {"steps": None, "sequential": None, "parallel": None}
    assert ev.saving("parallel") is None


def test_earliest_schedule_mode_is_a_visible_choice():
    ev = evaluate([PLAN_A, PLAN_B], Settings(schedule="earliest"))
    # for these plans the earliest-start schedule equals the nested one
    assert ev.plans[1].parallel_in("earliest") == pytest.approx(B_PAR)
    assert ev.choices["parallel"] == 1


def test_deviations_are_computed_both_ways():
    t = table()
    with_std = {k: type(v)(v.mean, 1.0, 10, "csv") for k, v in t.entries.items()}
    ev = evaluate([PLAN_B], durations=DurationTable(with_std))
    dv = ev.plans[0].deviations
    # ( BLIND ( [TORSO TUCK] FAST ) ) with every std 1: Algorithm 3: 1 + max(1, 1) + 1 = 3;
    # sound: sqrt(1 + 1 + 1) (the block takes TORSO, the longer mean); sequential: 4 and sqrt(4)
    assert dv.parallel_alg3 == 3.0 and dv.parallel_sound == pytest.approx(3 ** 0.5)
    assert dv.sequential_alg3 == 4.0 and dv.sequential_sound == 2.0
    assert dv.earliest_sound == pytest.approx(3 ** 0.5)


def test_settings_reject_unknown_values():
    with pytest.raises(ValueError):
        Settings(unknown="guess")
    with pytest.raises(ValueError):
        Settings(schedule="random")
    with pytest.raises(ValueError):
        Settings(prune=("fastest",))


def test_settings_words_are_typed_and_a_callers_text_becomes_the_metric():
    # the metric names a caller writes are the ThesisMetric (str enum) members, so every prune holds members
    s = Settings(prune=("parallel", ThesisMetric.STEPS))
    assert s.prune == (ThesisMetric.PARALLEL, ThesisMetric.STEPS)
    assert all(type(m) is ThesisMetric for m in s.prune)
    assert [m.alias for m in s.prune] == ["M3", "M1"]
    assert s.computed(ThesisMetric.PARALLEL) and not s.computed(ThesisMetric.SEQUENTIAL)
    assert Settings().unknown == "zero" and Settings().schedule == "nested"


def test_one_choice_for_every_metric():
    ev = evaluate([PLAN_A, PLAN_B, PLAN_C])
    # M1–M3 are read from the evaluation: A, A, B (table 4)
    assert [choose(ev, m).index for m in METRICS] == [0, 0, 1]
    assert choose(ev, ThesisMetric.PARALLEL).scores is None
    # thesis.csv has no stds, so every duration is exact and the median is the parallel duration: M3's plan;
    # a deadline of 49 s (between B's 48.2 and A's 49.3) only B meets, with probability 1
    median = choose(ev, Quantile(0.5))
    assert median.index == 1 and median.scores.score_of(1).value == pytest.approx(B_PAR)
    deadline = choose(ev, Deadline(49.0))
    assert deadline.index == 1 and [s.value for _, s in deadline.scores.scores] == [0.0, 1.0, 0.0]
    # what a stochastic choice saves against M1's plan is the same arithmetic as M3's saving
    assert ev.saving_of(ev.plans[median.index]) == ev.saving(ThesisMetric.PARALLEL)
    assert ev.saving_of(None) is None



def test_internal_operators_are_dropped_but_orderings_through_them_kept():
    # blind, !!note (reads what blind added, adds a marker), torso (reads the marker): torso must still
    # follow blind although the only link ran through the internal operator.  The shipped model would
    # order them anyway (a base motion holds every resource), so here the base motion holds only "base".
    data = {"resources": ["base", "torso", "left_arm", "right_arm", "tray"], "default": "all", "internal": [],
            "operators": {"!MOVE_BASE_BLIND": {"uses": ["base"]}, "!MOVE_TORSO": {"uses": ["torso"]},
                          "!TUCK_ARMS": {"uses": ["left_arm", "right_arm"]}}}
    model = parse_resources(data, _Locator("m.json", json.dumps(data)))
    note = ("!!NOTE", "X")
    effects = {BLIND: EFFECTS[BLIND], note: Eff(reads=(AT_PRE,), adds=(("MARK",),)),
               TORSO: Eff(reads=(TORSO_UP, ("MARK",)), dels=(TORSO_UP,), adds=(TORSO_DOWN,)), TUCK: Eff()}
    plans = distinct_plans([(BLIND, note, TORSO, TUCK)])
    ev = evaluate_plans("p", "d", plans, lambda s: [effects[tuple(t)] for t in s], table(), model)
    p = ev.plans[0]
    assert p.steps == (BLIND, TORSO, TUCK)
    assert p.graph.edges == {(0, 1)}  # blind → torso (through !!NOTE); tuck is free
    # ( ( [BLIND TUCK] TORSO ) ): max(11.6365, 10.7535128205) + 19.0144878049 = 30.6509878049
    assert p.parallel == pytest.approx(30.6509878049)


# --------------------------------------------------------------------------- the one pipeline (evaluate_problem)


def _door_choices(ev):
    return {m: ev.chosen(m).steps for m in ("steps", "sequential", "parallel")}


def test_evaluate_problem_with_a_prepared_table_and_with_plans_found_earlier():
    from plev_cli import paths
    from plev_cli.evaluator.durations.sources import load_csv
    from plev_cli.evaluator.pipeline import Sources, evaluate_problem, plan_problem
    fresh = evaluate_problem(Sources(problem="door"))
    prepared = evaluate_problem(Sources(problem="door"), table=load_csv(paths.DEFAULT_DURATIONS))
    planned = plan_problem(Sources(problem="door"))
    again = evaluate_problem(Sources(problem="door"), table=load_csv(paths.DEFAULT_DURATIONS), planned=planned)
    for ev in (prepared, again):
        assert [p.steps for p in ev.plans] == [p.steps for p in fresh.plans]
        assert [p.parallel for p in ev.plans] == [p.parallel for p in fresh.plans]
        assert _door_choices(ev) == _door_choices(fresh)
    assert again.decompositions == fresh.decompositions == 54 and len(planned.effects) == 27  # thesis §4
    # the same plans costed with other durations (every FAST drive as slow as SLOW) give what planning
    # afresh with those durations gives
    t = load_csv(paths.DEFAULT_DURATIONS)
    slow = {(op, args): est for (op, args), est in t.items()}
    for op, args in list(slow):
        if "FAST" in args:
            twin = tuple("SLOW" if a == "FAST" else a for a in args)
            slow[(op, args)] = t.get(op, twin)
    changed = evaluate_problem(Sources(problem="door"), table=DurationTable(slow), planned=planned)
    afresh = evaluate_problem(Sources(problem="door"), table=DurationTable(slow))
    assert [p.parallel for p in changed.plans] == [p.parallel for p in afresh.plans]
    assert _door_choices(changed) == _door_choices(afresh) != _door_choices(fresh)
    with pytest.raises(ValueError):
        evaluate_problem(Sources(problem="door"), Settings(prune=("parallel",)), planned=planned)


def test_a_plans_number_is_its_place_among_the_distinct_plans():
    # five planner plans, two of them repeats: the distinct plans are A, B, C, numbered 1, 2, 3 in first-seen order
    ev = evaluate([PLAN_A, PLAN_B, PLAN_A, PLAN_C, PLAN_B])
    assert [(p.index, p.number, p.steps) for p in ev.plans] == [(0, 1, PLAN_A), (1, 2, PLAN_B), (2, 3, PLAN_C)]
    assert ev.by_number(2).steps == PLAN_B and ev.by_number(4) is None
    assert [p.decompositions for p in ev.plans] == [2, 2, 1] and ev.decompositions == 5
