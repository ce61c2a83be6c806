"""Generated domains (generate.py) through a fork server: plev is imported once, each case runs in a
forked child — the CLI's entry point as ``plev`` runs it, with its address space capped and a
wall-clock watchdog — so a case costs its own work, not an interpreter's start (~1.5 s of CPU for a
command that evaluates).  ``subproc.py`` keeps the mode of one real ``plev`` process per command.

Case *i* of seed *s* is one command: ``PLANNING_COMMANDS[i % 6]`` (so each command that plans gets
a sixth of the cases), on ``generated_domain(s, i)``, with options and a ``--time-limit`` drawn from
``random.Random("plev-fork:s:i")`` — the same case on every machine.  The child:

- has ``RLIMIT_AS`` of ``MEMORY_MB`` (1 GB) and Python's default recursion limit, runs in a fresh
  directory with ``PLEV_STORE``, ``HOME`` and ``XDG_DATA_HOME`` there, stdin from /dev/null, stdout
  and stderr into files;
- calls ``plev_cli.cli.main(args)`` and ends with its status (an exception that escapes it is printed
  as Python prints it: a traceback);
- labels plev's own time-limit backstop (:mod:`plev_cli.clock`'s watchdog, which ends a run that no
  cooperative check stopped) by its exit status, :data:`BACKSTOP_STATUS` instead of 2, so the summary
  can count the runs that needed it.

A run fails (the same rules as subproc.py) on a traceback (a stderr line starting ``Traceback``, or a
status other than 0, 2, 141 or the backstop's), over time (more than ``--time-limit`` + ``GRACE`` s of
the child's CPU time; a child is killed at ``--time-limit`` + ``HARD`` s wall-clock), or over memory
(``MemoryError`` on stderr, a peak resident size of ``MEMORY_MB`` or more, or an end by a signal).
The peak resident size counts the pages the child shares with the server (the imported plev), as a
fresh ``plev`` process would hold them itself."""

from __future__ import annotations

import gc
import io
import json
import os
import random
import resource
import select
import signal
import sys
import tempfile
import time
from collections.abc import Callable
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TextIO

from .generate import generated_domain
from .subproc import GRACE, HARD, MEMORY_MB, PLANNING_COMMANDS, TRIVIAL, command_lines

TIME_LIMITS = (0.25, 0.5, 1.0, 2.0)   # --time-limit drawn per case
BACKSTOP_STATUS = 97                 # the child's status when plev's time-limit watchdog ended it
OK_STATUSES = (0, 2, 141, BACKSTOP_STATUS)


@dataclass(frozen=True)
class Run:
    """One case's command: its arguments, status (-N for signal N), times, peak memory, stderr's tail."""

    index: int
    args: tuple[str, ...]
    status: int
    seconds: float        # wall-clock
    cpu: float            # the child's user + system CPU seconds
    peak_mb: float
    time_limit: float
    stderr: str

    @property
    def traceback(self) -> bool:
        return self.status not in OK_STATUSES or any(line.startswith("Traceback") for line in self.stderr.splitlines())

    @property
    def over_time(self) -> bool:
        return self.cpu > self.time_limit + GRACE

    @property
    def over_memory(self) -> bool:
        return "MemoryError" in self.stderr or self.peak_mb >= MEMORY_MB or self.status < 0

    @property
    def backstop(self) -> bool:
        return self.status == BACKSTOP_STATUS

    @property
    def failed(self) -> bool:
        return self.traceback or self.over_time or self.over_memory

    def why(self) -> str:
        what = [w for w, bad in (("traceback", self.traceback), ("over time", self.over_time),
                                 ("over 1 GB", self.over_memory)) if bad]
        tail = self.stderr.strip().splitlines()
        last = next((line for line in reversed(tail) if line.strip()), "")
        return (f"{', '.join(what) or 'ok'}: status {self.status}, {self.seconds:.1f} s ({self.cpu:.1f} s CPU), "
                f"{self.peak_mb:.0f} MB: {last[:300]}")


