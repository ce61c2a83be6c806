"""Generated domains (generate.py) through every command that plans, each a real ``plev`` process
under a memory cap and a time limit, as a user would run them.

Each command gets ``--time-limit T`` (every planning command takes it) and runs with its address
space capped at ``MEMORY_MB`` (``resource.setrlimit`` in ``preexec_fn``).  A run fails on:

- a traceback: a stderr line starting ``Traceback``, or an exit status other than 0, 2 or 141
  (141 = 128 + SIGPIPE, plev's status for a broken stdout, cli.BROKEN_PIPE);
- over time: past ``T + GRACE`` seconds, not counting the start of the interpreter, which plev's
  clock does not see either: the process's CPU time less that of the same command on a trivial
  domain (``startup_seconds``).  CPU, not wall-clock, time, because on a loaded machine an honest
  run's wall time swells with the queue; a run that ignores its limit burns CPU until it is killed
  at ``T + HARD`` wall-clock seconds.  The wall times are reported too;
- over memory: a ``MemoryError`` on stderr, a peak resident size of ``MEMORY_MB`` or more, or the
  process ended by a signal (the kernel's answer to a process that cannot get memory).

``run_generated(seed, index)`` runs one case and returns its ``Outcome``s, one per command."""

from __future__ import annotations

import os
import random
import resource
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

from .generate import generated_domain

MEMORY_MB = 1024
GRACE = 2.0          # seconds past --time-limit that still count as on time
HARD = 30.0          # seconds past --time-limit after which the process is killed
_SCRIPT = Path(sys.executable).with_name("plev")   # the console script of this environment
PLEV = (str(_SCRIPT),) if _SCRIPT.exists() else (sys.executable, "-c", "from plev_cli.cli import main; main()")
PLANNING_COMMANDS = ("find-plans", "evaluate", "plan", "show", "sensitivity", "gantt")


@dataclass(frozen=True)
class Outcome:
    """One command's run: its arguments, status, wall time, peak memory and stderr's tail."""

    args: tuple[str, ...]
    status: int            # the exit status, or -N for signal N
    seconds: float         # wall-clock
    cpu: float             # user + system CPU seconds
    peak_mb: float
    time_limit: float
    stderr: str
    startup: float = 0.0   # CPU seconds the same command takes on a trivial domain

    @property
    def traceback(self) -> bool:
        return self.status not in (0, 2, 141) or any(line.startswith("Traceback") for line in self.stderr.splitlines())

    @property
    def over_time(self) -> bool:
        return self.cpu - self.startup > self.time_limit + GRACE

    @property
    def over_memory(self) -> bool:
        return "MemoryError" in self.stderr or self.peak_mb >= MEMORY_MB or self.status < 0

    @property
    def failed(self) -> bool:
        return self.traceback or self.over_time or self.over_memory

    def why(self) -> str:
        what = [w for w, bad in (("traceback", self.traceback), ("over time", self.over_time),
                                 ("over 1 GB", self.over_memory)) if bad]
        last = self.stderr.strip().splitlines()[-1:] or [""]
        return f"{', '.join(what)}: status {self.status}, {self.seconds:.1f} s ({self.cpu:.1f} s CPU), {self.peak_mb:.0f} MB: {last[0][:200]}"


def _cap_memory() -> None:   # runs in the child between fork and exec
    limit = MEMORY_MB * 2**20
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


def command_lines(path: str, rnd: random.Random, time_limit: float) -> list[tuple[str, ...]]:
    """Every planning command on the file ``path`` (domain and problem in one), with drawn options."""
    limit = ("--time-limit", f"{time_limit:g}")
    dp = ("--domain", path, "--problem", path)
    fmt = ("--format", rnd.choice(("text", "json")))
    unknown = ("--unknown", rnd.choice(("skip", "zero")))
    return [
        ("-q", "find-plans", path, path, "--which", rnd.choice(("first", "all")), *fmt, *limit,
         *(("--tree",) if fmt[1] == "json" and rnd.random() < 0.3 else ())),
        ("-q", "evaluate", *dp, *fmt, *unknown, *limit),
        ("-q", "plan", *dp, *unknown, *limit),
        ("-q", "show", *dp, "--plan", rnd.choice(("1", "2")), *unknown, *limit),
        ("-q", "sensitivity", *dp, "--vary", rnd.choice(("!OP0 *", "!OP1", "length:!OP0 * *")), *unknown, *limit),
        ("-q", "gantt", *dp, *unknown, *limit),
    ]


