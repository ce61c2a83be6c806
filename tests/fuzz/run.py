"""The long fuzz run (``make fuzz``): N seeded cases through plev's CLI, then a summary.

    PYTHONPATH=tests python -m fuzz.run --cases 10000 --seed 0 --jobs 1
    PYTHONPATH=tests python -m fuzz.run --generated --cases 10000 --jobs 1
    PYTHONPATH=tests python -m fuzz.run --generated --fork --cases 10000 --json fuzz.json

Without ``--generated``: mutated seed files (corpus.py) in worker processes (harness.py).  With it:
grammar-generated domains (generate.py), each through every command that plans as its own
``plev`` process under a 1 GB memory cap and ``--time-limit`` (subproc.py); with ``--fork`` too: one
command per case, each in a child forked from a server that imported plev once (forkserver.py).

Prints the number of cases, of failed cases, of tracebacks, and every distinct cause with its
count, the first case that showed it and a shrunk reproducer (its file and command).  With
``--save DIR`` the reproducers are also written there, one directory per cause.  Exit status 1
if any case failed, so CI can run it too."""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

from . import forkserver, subproc
from .corpus import Case, make_case
from .harness import DEFAULT_MEMORY_MB, DEFAULT_TIMEOUT, Cause, Pool, Report, is_traceback