def case_args(seed: int, index: int, path: str) -> tuple[tuple[str, ...], float]:
    """Case ``index``'s command line on ``path`` and its time limit."""
    rnd = random.Random(f"plev-fork:{seed}:{index}")
    time_limit = rnd.choice(TIME_LIMITS)
    lines = command_lines(path, rnd, time_limit)
    return lines[index % len(PLANNING_COMMANDS)], time_limit


def _child(args: tuple[str, ...], directory: str, out: int, err: int) -> None:
    """In the forked child: cap memory, isolate, run plev's entry point, end with its status."""
    status = 1
    try:
        os.dup2(os.open(os.devnull, os.O_RDONLY), 0)
        os.dup2(out, 1)
        os.dup2(err, 2)
        limit = MEMORY_MB * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        os.chdir(directory)
        os.environ.update(PLEV_STORE=str(Path(directory, "experience.sqlite")), HOME=directory,
                          XDG_DATA_HOME=directory)
        sys.setrecursionlimit(1000)           # a fresh interpreter's
        signal.signal(signal.SIGPIPE, signal.SIG_DFL)
        sys.stdin = open(0, encoding="utf-8", closefd=False)
        sys.stdout = open(1, "w", encoding="utf-8", closefd=False)
        sys.stderr = open(2, "w", encoding="utf-8", closefd=False)
        from plev_cli import clock
        from plev_cli.cli import main
        clock.EXIT_STATUS = BACKSTOP_STATUS   # tell the backstop's end from a cooperative stop
        sys.argv = ["plev", *args]
        try:
            main(list(args), prog_name="plev")
            status = 0
        except SystemExit as e:
            status = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
        except BaseException:   # what a real plev process would print: the traceback the fuzz looks for
            import traceback
            traceback.print_exc()
            status = 1
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except BaseException:
                pass
    finally:
        os._exit(status)


def run_case(seed: int, index: int) -> Run:
    """Fork, run case ``index`` in the child, wait for it (killing it at its limit + HARD)."""
    with tempfile.TemporaryDirectory(prefix="plev-fork-") as directory:
        path = str(Path(directory, "gen.lisp"))
        Path(path).write_text(generated_domain(seed, index))
        args, time_limit = case_args(seed, index, path)
        with tempfile.TemporaryFile(dir=directory) as out, tempfile.TemporaryFile(dir=directory) as err:
            sys.stdout.flush()
            sys.stderr.flush()
            start = time.monotonic()
            pid = os.fork()
            if pid == 0:
                _child(args, directory, out.fileno(), err.fileno())
            status, usage = _wait(pid, time_limit + HARD)
            seconds = time.monotonic() - start
            err.seek(0)
            data = err.read()
            stderr = (data if len(data) <= 6000 else data[:2000] + b"\n[...]\n" + data[-4000:]).decode("utf-8", "replace")
    return Run(index, args, os.waitstatus_to_exitcode(status), seconds, usage.ru_utime + usage.ru_stime,
               usage.ru_maxrss / 1024, time_limit, stderr)


def _wait(pid: int, timeout: float) -> tuple[int, resource.struct_rusage]:
    """The child's wait status and resource use; SIGKILL after ``timeout`` wall-clock seconds."""
    pidfd = os.pidfd_open(pid)
    try:
        ready, _, _ = select.select([pidfd], [], [], timeout)
        if not ready:
            os.kill(pid, signal.SIGKILL)
    finally:
        os.close(pidfd)
    _, status, usage = os.wait4(pid, 0)
    return status, usage


def warm_up() -> None:
    """Import what every planning command imports (plev's lazy modules, numpy, rich), by running each
    once in this process on a trivial domain, so the children inherit them."""
    from plev_cli.cli import main
    with tempfile.TemporaryDirectory(prefix="plev-fork-") as directory:
        path = str(Path(directory, "trivial.lisp"))
        Path(path).write_text(TRIVIAL)
        old = dict(os.environ)
        os.environ.update(PLEV_STORE=str(Path(directory, "experience.sqlite")), HOME=directory,
                          XDG_DATA_HOME=directory)
        try:
            for line in command_lines(path, random.Random(0), 5.0):
                with redirect_stdout(io.StringIO()), redirect_stderr(io.StringIO()):
                    try:
                        main(list(line), prog_name="plev")
                    except SystemExit:
                        pass
        finally:
            os.environ.clear()
            os.environ.update(old)
    gc.collect()
    gc.freeze()   # the server's objects out of the children's collections (a fresh plev has none of them to walk)