def run_plev(args: tuple[str, ...], cwd: str, time_limit: float, startup: float = 0.0) -> Outcome:
    """One ``plev`` process under the memory cap; killed at ``time_limit + HARD`` seconds."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONHASHSEED="0",
               PLEV_STORE=str(Path(cwd, "experience.sqlite")), HOME=cwd, XDG_DATA_HOME=cwd)  # no user's store
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        start = time.monotonic()
        proc = subprocess.Popen([*PLEV, *args], stdin=subprocess.DEVNULL, stdout=out, stderr=err, cwd=cwd, env=env,
                                preexec_fn=_cap_memory)
        killer = threading.Timer(time_limit + HARD, lambda: os.kill(proc.pid, signal.SIGKILL))
        killer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        finally:
            killer.cancel()
        proc.returncode = os.waitstatus_to_exitcode(status)   # reaped here: Popen must not wait again
        seconds = time.monotonic() - start
        err.seek(0)
        stderr = err.read()[-4000:].decode("utf-8", "replace")
    return Outcome(args, proc.returncode, seconds, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024, time_limit,
                   stderr, startup)


TRIVIAL = "(defdomain d ((:operator (!a) () () ()) (:method (g) () ((!a)))))\n(defproblem p d () ((g)))\n"


def startup_seconds(tries: int = 2) -> dict[str, float]:
    """Per planning command, the CPU seconds of a run on a trivial domain (the most of ``tries``)."""
    with tempfile.TemporaryDirectory(prefix="plev-gen-") as directory:
        path = str(Path(directory, "trivial.lisp"))
        Path(path).write_text(TRIVIAL)
        lines = command_lines(path, random.Random(0), 5.0)
        return {line[1]: max(run_plev(line, directory, 5.0).cpu for _ in range(tries)) for line in lines}


def run_generated(seed: int, index: int, commands: tuple[str, ...] = PLANNING_COMMANDS,
                  startup: dict[str, float] | None = None) -> list[Outcome]:
    """Generated case ``index`` of ``seed`` through ``commands``: one Outcome each."""
    rnd = random.Random(f"plev-gen-run:{seed}:{index}")
    time_limit = rnd.choice((1.0, 2.0, 3.0))
    with tempfile.TemporaryDirectory(prefix="plev-gen-") as directory:
        path = str(Path(directory, "gen.lisp"))
        Path(path).write_text(generated_domain(seed, index))
        lines = [line for line in command_lines(path, rnd, time_limit) if line[1] in commands]
        return [run_plev(line, directory, time_limit, (startup or {}).get(line[1], 0.0)) for line in lines]


@dataclass
class Tally:
    """The long run's figures: cases, commands, and the failures by kind, with the failing runs."""

    cases: int = 0
    commands: int = 0
    tracebacks: int = 0
    over_time: int = 0
    over_memory: int = 0
    seconds: float = 0.0
    slowest: float = 0.0       # the most wall-clock seconds a run took past its limit (start-up included)
    slowest_cpu: float = 0.0   # the most CPU seconds past its limit, start-up deducted
    startup: dict[str, float] = field(default_factory=dict)
    failures: list[tuple[int, Outcome]] = field(default_factory=list)

    def add(self, index: int, outcomes: list[Outcome]) -> None:
        self.cases += 1
        self.commands += len(outcomes)
        for o in outcomes:
            self.tracebacks += o.traceback
            self.over_time += o.over_time
            self.over_memory += o.over_memory
            self.slowest = max(self.slowest, o.seconds - o.time_limit)
            self.slowest_cpu = max(self.slowest_cpu, o.cpu - o.startup - o.time_limit)
            if o.failed:
                self.failures.append((index, o))


def run_many(seed: int, start: int, cases: int, jobs: int = 1, deadline: float | None = None,
             progress: Callable[[Tally], None] | None = None) -> Tally:
    """Cases ``start … start+cases-1`` of ``seed`` on ``jobs`` threads (each waiting on its plev
    processes); with ``deadline`` (a ``time.monotonic()`` value) no case starts after it."""
    startup = startup_seconds()
    tally, lock, began = Tally(startup=startup), threading.Lock(), time.monotonic()
    indices = iter(range(start, start + cases))

    def work() -> None:
        while deadline is None or time.monotonic() < deadline:
            with lock:
                index = next(indices, None)
            if index is None:
                return
            outcomes = run_generated(seed, index, startup=startup)
            with lock:
                tally.add(index, outcomes)
                if progress:
                    progress(tally)

    threads = [threading.Thread(target=work, daemon=True) for _ in range(max(jobs, 1))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    tally.seconds = time.monotonic() - began
    return tally


def summary(tally: Tally, seed: int, out: TextIO) -> None:
    print(f"fuzz --generated: {tally.cases} cases, {tally.commands} plev runs in {tally.seconds:.0f} s; "
          f"{tally.tracebacks} tracebacks, {tally.over_time} over time (> --time-limit + {GRACE:g} s), "
          f"{tally.over_memory} over {MEMORY_MB} MB", file=out)
    print(f"  the most past a limit: {tally.slowest_cpu:+.1f} s CPU (start-up deducted), {tally.slowest:+.1f} s wall-clock "
          f"(start-up included); start-up CPU per command: "
          + ", ".join(f"{k} {v:.2f} s" for k, v in tally.startup.items()), file=out)
    for index, o in tally.failures:
        print(f"\ncase {index}: {o.why()}\n    run:   PYTHONPATH=tests python -m fuzz.run --generated --seed {seed} "
              f"--start {index} --cases 1 --save DIR   # writes DIR/{index}.lisp\n    then:  plev "
              f"{' '.join(o.args)}", file=out)


def save(seed: int, indices: set[int], folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for index in sorted(indices):
        (folder / f"{index}.lisp").write_text(generated_domain(seed, index))
