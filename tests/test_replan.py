"""Faults, monitoring and replanning (issue 21, docs/replanning.md): each fault kind with a scripted seed
gives the expected decision and a valid continuation; replans start from the observed state; a cancel
leaves the world consistent; campaigns are reproducible for a seed."""

from __future__ import annotations

import math

import pytest

from plev_cli.api.missions import write_report
from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.choice.evaluation import Settings
from plev_cli.evaluator.durations import sources as ds
from plev_cli.evaluator.monitor import Monitor, Prediction
from plev_cli.evaluator.pipeline import Sources, load_problem
from plev_cli.evaluator.protocol import Cancel, Done, Start, Started
from plev_cli.evaluator.replan import apply_observations, fly, remainders
from plev_sim.campaign import FaultRun, fault_campaign, fault_mission, summary
from plev_sim.executor import Simulator
from plev_sim.faults import FaultSpec, FaultySim, parse_spec
from plev_sim.scenario import initial_state
from plev_sim.world import load_world

WORLD = load_world()


@pytest.fixture(scope="module")
def sim():
    with Simulator(WORLD) as s:
        yield s


def _loaded(name):
    return load_problem(Sources(name))


def _executor(sim, name, spec, seed=0):
    loaded = _loaded(name)
    init = initial_state([tuple(f) for f in loaded.problem.state], WORLD, Loc(name))
    return loaded, FaultySim(sim, init, parse_spec(spec, "spec") if isinstance(spec, str) else spec, seed=seed)


# --------------------------------------------------------------------------- the spec


@pytest.mark.parametrize("text, what", [
    ('{"failures": [{"p": 1.5}]}', "probability"),
    ('{"slowdowns": [{"p": 0.5, "factor": 0.5}]}', "factor"),
    ('{"events": [{"at": 3}]}', "exactly one of"),
    ('{"faults": []}', "unknown key"),
    ('[1]', "JSON object"),
])
def test_a_bad_spec_is_a_one_line_error(text, what):
    with pytest.raises(DataError) as e:
        parse_spec(text, "spec.json")
    assert what in e.value.message and "\n" not in e.value.message


def test_draws_are_reproducible_and_follow_p():
    spec = parse_spec('{"failures": [{"operator": "!MOVE_TORSO", "p": 0.5}]}', "s")
    draws = [spec.draw(7, 0, k, "!MOVE_TORSO").fail_at for k in range(400)]
    assert draws == [spec.draw(7, 0, k, "!MOVE_TORSO").fail_at for k in range(400)]
    assert 150 < sum(d is not None for d in draws) < 250  # 400 draws at p = 0.5: 200 ± 5σ (σ = 10)
    assert all(spec.draw(7, 0, k, "!TUCK_ARMS").fail_at is None for k in range(50))  # another operator


# --------------------------------------------------------------------------- the monitor


def test_monitor_waits_past_3_sigma_and_cancels_past_8():
    m = Monitor([Prediction("!MOVE_TORSO TORSODOWNPOSTURE", 10.0, 1.0)])  # σ = max(1, 10 %, 0.25) = 1
    assert m.watch(12.9, None, {0: 0.0}) == [] and not m.decisions
    assert m.watch(13.1, None, {0: 0.0}) == []  # 10 + 3·1 passed: wait
    assert [d.choice for d in m.decisions] == ["wait"]
    assert m.watch(18.1, None, {0: 0.0}) == [Cancel(0)]  # 10 + 8·1 passed: cancel
    assert [d.choice for d in m.decisions] == ["wait", "cancel"]
    fresh = Monitor([Prediction("!MOVE_TORSO TORSODOWNPOSTURE", 10.0, 1.0)])
    assert fresh.next_wake(0.0, {0: 0.0}) == pytest.approx(13.0)  # woken when the first threshold is crossed
    unknown = Monitor([Prediction("!X", 0.0, None, known=False)])
    assert unknown.watch(1e6, None, {0: 0.0}) == [] and unknown.next_wake(0.0, {0: 0.0}) is None


# --------------------------------------------------------------------------- the simulator's faults and cancel


