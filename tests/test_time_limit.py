"""``--time-limit`` without signals (issue 20, the SystemError tracebacks of the generated fuzz run).

The limit was a SIGALRM handler that raised LimitReached wherever the interpreter was — inside C code
too, which then "returned a result with an exception set": a SystemError traceback, now and then.  It is
now a deadline that the cooperative checks read (plev_cli.clock): they raise the positioned error from
Python code; a watchdog thread is the backstop, which writes the same line and ends the process with the
same status.  What must hold, exactly: the one documented line and exit status 2, in a real process and
in-process, however small the limit and wherever it falls; no SIGALRM handler is ever installed.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from plev_cli import clock
from plev_cli.cli import main
from plev_cli.errors import LimitReached

ROOT = Path(__file__).resolve().parent.parent


def line(seconds: str) -> str:
    return f"plev: error: stopped at the time limit of {seconds} s (--time-limit): no result"


# domains that run until a limit stops them, each in a different loop: the search (left recursion),
# the Lisp evaluator (a helper's loop, every expansion), the prover (an axiom over 100^4 bindings, none
# of which holds) and reading a file of 150,000 facts
RUNAWAY = {
    "search": "(defdomain d ((:operator (!a) () () ()) (:method (g) () ((g) (!a)))))\n(defproblem p d () ((g)))\n",
    "lisp": "(defun burn (n) (dotimes (i 90000) nil) (+ n 1))\n(defdomain d (\n"
            " (:operator (!go ?n ?v) () ((c ?n)) ((c ?v)))\n"
            " (:method (g) ((c ?n) (assign ?v (burn ?n))) ((!go ?n ?v) (g)))))\n(defproblem p d ((c 0)) ((g)))\n",
    "prover": "(defdomain d ((:- (slow) ((n ?a) (n ?b) (n ?c) (n ?d) (call = ?a -1)))\n (:operator (!a) () () ())\n"
              " (:method (g) ((slow)) ((!a)))))\n(defproblem p d (" + " ".join(f"(n {i})" for i in range(100))
              + ") ((g)))\n",
    "reading": "(defdomain d ((:operator (!a) () () ()) (:method (g) () ((!a)))))\n(defproblem p d ("
               + "".join(f"(fact-{i % 97} obj-{i} place-{i % 1013})\n" for i in range(150_000)) + ") ((g)))\n",
}
COMMANDS = (("evaluate",), ("plan",), ("show", "--plan", "1"), ("gantt",), ("sensitivity", "--vary", "!a"))


def _plev(*args: str, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", "import sys; from plev_cli.cli import main; sys.exit(main(prog_name='plev'))",
                           *args], capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL, cwd=ROOT)


@pytest.mark.parametrize("kind", sorted(RUNAWAY))
def test_a_process_stops_at_the_limit_with_exactly_the_documented_line(tmp_path, kind):
    path = tmp_path / "d.lisp"
    path.write_text(RUNAWAY[kind])
    run = _plev("evaluate", "--domain", str(path), "--problem", str(path), "--time-limit", "0.5")
    assert (run.returncode, run.stdout, run.stderr) == (2, "", line("0.5") + "\n")


def test_the_backstop_ends_code_no_check_reaches_with_the_same_line_and_status():
    """A loop that never looks at the clock: the watchdog writes the line and ends the process, status 2,
    after ``BACKSTOP`` s of CPU past the limit (the main thread is never interrupted, so no traceback)."""
    script = ("import time\nfrom plev_cli import clock\n"
              "with clock.time_limit(0.3):\n    while True:\n        pass\n")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert (run.returncode, run.stdout, run.stderr) == (2, "", line("0.3") + "\n")


def test_the_backstop_ends_a_blocked_read_by_the_wall_clock(tmp_path):
    """A read of a FIFO nobody writes uses no CPU: the watchdog's wall-clock bound ends it, the same way."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    script = (f"from plev_cli import clock\nclock.BACKSTOP_WALL = 0.5\n"
              f"with clock.time_limit(0.2):\n    open({str(fifo)!r}).read()\n")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert (run.returncode, run.stdout, run.stderr) == (2, "", line("0.2") + "\n")


def test_a_limit_without_a_check_past_it_changes_nothing():
    """A block that ends before its limit: no error, no watchdog left, no limit seen afterwards."""
    with clock.time_limit(30):
        assert clock.deadline() is not None
        clock.check()
    assert clock.deadline() is None
    clock.check()


def test_a_limit_inside_another_keeps_the_sooner_deadline():
    with clock.time_limit(0.05):
        outer = clock.deadline()
        with clock.time_limit(30):
            assert clock.deadline() == outer
        time.sleep(0.06)
        with pytest.raises(LimitReached, match="0.05 s"):
            clock.check()


