"""Large inputs in bounded memory (issue 20 row 8): a 1,000,000-row durations CSV loaded (``load_csv``,
what ``--durations`` reads) and a 1,000,000-row execution log imported into a new TXX store (``plev txx
import``), each in a fresh process; prints rows/s and the process's peak resident memory.

Goal on the 2-core reference machine: under 300 MB peak and at least 100,000 rows/s for each.  The
import forks a reader (logs.ReadAside): its CPU time is in the child's, its peak memory added to the child's.  The
machine is shared, so each line also gives rows per CPU second of the child and the load average.
The data are generated here, deterministically: 12 operators, arguments drawn from 1,000 symbols.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
OPERATORS = [f"!OP_{i}" for i in range(12)]

# each child prints what it did and then its peak resident memory (getrusage: KiB on Linux): its own plus
# that of the largest process it forked and waited for (the import's log reader, logs.ReadAside)
PEAK = ("; import resource; print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss"
        " + resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
LOAD_CSV = ("import sys; from plev_cli.evaluator.durations.sources import load_csv; "
            "print(len(load_csv(sys.argv[1]).entries), 'actions')" + PEAK)
IMPORT = ("import sys; from plev_cli.evaluator.durations.store import TxxStore; "
          "print(TxxStore(sys.argv[2]).import_log(sys.argv[1]).added, 'rows added')" + PEAK)


def durations_csv(path: Path, rows: int) -> None:
    with open(path, "w") as f:
        f.write("operator,arguments,mean,std,n\n")
        for i in range(rows):   # every (operator, arguments) distinct: a repeated action is an error
            f.write(f"{OPERATORS[i % 12]},S{i // 12 % 1000} T{i // 12000},{1 + i % 97 / 10},{i % 7 / 10},{1 + i % 50}\n")


def log_csv(path: Path, rows: int) -> None:
    with open(path, "w") as f:
        f.write("operator,arguments,start,end,outcome,run\n")
        for i in range(rows):
            start = i * 2.5
            outcome = "success" if i % 10 else "failure"
            f.write(f"{OPERATORS[i % 12]},S{i % 1000} T{i % 37},{start},{start + 1 + i % 13 / 10},{outcome},"
                    f"run-{i // 50_000}\n")


def measure(code: str, *args: str) -> tuple[float, float, float, str]:
    """Wall seconds, CPU seconds and peak RSS in MB of a fresh process, and what it printed."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code, *args], cwd=REPO, check=True, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    printed, peak_kib = out.stdout.strip().rsplit("\n", 1)
    return wall, cpu, int(peak_kib) / 1024, printed


GOAL_ROWS_PER_SECOND = 100_000
GOAL_PEAK_MB = 300


def report(what: str, rows: int, size: int, result: tuple[float, float, float, str]) -> str:
    """One line: rows/s of wall time (what a user waits) and of CPU time (what the machine's load does not
    change), peak memory, and the load average the figures were taken at; returns the gate's verdict."""
    wall, cpu, peak, printed = result
    print(f"{what}: {rows:,} rows ({size / 1e6:.0f} MB) in {wall:.1f} s: {rows / wall:,.0f} rows/s "
          f"({rows / cpu:,.0f} rows per CPU second), peak {peak:.0f} MB ({printed}); "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores", flush=True)
    verdict = "pass" if rows / wall >= GOAL_ROWS_PER_SECOND and peak < GOAL_PEAK_MB else \
        "pass by CPU time only" if rows / cpu >= GOAL_ROWS_PER_SECOND and peak < GOAL_PEAK_MB else "FAIL"
    return f"{what} {verdict}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        csv_path, log_path = folder / "durations.csv", folder / "log.csv"
        durations_csv(csv_path, args.rows)
        log_csv(log_path, args.rows)
        verdicts = [report("durations CSV loaded", args.rows, csv_path.stat().st_size, measure(LOAD_CSV, str(csv_path))),
                    report("log imported", args.rows, log_path.stat().st_size,
                           measure(IMPORT, str(log_path), str(folder / "store.sqlite")))]
        print(f"gate (at least {GOAL_ROWS_PER_SECOND:,} rows/s, under {GOAL_PEAK_MB} MB peak): " + "; ".join(verdicts))


if __name__ == "__main__":
    main()