def test_cancel_leaves_the_world_consistent(sim):
    _, ex = _executor(sim, "door", "{}")
    ex.send(Start(0, "!MOVE_TORSO", ("TORSODOWNPOSTURE",), 0.0))
    assert isinstance(ex.receive(), Started)
    assert ex.receive(until=3.0) is None  # still running at 3 s (the torso takes about 19 s)
    ex.send(Cancel(0))
    done = ex.receive()
    assert isinstance(done, Done) and done.outcome == "cancelled" and not ex.running
    torso = ex.ctx.scene.positions()["torso"]
    postures = WORLD.robot.torso.postures
    seen = dict((f[0], f[1]) for f in done.facts if len(f) == 2)["TORSO"]
    named = [n for n, v in postures.items() if abs(v - torso) <= 0.05]
    assert seen == (named[0] if named else "UNKNOWN") == ex.ctx.state.torso
    later = ex.ctx.scene.positions()["torso"]
    for _ in range(50):  # the motor holds where it stopped
        ex.ctx.scene.step()
    assert abs(ex.ctx.scene.positions()["torso"] - later) < 0.01


def test_a_slowdown_stretches_the_action(sim):
    times = []
    for spec in ("{}", '{"slowdowns": [{"operator": "!MOVE_TORSO", "p": 1, "factor": 2}]}'):
        _, ex = _executor(sim, "door", spec)
        ex.send(Start(0, "!MOVE_TORSO", ("TORSODOWNPOSTURE",), 0.0))
        while not isinstance(done := ex.receive(), Done):
            pass
        assert done.outcome == "succeeded"
        times.append(done.duration)
    assert 1.9 < times[1] / times[0] < 2.1  # every sample held twice (the settling at the end is not)


# --------------------------------------------------------------------------- replanning


def test_a_closed_door_replans_through_the_other_door(sim):
    loaded, ex = _executor(sim, "door", '{"events": [{"at": 5, "close": "DOOR1"}]}')
    m = fly(loaded, ds.load_table(), ex)
    assert m.succeeded and m.replans == 1
    assert [(d.cause, d.choice) for d in m.decisions] == [("failed", "replan")]
    first, second = m.segments
    assert any("NEARAREADOORNARROWRESTAURANT" in s for s in first.plan.steps)  # through DOOR1 (Listing 6.3)
    assert all("NARROW" not in " ".join(s[1:2]) for s in second.plan.steps)  # never to a DOOR1 area again
    assert ("INSTANCE", "DOOR", "DOOR1") not in second.state and ("INSTANCE", "DOOR", "DOOR2") in second.state
    failed = next(x for x in ex_done(m) if x.outcome == "failed")
    # the state planned from is where the simulator's world has the robot when the drive failed
    robot = [f for f in second.state if f[:2] == ("HASAREA", "ROBOTAT1")]
    assert robot == [("HASAREA", "ROBOTAT1", failed.action.split()[-1])]
    assert ex.ctx.state.area == "PREMANIPULATIONAREASOUTHTABLE4" and not ex.running


def test_a_later_replan_may_undo_an_earlier_replans_commitment(sim):
    """The torso fails first (replanned at the finest remainder, which names DOOR1), then DOOR1 closes:
    the second replan reaches back to the mission's drive_robot_through_door, above the first replan."""
    spec = parse_spec('{"failures": [{"operator": "!MOVE_TORSO", "p": 0.5, "at": [0, 0.05]}], '
                      '"events": [{"at": 20, "close": "DOOR1"}]}', "s")
    # attempts: 1 the blind drive, 2 the torso (fails), 3 the tuck; 4 the torso again (must not fail)
    seed = next(s for s in range(200) if spec.draw(s, 0, 2, "!MOVE_TORSO").fail_at is not None
                and spec.draw(s, 0, 4, "!MOVE_TORSO").fail_at is None)
    loaded, ex = _executor(sim, "door", spec, seed)
    m = fly(loaded, ds.load_table(), ex)
    assert m.succeeded and m.replans == 2
    assert any(t[0] == "TRAVERSE_DOOR" and t[2] == "DOOR1" for t in m.segments[1].tasks)
    assert m.segments[2].tasks == (("DRIVE_ROBOT_THROUGH_DOOR", "PREMANIPULATIONAREASOUTHTABLE4"),)
    assert any("NEARAREADOORWIDERESTAURANT" in s for s in m.segments[2].plan.steps)


