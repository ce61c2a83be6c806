"""Whole processes, as a user waits for them: ``plev --version`` and ``plev problems`` (gate: under
0.15 s each), and ``plev find-plans race_restaurant door --which all`` beside SHOP3's whole process for
the same problem (gate: plev no slower), timed in one run.

Each command starts as a fresh process from an empty directory, its output read and thrown away; the
rounds interleave the commands, so a change of the machine's load touches all of them alike, and each
command's time is the median of ``--runs`` rounds (wall clock, after one untimed warm-up round that
fills the file cache and lets Python write the bytecode of plev's modules).  Beside the wall time, the
CPU time of each process (user + system), which a shared machine's load inflates far less; the gates
read the wall time, and the comparison with SHOP3 is printed for both.  The processes run without
``PYTHONDONTWRITEBYTECODE`` (a setting of some machines, not of a user's Python): with it, every start
would compile plev's modules from source again.

SHOP3 runs where a core is built: ``PLEV_SHOP3_CORE`` names the ``shop3.core`` that
``../shared/tools/shop3-oracle/setup.sh`` builds (``sbcl`` on PATH).  Its whole process is
``sbcl --core CORE --non-interactive --no-userinit --load SCRIPT``, the script loading the same domain
and problem files in package SHOP-USER and calling ``(find-plans 'door :which :all :verbose :plans)``,
which prints the plans as plev's text output does.  Without a core the SHOP3 line says it is not built.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PLEV = str(Path(sys.executable).parent / "plev")  # the plev of the interpreter running this (make: .venv)
DOMAIN, PROBLEM = REPO / "shop2_domains" / "race_restaurant.lisp", REPO / "problems" / "door.lisp"
STARTUP_GATE_S = 0.15
COMMANDS = {
    "plev --version": [PLEV, "--version"],
    "plev problems": [PLEV, "problems"],
    "plev find-plans race_restaurant door --which all": [PLEV, "find-plans", "race_restaurant", "door",
                                                         "--which", "all"],
}
SHOP3 = "SHOP3 (find-plans 'door :which :all), sbcl core"


def shop3_command(work: Path) -> list[str] | None:
    """SHOP3's whole process for the door problem, or None when no core is built."""
    core = os.environ.get("PLEV_SHOP3_CORE")
    if not core or not Path(core).is_file() or shutil.which("sbcl") is None:
        return None
    script = work / "door.lisp"
    script.write_text("(in-package :shop-user)\n"
                      f"(load {lisp_string(DOMAIN)})\n(load {lisp_string(PROBLEM)})\n"
                      "(find-plans 'door :which :all :verbose :plans)\n")
    return ["sbcl", "--core", core, "--non-interactive", "--no-userinit", "--load", str(script)]


def lisp_string(path: Path) -> str:
    """``path`` as a Common Lisp string literal (backslash and double quote escaped, CLHS 2.4.5)."""
    return '"' + str(path).replace("\\", "\\\\").replace('"', '\\"') + '"'


def timed(command: list[str], cwd: Path) -> tuple[float, float]:
    """(wall, CPU) seconds of ``command`` from start to exit (CPU: user + system of the process and its
    children, what a loaded machine does not inflate); its failure stops the benchmark."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, env=env, stdin=subprocess.DEVNULL, capture_output=True, timeout=600)
    elapsed = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed ({done.returncode}): {done.stderr.decode()[-400:]}")
    return elapsed, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=11, help="timed rounds (the median is reported)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="plev-bench-") as tmp:
        work = Path(tmp)
        empty = work / "cwd"
        empty.mkdir()
        commands = dict(COMMANDS)
        shop3 = shop3_command(work)
        if shop3 is not None:
            commands[SHOP3] = shop3
        times: dict[str, list[tuple[float, float]]] = {name: [] for name in commands}
        for round_no in range(args.runs + 1):
            for name, command in commands.items():
                t = timed(command, empty)
                if round_no:  # round 0 warms the file cache
                    times[name].append(t)
    median = {name: statistics.median(w for w, _ in ts) for name, ts in times.items()}
    cpu = {name: statistics.median(c for _, c in ts) for name, ts in times.items()}
    return report(median, cpu, args.runs)


def report(median: dict[str, float], cpu: dict[str, float], runs: int) -> int:
    print(f"whole processes, median of {runs} runs: wall time (the gates), CPU time (user + system)"
          + ("; PYTHONDONTWRITEBYTECODE unset for them" if "PYTHONDONTWRITEBYTECODE" in os.environ else ""))
    ok = True
    for name in ("plev --version", "plev problems"):
        passed = median[name] < STARTUP_GATE_S
        ok &= passed
        print(f"  {name:<52} {median[name]:7.3f} s  cpu {cpu[name]:6.3f} s   "
              f"(gate < {STARTUP_GATE_S} s: {'ok' if passed else 'FAIL'})")
    plan = "plev find-plans race_restaurant door --which all"
    print(f"  {plan:<52} {median[plan]:7.3f} s  cpu {cpu[plan]:6.3f} s")
    if SHOP3 not in median:
        print(f"  {SHOP3:<52} not built (set PLEV_SHOP3_CORE to the shop3.core of "
              "../shared/tools/shop3-oracle/setup.sh): no comparison")
        return 0 if ok else 1
    passed = median[plan] <= median[SHOP3]
    print(f"  {SHOP3:<52} {median[SHOP3]:7.3f} s  cpu {cpu[SHOP3]:6.3f} s")
    print(f"  plev / SHOP3 {median[plan] / median[SHOP3]:.2f} wall (gate <= 1: {'ok' if passed else 'FAIL'}), "
          f"{cpu[plan] / cpu[SHOP3]:.2f} CPU")
    return 0 if ok and passed else 1


if __name__ == "__main__":
    sys.exit(main())