DEFAULT_CASES = 10_000


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m fuzz.run", description=__doc__.split("\n\n")[0])
    p.add_argument("--cases", type=int, default=DEFAULT_CASES, help=f"how many cases (default {DEFAULT_CASES})")
    p.add_argument("--seed", type=int, default=0, help="corpus seed (default 0)")
    p.add_argument("--start", type=int, default=0, help="first case index (default 0)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    p.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT, help="seconds per case before it is a hang")
    p.add_argument("--memory-mb", type=int, default=DEFAULT_MEMORY_MB, help="address-space limit per worker")
    p.add_argument("--shrink", type=int, default=600, help="runs spent shrinking each cause's reproducer (0: none)")
    p.add_argument("--shrink-seconds", type=float, default=30.0, help="time spent shrinking each cause (default 30)")
    p.add_argument("--generated", action="store_true",
                   help="grammar-generated domains through every planning command as plev processes (subproc.py)")
    p.add_argument("--stop-by", type=float, default=None, metavar="SECONDS",
                   help="with --generated: start no case after this many seconds (the count run is reported)")
    p.add_argument("--fork", action="store_true",
                   help="with --generated: one command per case, forked from a server that imported plev once")
    p.add_argument("--json", type=Path, default=None, help="with --generated --fork: write the figures here")
    p.add_argument("--save", type=Path, default=None, help="write each cause's reproducer under this directory")
    return p


def _show(data: bytes, limit: int = 1200) -> str:
    text = data.decode("utf-8", "backslashreplace")
    text = re.sub(r"(.)\1{29,}", lambda m: f"{m.group(1)}{{×{len(m.group(0))}}}", text)  # runs: (×5000 etc.
    return text if len(text) <= limit else text[:limit] + f"… ({len(data)} bytes)"


def _command(case: Case) -> str:
    return " ; ".join("plev " + " ".join(step.args) for step in case.steps)


def _print_cause(cause: Cause, out) -> None:
    case = cause.reproducer or cause.smallest
    print(f"\n[{cause.count}×] {cause.name}", file=out)
    print(f"    first: case {cause.first.index} ({cause.first.kind}, {cause.first.seed_file}, "
          f"{'+'.join(cause.first.mutations)})", file=out)
    if cause.detail:
        print(f"    says:  {cause.detail[:300]}", file=out)
    print(f"    run:   {_command(case)}", file=out)
    print(f"    {case.target} ({len(case.files[case.target])} bytes):", file=out)
    for line in _show(case.files[case.target]).splitlines() or [""]:
        print(f"      | {line}", file=out)


def _save(causes: list[Cause], root: Path) -> None:
    for number, cause in enumerate(causes, 1):
        case = cause.reproducer or cause.smallest
        folder = root / f"{number:02d}"
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in case.files.items():
            (folder / name).write_bytes(data)
        (folder / "README.txt").write_text(f"{cause.name}\n{cause.detail}\n\n{_command(case)}\n"
                                           f"({{dir}} is this directory, {{repo}} the checkout)\n")


def summary(report: Report, out=sys.stdout) -> None:
    print(f"fuzz: {report.cases} cases in {report.seconds:.0f} s, {report.failed} failed, "
          f"{report.tracebacks} with a traceback, {len(report.causes)} distinct causes "
          f"({sum(is_traceback(c) for c in report.causes)} of them tracebacks)", file=out)
    for cause in sorted(report.causes.values(), key=lambda c: (-c.count, c.name)):
        _print_cause(cause, out)


def generated(options: argparse.Namespace) -> int:
    """The ``--generated`` run: figures and every failing run, reproducible by seed and index."""
    def progress(tally: subproc.Tally) -> None:
        if tally.cases % 100 == 0:
            print(f"  … {tally.cases} cases, {tally.tracebacks} tracebacks, {tally.over_time} over time, "
                  f"{tally.over_memory} over memory", file=sys.stderr, flush=True)

    deadline = time.monotonic() + options.stop_by if options.stop_by else None
    tally = subproc.run_many(options.seed, options.start, options.cases, options.jobs, deadline, progress)
    subproc.summary(tally, options.seed, sys.stdout)
    if options.save:
        wanted = {index for index, _ in tally.failures}   # a run of one case saves it, failing or not
        subproc.save(options.seed, wanted | ({options.start} if options.cases == 1 else set()), options.save)
    return 1 if tally.failures else 0


def forked(options: argparse.Namespace) -> int:
    """The ``--generated --fork`` run: figures printed (and written as JSON), every failing run."""
    def progress(tally: forkserver.Tally) -> None:
        if tally.cases % 100 == 0:
            print(f"  … {tally.cases} cases in {tally.seconds:.0f} s, {tally.tracebacks} tracebacks, "
                  f"{tally.over_time} over time, {tally.over_memory} over memory, {tally.backstops} backstops, "
                  f"max RSS {tally.max_rss_mb:.0f} MB", file=sys.stderr, flush=True)
            if options.json:
                forkserver.write_json(tally, options.json)

    deadline = time.monotonic() + options.stop_by if options.stop_by else None
    tally = forkserver.run_many(options.seed, options.start, options.cases, deadline, progress)
    forkserver.summary(tally, sys.stdout)
    if options.json:
        forkserver.write_json(tally, options.json)
    if options.save:
        wanted = {int(str(f["index"])) for f in tally.failures}
        subproc.save(options.seed, wanted | ({options.start} if options.cases == 1 else set()), options.save)
    return 1 if tally.failures else 0


def main(argv: list[str] | None = None) -> int:
    options = _parser().parse_args(argv)
    if options.generated and options.fork:
        return forked(options)
    if options.generated:
        return generated(options)
    pool = Pool(options.jobs, options.timeout, options.memory_mb)

    def progress(report: Report) -> None:
        if report.cases % 500 == 0:
            print(f"  … {report.cases} cases, {report.failed} failed, {len(report.causes)} causes", file=sys.stderr,
                  flush=True)

    try:
        cases = (make_case(options.seed, i, bounded=False) for i in range(options.start, options.start + options.cases))
        report = pool.run(cases, progress)
        for cause in report.causes.values():
            if options.shrink:
                cause.reproducer = pool.shrink(cause.smallest, cause.name, options.shrink, options.shrink_seconds)
        summary(report)
        if options.save:
            _save(sorted(report.causes.values(), key=lambda c: (-c.count, c.name)), options.save)
    finally:
        pool.close()
    return 1 if report.failed else 0


if __name__ == "__main__":
    sys.exit(main())
