"""The executor protocol end to end: ``dispatch.run_steps`` over in-process executors (the order of the
start messages, failures, the watch's cancel), and real subprocesses through ``plev execute --executor``
and ``api.execute``: a normal run with examples/pretend_robot.py, an executor that dies mid-action, one
that prints garbage, one that never answers — and in each, what was measured before the fault is kept."""

from __future__ import annotations

import csv
import shlex
import sqlite3
import sys
import textwrap
from collections import deque
from pathlib import Path

import pytest
from click.testing import CliRunner

from plev_cli import api, paths
from plev_cli.cli import main
from plev_cli.evaluator.dispatch import ExecutorFault, planned_starts, run_steps
from plev_cli.evaluator.protocol import Cancel, Done, Start, Started

REPO = Path(__file__).resolve().parent.parent
PRETEND = REPO / "examples" / "pretend_robot.py"
THESIS = REPO / "durations" / "thesis.csv"


class FakeRobot:
    """An in-process executor on a virtual clock: each step takes its table's seconds; ``fail`` fails a
    step when it ends; ``forever`` steps never end unless cancelled."""

    def __init__(self, seconds: dict[int, float], fail: frozenset[int] = frozenset(),
                 forever: frozenset[int] = frozenset()):
        self.seconds, self.fail, self.forever = seconds, fail, forever
        self.clock = 0.0
        self.sent: list[Start | Cancel] = []
        self.running: dict[int, float] = {}
        self.answers: deque = deque()

    def now(self) -> float:
        return self.clock

    def close(self) -> None:
        pass

    def send(self, request):
        self.sent.append(request)
        if isinstance(request, Start):
            self.running[request.step] = self.clock
            self.answers.append(Started(request.step, self.clock))
        elif request.step in self.running:
            start = self.running.pop(request.step)
            self.answers.append(Done(request.step, self.clock, "cancelled", self.clock - start))

    def receive(self, until=None):
        if self.answers:
            return self.answers.popleft()
        ends = {i: s + self.seconds[i] for i, s in self.running.items() if i not in self.forever}
        if not ends:
            assert until is not None, "nothing would ever answer"
            self.clock = until
            return None
        step = min(ends, key=lambda i: (ends[i], i))
        if until is not None and until < ends[step]:
            self.clock = until
            return None
        self.clock = ends[step]
        start = self.running.pop(step)
        return Done(step, self.clock, "failed" if step in self.fail else "succeeded", self.clock - start)


STEPS = [("!A",), ("!B", "X"), ("!C",), ("!D",)]
# 0 first; 1 and 2 side by side after it; 3 after both (a nested schedule's predecessor sets)
PREDS = [frozenset(), frozenset({0}), frozenset({0}), frozenset({0, 1, 2})]
SECONDS = {0: 2.0, 1: 3.0, 2: 5.0, 3: 1.0}


def test_steps_start_when_their_predecessors_are_done():
    robot = FakeRobot(SECONDS)
    run = run_steps(STEPS, PREDS, robot, predicted=[2.0, 3.0, 5.0, 1.0])
    starts = [(m.index, m.start, m.end) for m in sorted(run.measured, key=lambda m: m.index)]
    # 0 runs 0-2; 1 runs 2-5 and 2 runs 2-7 side by side; 3 waits for both: 7-8
    assert starts == [(0, 0.0, 2.0), (1, 2.0, 5.0), (2, 2.0, 7.0), (3, 7.0, 8.0)]
    assert run.succeeded and run.total == 8.0 and run.fault is None
    sent = [r for r in robot.sent if isinstance(r, Start)]
    assert [(s.step, s.action, s.arguments, s.planned_start) for s in sent] == [
        (0, "!A", (), 0.0), (1, "!B", ("X",), 2.0), (2, "!C", (), 2.0), (3, "!D", (), 7.0)]


def test_planned_starts_are_the_latest_end_of_the_predecessors():
    assert planned_starts(PREDS, [2.0, 3.0, 5.0, 1.0]) == [0.0, 2.0, 2.0, 7.0]


def test_a_failure_starts_nothing_new_and_keeps_what_ran_beside_it():
    robot = FakeRobot(SECONDS, fail=frozenset({1}))
    run = run_steps(STEPS, PREDS, robot)
    assert not run.succeeded and run.failure == "!B X: failed"
    assert {m.index: m.outcome for m in run.measured} == {0: "succeeded", 1: "failed", 2: "succeeded"}
    assert 3 not in {r.step for r in robot.sent if isinstance(r, Start)}


def test_an_unsatisfiable_schedule_is_a_failure_not_a_hang():
    run = run_steps([("!A",), ("!B",)], [frozenset({1}), frozenset({0})], FakeRobot({0: 1.0, 1: 1.0}))
    assert run.failure == "no step can start (cyclic or incomplete schedule)" and run.measured == ()


def test_the_watch_wakes_up_and_may_cancel():
    robot = FakeRobot({0: 1.0, 1: 100.0}, forever=frozenset({1}))
    woken: list[tuple[float, dict[int, float]]] = []

    def watch(now, answer, running):
        if answer is None:
            woken.append((now, dict(running)))
        return [Cancel(1)] if 1 in running and now - running[1] >= 3.0 else None

    run = run_steps([("!A",), ("!B",)], [frozenset(), frozenset({0})], robot, watch, wake_every=1.0)
    # step 1 starts at 1.0; wake-ups every second of the executor's clock; cancelled at 4.0
    assert [t for t, _ in woken] == [2.0, 3.0, 4.0]
    assert woken[0][1] == {1: 1.0}
    assert [(m.index, m.outcome, m.start, m.end) for m in run.measured] == [(0, "succeeded", 0.0, 1.0),
                                                                          (1, "cancelled", 1.0, 4.0)]
    assert run.failure == "!B: cancelled"