@dataclass
class Tally:
    """The run's figures."""

    seed: int = 0
    first: int = 0
    cases: int = 0
    tracebacks: int = 0
    over_time: int = 0
    over_memory: int = 0
    backstops: int = 0
    seconds: float = 0.0
    max_rss_mb: float = 0.0
    most_past_cpu: float = float("-inf")     # the most CPU seconds a run took past its --time-limit
    most_past_wall: float = float("-inf")    # the same in wall-clock seconds
    by_command: dict[str, int] = field(default_factory=dict)
    statuses: dict[str, int] = field(default_factory=dict)
    failures: list[dict[str, object]] = field(default_factory=list)
    backstopped: list[dict[str, object]] = field(default_factory=list)   # runs plev's watchdog ended (not failures)

    def add(self, run: Run) -> None:
        self.cases += 1
        self.tracebacks += run.traceback
        self.over_time += run.over_time
        self.over_memory += run.over_memory
        self.backstops += run.backstop
        self.max_rss_mb = max(self.max_rss_mb, run.peak_mb)
        self.most_past_cpu = max(self.most_past_cpu, run.cpu - run.time_limit)
        self.most_past_wall = max(self.most_past_wall, run.seconds - run.time_limit)
        command = run.args[1]
        self.by_command[command] = self.by_command.get(command, 0) + 1
        self.statuses[str(run.status)] = self.statuses.get(str(run.status), 0) + 1
        if run.failed:
            self.failures.append({**asdict(run), "why": run.why()})
        elif run.backstop:
            self.backstopped.append({"index": run.index, "args": run.args, "seconds": run.seconds})


def run_many(seed: int, start: int, cases: int, deadline: float | None = None,
             progress: Callable[[Tally], None] | None = None) -> Tally:
    """Cases ``start … start+cases-1`` of ``seed``, one at a time; with ``deadline`` (a
    ``time.monotonic()`` value) no case starts after it."""
    warm_up()
    tally, began = Tally(seed=seed, first=start), time.monotonic()
    for index in range(start, start + cases):
        if deadline is not None and time.monotonic() >= deadline:
            break
        tally.add(run_case(seed, index))
        tally.seconds = time.monotonic() - began
        if progress:
            progress(tally)
    tally.seconds = time.monotonic() - began
    return tally


def summary(tally: Tally, out: TextIO) -> None:
    print(f"fuzz --generated --fork: {tally.cases} cases (seed {tally.seed}, from {tally.first}) in "
          f"{tally.seconds:.0f} s; {tally.tracebacks} tracebacks, {tally.over_time} over time "
          f"(> --time-limit + {GRACE:g} s CPU), {tally.over_memory} over {MEMORY_MB} MB; max RSS "
          f"{tally.max_rss_mb:.0f} MB; the most past a limit {tally.most_past_cpu:+.2f} s CPU, "
          f"{tally.most_past_wall:+.2f} s wall; {tally.backstops} ended by plev's backstop", file=out)
    print("  by command: " + ", ".join(f"{k} {v}" for k, v in sorted(tally.by_command.items()))
          + "; statuses: " + ", ".join(f"{k}: {v}" for k, v in sorted(tally.statuses.items())), file=out)
    for failure in tally.failures:
        print(f"\ncase {failure['index']}: {failure['why']}\n    run:   PYTHONPATH=tests python -m fuzz.run "
              f"--generated --fork --seed {tally.seed} --start {failure['index']} --cases 1 --save DIR\n"
              f"    then:  plev {' '.join(map(str, failure['args']))}", file=out)


def write_json(tally: Tally, path: Path) -> None:
    path.write_text(json.dumps(asdict(tally), indent=1) + "\n")
