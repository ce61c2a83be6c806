"""Large inputs in bounded memory (issue 20 row 8): a 1,000,000-row durations CSV loaded (``load_csv``,
what ``--durations`` reads) and a 1,000,000-row execution log imported into a new TXX store (``plev txx
import``), each in a fresh process; prints rows/s and the process's peak resident memory.

Goal on the 2-core reference machine: under 300 MB peak and at least 100,000 rows/s for each.
The data are generated here, deterministically: 12 operators, arguments drawn from 1,000 symbols.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
OPERATORS = [f"!OP_{i}" for i in range(12)]

LOAD_CSV = "import sys; from plev_cli.evaluator.durations.sources import load_csv; print(len(load_csv(sys.argv[1]).entries))"
IMPORT = ("import sys; from plev_cli.evaluator.durations.store import TxxStore; "
          "print(TxxStore(sys.argv[2]).import_log(sys.argv[1]).added)")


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


def measure(code: str, *args: str) -> tuple[float, float, str]:
    """Wall seconds, peak RSS in MB of a fresh process, and what it printed."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code, *args], cwd=REPO, check=True, capture_output=True, text=True)
    wall = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    if peak <= before:
        print("note: the peak below is an earlier child's (ru_maxrss is a maximum over children)")
    return wall, peak / 1024, out.stdout.strip()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        csv_path, log_path = folder / "durations.csv", folder / "log.csv"
        durations_csv(csv_path, args.rows)
        log_csv(log_path, args.rows)
        # the durations CSV first: ru_maxrss is the maximum over all children, so the smaller job runs first
        wall, peak, loaded = measure(LOAD_CSV, str(csv_path))
        print(f"durations CSV: {args.rows:,} rows ({csv_path.stat().st_size / 1e6:.0f} MB) loaded in {wall:.1f} s: "
              f"{args.rows / wall:,.0f} rows/s, peak {peak:.0f} MB ({loaded} actions)")
        wall, peak, added = measure(IMPORT, str(log_path), str(folder / "store.sqlite"))
        print(f"log import: {args.rows:,} rows ({log_path.stat().st_size / 1e6:.0f} MB) imported in {wall:.1f} s: "
              f"{args.rows / wall:,.0f} rows/s, peak {peak:.0f} MB ({added} rows added)")


if __name__ == "__main__":
    main()