def test_an_action_cancelled_as_it_arrived_counts_as_done(sim):
    """Campaign run door/seed 26 of the campaign spec below (docs/faults.json before drives also failed midway):
    the last drive is stalled (12x) and cancelled when the base is already within 0.1 m of table 4; its
    effects hold in the observed state, so nothing is left."""
    spec = parse_spec('{"failures": [{"operator": "*", "p": 0.06, "at": [0.0, 0.1]}, '
                      '{"operator": "!PICK_FROM_TRAY", "p": 0.25, "drop": "tray"}, '
                      '{"operator": "!PLACE_ON_TRAY", "p": 0.25, "drop": "tray"}], '
                      '"slowdowns": [{"operator": "*", "p": 0.15, "factor": 1.6}, '
                      '{"operator": "*", "p": 0.02, "factor": 12}], '
                      '"events": [{"at": 20.0, "close": "DOOR1"}]}', "spec")
    loaded, ex = _executor(sim, "door", spec, 26)
    m = fly(loaded, ds.load_table(), ex)
    assert m.executed[-1].outcome == "cancelled" and ex.ctx.state.area == "PREMANIPULATIONAREASOUTHTABLE4"
    assert m.succeeded and m.segments[-1].plan.steps == ()


def ex_done(m):
    return m.executed


def _seed_failing(spec: FaultSpec, attempt: int, operator: str) -> int:
    """The first seed whose draw fails ``attempt`` and not ``attempt + 1`` (the retry)."""
    return next(s for s in range(200) if spec.draw(s, 0, attempt, operator).fail_at is not None
                and spec.draw(s, 0, attempt + 1, operator).fail_at is None)


def test_a_dropped_pick_is_retried_from_the_observed_state(sim):
    spec = parse_spec('{"failures": [{"operator": "!PICK_FROM_TRAY", "p": 0.5, "drop": "tray"}]}', "s")
    seed = _seed_failing(spec, 5, "!PICK_FROM_TRAY")  # the chosen plan's pick is its 5th action
    loaded, ex = _executor(sim, "serve_pepper_mill4", spec, seed)
    m = fly(loaded, ds.load_table(), ex)
    assert m.segments[0].plan.steps[4][0] == "!PICK_FROM_TRAY"
    assert m.succeeded and m.replans == 1 and m.decisions[0].cause == "failed"
    assert m.segments[1].plan.steps == (("!PICK_FROM_TRAY", "PEPPERMILL", "LEFTARM1"),)
    assert ex.ctx.state.holding == {"l": "PEPPERMILL"} and not ex.ctx.state.tray