def many_tiny_limits(folder: Path) -> None:
    """50 runs with random limits of 1 ms to 0.3 s over the four runaway loops and five commands that
    plan, one after another in this process (CliRunner): each ends with exactly the line and status 2,
    raised by a check (a backstop would end the process), and no SIGALRM handler is installed meanwhile."""
    rnd = random.Random("plev-time-limit-stress")
    paths = {}
    for kind, text in RUNAWAY.items():
        paths[kind] = folder / f"{kind}.lisp"
        paths[kind].write_text(text)
    trivial = folder / "trivial.lisp"
    trivial.write_text("(defdomain d ((:operator (!a) () () ()) (:method (g) () ((!a)))))\n(defproblem p d () ((g)))\n")
    for command in COMMANDS:   # each command's modules imported before: an import is no place for a check
        assert CliRunner().invoke(main, [*command, "--domain", str(trivial), "--problem", str(trivial)]).exit_code == 0
    before = signal.getsignal(signal.SIGALRM)
    for _ in range(50):
        kind, command = rnd.choice(sorted(RUNAWAY)), rnd.choice(COMMANDS)
        seconds = f"{rnd.uniform(0.001, 0.3):.3f}"
        args = [*command, "--domain", str(paths[kind]), "--problem", str(paths[kind]), "--time-limit", seconds]
        result = CliRunner().invoke(main, args)
        assert isinstance(result.exception, SystemExit), (args, result.exception, result.output)
        assert (result.exit_code, result.output) == (2, line(f"{float(seconds):g}") + "\n"), args
        assert signal.getsignal(signal.SIGALRM) == before
    assert clock.deadline() is None


def test_many_tiny_limits_in_one_process_never_give_a_traceback(tmp_path):
    """many_tiny_limits in a process of its own, whose heap is a command's, not a pytest worker's.  In the
    worker, late in the suite, the watchdog ended the worker twice (CI, stop 25; make test here) though
    a stress of the same loop on a quiet and on a loaded machine never fired it; the likely pause is a
    full garbage collection of the worker's heap just past a deadline (8 million objects: 0.9-1.5 s of
    CPU, measured).  In a plev process the watchdog's line and status are the check's own.  What this
    checks, that every run in the process ends at a check, is unchanged: a backstop ends the process
    without the "ok" below."""
    script = (f"import sys; sys.path.insert(0, {str(ROOT / 'tests')!r}); from pathlib import Path\n"
              f"import test_time_limit\ntest_time_limit.many_tiny_limits(Path({str(tmp_path)!r}))\nprint('ok')\n")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600, cwd=ROOT,
                         stdin=subprocess.DEVNULL)
    assert (run.returncode, run.stdout) == (0, "ok\n"), run.stderr[-3000:]


def test_the_prover_looks_at_the_clock_within_every_clock_every_leaf_goals(tmp_path, monkeypatch):
    """The prover's checks count eval and assign goals as steps, not atoms alone: the "prover" runaway
    tries 100 facts per atom, each with a failing eval, so counting atoms let 100 x CLOCK_EVERY evals
    (0.7 s of CPU here) pass between two looks at the clock -- near the backstop's 1 s of CPU, which a
    slower machine crosses (CI's lost worker in stop 25 ran the tiny-limits stress above)."""
    from plev_cli.shop2 import prover, solvers
    counts = {"since": 0, "most": 0}
    evaluate, tick = solvers._evaluate, prover.Prover.tick

    def counted_evaluate(goal, env):
        counts["since"] += 1
        counts["most"] = max(counts["most"], counts["since"])
        return evaluate(goal, env)

    def counted_tick(self):
        counts["since"] = 0
        tick(self)

    monkeypatch.setattr(solvers, "_evaluate", counted_evaluate)
    monkeypatch.setattr(prover.Prover, "tick", counted_tick)
    monkeypatch.setattr(clock, "BACKSTOP", 60.0)   # what is counted here is the checks; no watchdog in a worker
    monkeypatch.setattr(clock, "BACKSTOP_WALL", 60.0)
    path = tmp_path / "d.lisp"
    path.write_text(RUNAWAY["prover"])
    result = CliRunner().invoke(main, ["evaluate", "--domain", str(path), "--problem", str(path), "--time-limit", "0.3"])
    assert (result.exit_code, result.output) == (2, line("0.3") + "\n")
    assert 100 < counts["most"] <= prover.CLOCK_EVERY, counts


def test_find_plans_keeps_its_partial_result_under_its_own_limit(tmp_path):
    """find-plans's search stops itself at --time-limit and reports the plans so far (a positioned line);
    the command's deadline, a grace later, is the one that covers reading and printing."""
    path = tmp_path / "d.lisp"
    path.write_text(RUNAWAY["lisp"])
    run = _plev("find-plans", str(path), str(path), "--time-limit", "1", "--depth-limit", "100000")
    assert run.returncode == 2
    assert run.stderr.startswith(f"{path}:5:1: stopped at the time limit of 1.0 s after 0 plan(s)"), run.stderr
    assert len(run.stderr.splitlines()) == 1