# --------------------------------------------------------------------------- real subprocesses


def _script(tmp_path: Path, name: str, after_first: str) -> str:
    """An executor that answers the first start properly (started, then done 10 s later) and then does
    ``after_first`` (Python statements; ``step`` is the second start's step)."""
    path = tmp_path / f"{name}.py"
    path.write_text(textwrap.dedent('''\
        import json, sys, time
        first = True
        for line in sys.stdin:
            msg = json.loads(line)
            if msg["type"] != "start":
                continue
            step = msg["step"]
            if first:
                first = False
                print(json.dumps({"type": "started", "step": step, "time": 0.0}), flush=True)
                print(json.dumps({"type": "done", "step": step, "time": 10.0, "outcome": "succeeded",
                                  "duration": 10.0}), flush=True)
                continue
        ''') + textwrap.indent(textwrap.dedent(after_first), "    "))
    return f"{shlex.quote(sys.executable)} {shlex.quote(str(path))}"


def _stored(store: Path) -> list[tuple[str, float]]:
    """(operator, seconds) of every row of the store (its SQLite table, docs/txx.md)."""
    if not store.exists():
        return []
    with sqlite3.connect(store) as con:
        rows = con.execute('SELECT operator, start, "end", duration FROM experience ORDER BY id').fetchall()
    return [(op, round(end - start if start is not None else duration, 3)) for op, start, end, duration in rows]


def test_the_pretend_robot_runs_the_plan_and_the_store_gets_its_durations(tmp_path):
    store, log = tmp_path / "exp.sqlite", tmp_path / "run.csv"
    command = f"{shlex.quote(sys.executable)} {shlex.quote(str(PRETEND))} {shlex.quote(str(THESIS))} " \
              "--noise 0 --scale 2000"
    done = api.execute("door", executor=command, store=str(store), log=str(log))
    assert done.succeeded and done.executor == command and done.store == store
    thesis = {(r["operator"], r["arguments"]): float(r["mean"]) for r in csv.DictReader(THESIS.open())}
    rows = list(csv.DictReader(log.open()))
    assert len(rows) == 6 == len(done.plan.actions)  # door's M3 choice, Listing 6.3
    for row in rows:  # without noise, each action takes exactly the thesis's mean (to the log's ms)
        assert float(row["duration"]) == pytest.approx(thesis[(row["operator"], row["arguments"])], abs=2e-3)
        assert row["outcome"] == "success"
    assert sorted(_stored(store)) == sorted((r["operator"], float(r["duration"])) for r in rows)


@pytest.mark.parametrize("name, after_first, says", [
    ("dies", 'print(json.dumps({"type": "started", "step": step, "time": 11.0}), flush=True)\nsys.exit(3)\n',
     "ended after line 3 (exit status 3)"),
    ("garbage", 'print("hello, I am a robot", flush=True)\n', "line 3: not JSON"),
    ("request", 'print(json.dumps({"type": "cancel", "step": 0}), flush=True)\n',
     "line 3: a cancel message goes from plev to the executor, not back"),
    ("silent", 'time.sleep(30)\n', "no answer for 1 s after line 2 (the executor timeout)"),
])
def test_a_broken_executor_is_one_line_and_what_it_measured_is_kept(tmp_path, name, after_first, says):
    store, log = tmp_path / "exp.sqlite", tmp_path / "run.csv"
    command = _script(tmp_path, name, after_first)
    with pytest.raises(ExecutorFault) as caught:
        api.execute("door", executor=command, executor_timeout=1.0, store=str(store), log=str(log))
    message = caught.value.message
    assert says in message and "\n" not in message
    assert f"1 actions measured before it are recorded in {store} and {log}" in message
    # the first action (door's M3 plan starts with !MOVE_BASE_BLIND alone) took 10 s: kept in both
    assert _stored(store) == [("!MOVE_BASE_BLIND", 10.0)]
    assert [r["duration"] for r in csv.DictReader(log.open())] == ["10.000"]


def test_the_cli_prints_an_executor_fault_as_one_line_and_exits_2(tmp_path):
    command = _script(tmp_path, "garbage", 'print("{not json", flush=True)\n')
    result = CliRunner().invoke(main, ["execute", "--problem", "door", "--executor", command,
                                       "--store", str(tmp_path / "s.sqlite")])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("plev: error: executor ") and "line 3: not JSON" in lines[0]


def test_learn_through_an_executor_command_records_every_round(tmp_path):
    store = tmp_path / "exp.sqlite"
    command = f"{shlex.quote(sys.executable)} {shlex.quote(str(PRETEND))} {shlex.quote(str(THESIS))} --scale 2000"
    learned = api.learn(["door"], runs=2, executor=command, store=str(store))
    assert [r.outcome for r in learned.rounds[0]] == ["success", "success"]
    assert len(_stored(store)) == sum(len(o.rows) for o in learned.outcomes) == 12


def test_a_command_that_does_not_exist_is_one_line(tmp_path):
    with pytest.raises(ExecutorFault, match="could not start"):
        api.execute("door", executor=str(tmp_path / "no-such-robot"), store=str(tmp_path / "s.sqlite"))
    assert paths.resolve_problem("door").exists()