class _Seeing(FaultySim):
    """The faulty simulator, keeping what it reported after each attempt that did not succeed."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.seen = []

    def observed(self, b, outcome):
        facts = super().observed(b, outcome)
        if outcome != "succeeded":
            self.seen.append((b.index, outcome, facts, dict(self.ctx.scene.positions())))
        return facts


def test_a_drive_that_fails_midway_is_replanned_from_the_place_it_left(sim):
    """The door plan's first navigated drive (attempt 4: after the blind drive, torso and tuck) stops halfway
    (at 0.4-0.6 of its motion; seed 56 draws that and no failure of attempts 5-11): the base is between
    places, the executor reports ROBOT-AT NONE and the area it left, the replan plans from there and the
    mission succeeds, the robot arriving at table 4."""
    spec = parse_spec('{"failures": [{"operator": "!MOVE_BASE_PARAM", "p": 0.3, "at": [0.4, 0.6]}]}', "s")
    assert spec.draw(56, 0, 4, "!MOVE_BASE_PARAM").fail_at is not None
    assert all(spec.draw(56, 0, a, "!MOVE_BASE_PARAM").fail_at is None for a in range(5, 12))
    loaded = _loaded("door")
    ex = _Seeing(sim, initial_state([tuple(f) for f in loaded.problem.state], WORLD, Loc("door")), spec, seed=56)
    m = fly(loaded, ds.load_table(), ex)
    (step, outcome, facts, q), = ex.seen
    failed = m.segments[0].plan.steps[step]
    assert failed[0] == "!MOVE_BASE_PARAM" and outcome == "failed"
    origin, goal = (WORLD.areas[a].pose for a in (failed[-1], failed[1]))
    gone = math.hypot(q["base_x"] - origin.x, q["base_y"] - origin.y)
    assert gone > 0.1 and math.hypot(q["base_x"] - goal.x, q["base_y"] - goal.y) > 0.1  # between the two
    assert ("ROBOT-AT", "NONE") in facts and ("ROBOT-LEFT", failed[-1]) in facts
    assert [f for f in m.segments[1].state if f[:2] == ("HASAREA", "ROBOTAT1")] == \
        [("HASAREA", "ROBOTAT1", failed[-1])]
    assert m.succeeded and m.replans == 1 and [d.cause for d in m.decisions] == ["failed"]
    assert ex.ctx.state.area == "PREMANIPULATIONAREASOUTHTABLE4" and not ex.running
    assert len(m.executed) == ex.attempts


def test_the_place_left_is_the_robots_area_only_between_places():
    """ROBOT-LEFT names the robot's area only with ROBOT-AT NONE; without it (an executor that does not know
    where the base was last) the robot has no area, and no drive of the domain starts from nowhere."""
    facts = [("INSTANCE", "ROBOTAT", "R"), ("HASAREA", "R", "A")]
    assert apply_observations(facts, [("ROBOT-AT", "NONE")], facts) == [("INSTANCE", "ROBOTAT", "R")]
    assert apply_observations(facts, [("ROBOT-AT", "NONE"), ("ROBOT-LEFT", "A")], facts) == facts
    assert apply_observations(facts, [("ROBOT-AT", "B"), ("ROBOT-LEFT", "A")], facts)[-1] == ("HASAREA", "R", "B")


def test_an_arm_stopped_midway_leaves_no_plan_and_ends_cleanly(sim, tmp_path):
    """A tuck stopped halfway leaves the arms in no posture the domain names (ARM ... UNKNOWN): no plan exists
    from there; the mission ends with nothing running, every Start answered by one Done, the log's last line
    and the page saying why."""
    spec = parse_spec('{"failures": [{"operator": "!TUCK_ARMS", "p": 1, "at": [0.5, 0.5]}]}', "s")
    loaded = _loaded("door")
    ex = _Seeing(sim, initial_state([tuple(f) for f in loaded.problem.state], WORLD, Loc("door")), spec)
    m = fly(loaded, ds.load_table(), ex)
    assert not m.succeeded and m.reason.startswith("no plan from the observed state")
    assert not ex.running and len(m.executed) == ex.attempts
    assert [x.outcome for x in m.executed if x.action.startswith("!TUCK_ARMS")] == ["failed"]
    assert m.log[-1][1] == f"mission failed: {m.reason}"
    (_, _, facts, _), = ex.seen
    assert ("ARM", "LEFTARM1", "UNKNOWN") in facts or ("ARM", "RIGHTARM1", "UNKNOWN") in facts
    run = FaultRun("door", 0, m, None, tuple(ex.faults), True)
    page = write_report(tmp_path, run, "parallel").read_text()
    assert "no plan from the observed state" in page


def test_a_lost_object_leaves_no_plan_and_nothing_running(sim):
    spec = parse_spec('{"failures": [{"operator": "!PICK_FROM_TRAY", "p": 1, "drop": "floor"}]}', "s")
    loaded, ex = _executor(sim, "serve_pepper_mill4", spec)
    m = fly(loaded, ds.load_table(), ex)
    assert not m.succeeded and m.reason.startswith("no plan from the observed state")
    assert not ex.running and len(m.executed) == ex.attempts  # every Start answered by one Done


def test_observations_map_to_domain_facts():
    facts = [("INSTANCE", "ROBOTAT", "R"), ("HASAREA", "R", "A"), ("HASTORSOPOSTURE", "TORSO1", "TORSOUPPOSTURE"),
             ("HASARMPOSTURE", "LEFTARM1", "ARMTOSIDEPOSTURE"), ("INSTANCE", "DOOR", "D"), ("HASDOORPROPERTY", "D", "WIDE")]
    got = apply_observations(facts, [("ROBOT-AT", "B"), ("TORSO", "UNKNOWN"), ("ARM", "LEFTARM1", "SIDE"),
                                     ("DOOR", "D", "CLOSED")], facts)
    assert set(got) == {("INSTANCE", "ROBOTAT", "R"), ("HASAREA", "R", "B"), ("HASARMPOSTURE", "LEFTARM1",
                                                                             "ARMTOSIDEPOSTURE")}
    assert set(apply_observations(got, [("DOOR", "D", "OPEN")], facts)) >= {("INSTANCE", "DOOR", "D")}


def test_remainders_open_partly_done_tasks_finest_first():
    tree = [{"task": ["T"], "children": [{"task": ["A"], "children": [{"task": ["!a"], "step": 0}]},
                                         {"task": ["B"], "children": [{"task": ["!b"], "step": 1},
                                                                      {"task": ["!c"], "step": 2}]}]},
            {"task": ["U"], "children": [{"task": ["!d"], "step": 3}]}]
    assert remainders(tree, {0, 1}) == [[("!C",), ("U",)], [("B",), ("U",)], [("T",), ("U",)]]
    assert remainders(tree, set()) == [[("T",), ("U",)]]


def test_a_campaign_is_reproducible_for_a_seed():
    spec = parse_spec('{"failures": [{"operator": "*", "p": 0.1, "at": [0, 0.1]}], '
                      '"events": [{"at": 20, "close": "DOOR1"}]}', "s")
    loaded = [_loaded("door")]

    def once():
        runs = fault_campaign(loaded, ds.load_table(), spec, 2, 3, WORLD, Settings(), "parallel")
        return [(r.mission.succeeded, r.mission.replans, r.mission.end, r.faults, r.baseline) for r in runs], runs
    a, runs = once()
    b, _ = once()
    assert a == b
    figures = summary(runs)
    assert figures["runs"] == 2 and figures["clean"] == 2


def test_fault_mission_without_faults_is_the_plain_run(sim):
    loaded = _loaded("attend_table1")
    m, ex = fault_mission(sim, loaded, ds.load_table(), FaultSpec(), 0, Settings(), "parallel")
    assert m.succeeded and m.replans == 0 and not m.decisions and not ex.faults


# --------------------------------------------------------------------------- plev campaign


def test_plev_campaign_prints_json_with_every_attempt(tmp_path):
    from click.testing import CliRunner

    from plev_cli.cli import main
    out = tmp_path / "c.json"
    result = CliRunner().invoke(main, ["campaign", "--problem", "door", "--faults",
                                       '{"events": [{"at": 5, "close": "DOOR1"}]}', "--runs", "1",
                                       "--format", "json", "--out", str(out)])
    assert result.exit_code == 0, result.output
    import json
    doc = json.loads(out.read_text())
    assert doc["figures"]["success_rate"] == 1.0 and doc["figures"]["replans"] == 1
    run = doc["runs"][0]
    assert [a["outcome"] for a in run["attempts"]].count("failed") == 1  # the drive DOOR1 stopped
    assert run["decisions"][0]["choice"] == "replan" and run["clean"]
    assert json.loads(result.stdout) == doc  # --out holds what --format json prints
    assert result.stderr.splitlines() == [f"plev: wrote {out} (the campaign, 1 run, as JSON)"]


def test_plev_campaign_creates_the_store_it_writes_into_and_says_so(tmp_path):
    """Issue 19's conventions: a --store that does not exist yet starts empty, as execute's and learn's do
    (campaign writes into it), and every file written gets its one 'plev: wrote' line."""
    from click.testing import CliRunner

    from plev_cli.cli import main
    store, record = tmp_path / "new.sqlite", tmp_path / "rec"
    result = CliRunner().invoke(main, ["campaign", "--problem", "door", "--faults",
                                       '{"events": [{"at": 5, "close": "DOOR1"}]}', "--runs", "1",
                                       "--store", str(store), "--record", str(record)])
    assert result.exit_code == 0, result.output
    lines = result.stderr.splitlines()
    assert lines[0] == f"plev: wrote {record / 'report.html'} (the showcase run as a page)"
    assert lines[1].startswith(f"plev: wrote {store} (experience store, ") and lines[1].endswith(" measured rows)")
    assert store.is_file() and (record / "report.html").is_file()


def test_plev_campaign_reports_a_bad_spec_in_one_line(tmp_path):
    from click.testing import CliRunner

    from plev_cli.cli import main
    spec = tmp_path / "bad.json"
    spec.write_text('{"slowdowns": [{"p": 0.5, "factor": 0}]}')
    result = CliRunner().invoke(main, ["campaign", "--faults", str(spec), "--runs", "1"])
    assert result.exit_code == 2
    (line,) = result.output.strip().splitlines()
    assert line.startswith(str(spec)) and line.endswith(": slowdowns[0].factor: must be a number from 1 to 100")


def test_plev_campaign_records_every_measured_attempt_into_a_given_store(tmp_path):
    """Issue 21: no measured duration lost — with --store every attempt of the missions goes into it."""
    import json

    from click.testing import CliRunner

    from plev_cli.cli import main
    from plev_cli.evaluator.durations.sources import TxxStore
    store = tmp_path / "exp.sqlite"
    TxxStore(store).record([])  # an empty store (one named on the command line must exist)
    out = tmp_path / "c.json"
    result = CliRunner().invoke(main, ["campaign", "--problem", "door", "--faults",
                                       '{"events": [{"at": 5, "close": "DOOR1"}]}', "--runs", "1",
                                       "--store", str(store), "--out", str(out)])
    assert result.exit_code == 0, result.output
    attempts = json.loads(out.read_text())["runs"][0]["attempts"]
    assert f"wrote {store} (experience store, {len(attempts)} measured rows)" in result.output
    stats = {(s.operator, s.arguments): s for s in TxxStore(store).stats()}
    for a in attempts:
        op, *args = a["action"].split()
        s = stats[(op, tuple(args))]
        assert s.stored + sum(n for _, n in s.unsuccessful) >= 1
    assert sum(s.stored for s in stats.values()) == sum(a["outcome"] == "succeeded" for a in attempts)
    assert sum(n for s in stats.values() for _, n in s.unsuccessful) == \
        sum(a["outcome"] != "succeeded" for a in attempts)  # the drive DOOR1 stopped, as a failure


# --------------------------------------------------------------------------- plev learn --faults


def _learn_faults(tmp_path, name):
    import json

    from click.testing import CliRunner

    from plev_cli.cli import main
    store = tmp_path / f"{name}.sqlite"
    log = tmp_path / f"{name}.csv"
    spec = '{"failures": [{"operator": "*", "p": 0.1, "at": [0, 0.1]}], "events": [{"at": 5, "close": "DOOR1"}]}'
    result = CliRunner().invoke(main, ["learn", "--problem", "door", "--runs", "2", "--seed", "4", "--faults", spec,
                                       "--store", str(store), "--log", str(log), "--format", "json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout), store, log


def test_plev_learn_under_faults_records_every_attempt_and_is_reproducible(tmp_path):
    """Issue 21's "or as part of learn": every episode is a mission under the faults (DOOR1 closes at 5 s, so
    each one replans); every attempt it made, the replanned continuation's included, is one row in the store
    and the log; the campaign's figures come with the rounds; the same seed gives the same."""
    from plev_cli.evaluator.durations.sources import TxxStore
    doc, store, log = _learn_faults(tmp_path, "a")
    figures = doc["faults"]
    assert figures["runs"] == 2 and figures["clean"] == 2 and figures["replans"] >= 2  # DOOR1: each run replans
    assert figures["latency_p95"] is not None and figures["makespan_overhead_mean"] is None  # no fault-free runs
    lines = log.read_text().splitlines()[1:]  # one line per attempt, after the header
    attempts = len(lines)
    assert sum("NEARAREADOORWIDE" in line for line in lines) >= 2  # the replanned continuations, through DOOR2
    stats = TxxStore(store).stats()
    assert sum(s.stored + sum(n for _, n in s.unsuccessful) for s in stats) == attempts
    assert sum(n for s in stats for _, n in s.unsuccessful) >= 2  # the drives DOOR1 stopped, as failures
    assert [r["outcome"] for r in doc["rounds"]] == ["success", "success"]
    again, _, log2 = _learn_faults(tmp_path, "b")
    assert again["rounds"] == doc["rounds"] and log2.read_text() == log.read_text()
    same = {k: v for k, v in figures.items() if not k.startswith("latency")}  # latencies are wall-clock times
    assert same == {k: v for k, v in again["faults"].items() if not k.startswith("latency")}


def test_plev_learn_under_faults_refuses_what_it_cannot_do(tmp_path):
    from click.testing import CliRunner

    from plev_cli.cli import main
    result = CliRunner().invoke(main, ["learn", "--faults", "{}", "--explore", "all", "--store", "none"])
    assert result.exit_code == 2 and "--faults" in result.output and "--explore all" in result.output
