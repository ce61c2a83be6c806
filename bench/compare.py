"""The planner of this tree beside the planner of another commit, interleaved in one run: per problem
the CPU seconds of planning (reading and compiling excluded), each tree's median of ``--runs``, and
their ratio (this tree / BASE).  Gate: no problem's ratio above 1 + ``--slack`` (default 3 %).

With ``--instructions`` it counts instead of timing: per problem and tree, the instructions of one plan
search as valgrind's cachegrind counts them (``PYTHONHASHSEED=0``): a process that reads, compiles and
searches twice less one that searches once, so reading and compiling cancel out.  A count does not move
with the machine's load (this machine's CPU seconds vary by 10-15 % from run to run, more than the gate).
It is slow (valgrind runs Python some 30 times slower): choose a few problems with ``--problem``.  Leave
the tree alone while it runs: a module edited between the two processes is compiled in one of them only
(with PYTHONDONTWRITEBYTECODE), which counts as the search's (door measured 2.1 times its count so).

``BASE`` is a commit (its ``plev_cli`` comes from ``git archive``, as bench_planner.py's reference
does) or a directory that holds a plev tree.  Each tree plans in a process of its own that stays up
for the whole run; the rounds alternate which tree plans a problem first, so a change of the
machine's load touches both alike.  CPU time (``time.process_time``), which a shared machine's load
inflates far less than the wall clock.  Both planners read the same files: this tree's RACE domain
and problems, and SHOP3's conformance problems (``../shared/conformance``) under the default state
encoding.  ``make bench-compare BASE=<commit>``.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
CONF = Path(os.environ.get("PLEV_CONFORMANCE", REPO.parent / "shared" / "conformance"))
SUITES = ("race", "blocks", "logistic", "depots")
RACE = ("door", "tour_tables")

# One tree's planner: a job per line on stdin (domain file, problem file, problem name or null for the
# first, which, seconds), on stdout the mean CPU seconds of a plan search repeated for at least that
# long (a short problem's single run is mostly the clock's noise) and the plan count.
_WORKER = """
import json, sys, time
sys.path.insert(0, sys.argv[1])
import plev_cli
assert plev_cli.__file__.startswith(sys.argv[1]), plev_cli.__file__
from plev_cli.shop2.compiler import compile_domain
from plev_cli.shop2.loader import load_domain
from plev_cli.shop2.model import load_source
from plev_cli.shop2.search import SearchOptions, find_plans
programs = {}
for line in sys.stdin:
    domain_file, problem_file, name, which, least = json.loads(line)
    if domain_file not in programs:
        programs[domain_file] = compile_domain(load_domain(domain_file)[0])
    problem = next(p for p in load_source(problem_file).problems if name is None or p.name == name)
    n, t0 = 0, time.process_time()
    while not n or time.process_time() - t0 < least:
        count = len(list(find_plans(programs[domain_file], problem, SearchOptions(which=which))))
        n += 1
    print(json.dumps([(time.process_time() - t0) / n, count]), flush=True)
"""

Job = tuple[str, str, str, "str | None", str]   # suite, domain file, problem file, problem name, which

# One search of a problem, ``repeat`` times, in a process of its own (for --instructions): the plan count.
_ONCE = """
import json, sys
sys.path.insert(0, sys.argv[1])
import plev_cli
assert plev_cli.__file__.startswith(sys.argv[1]), plev_cli.__file__
from plev_cli.shop2.compiler import compile_domain
from plev_cli.shop2.loader import load_domain
from plev_cli.shop2.model import load_source
from plev_cli.shop2.search import SearchOptions, find_plans
domain_file, problem_file, name, which, repeat = json.loads(sys.argv[2])
program = compile_domain(load_domain(domain_file)[0])
problem = next(p for p in load_source(problem_file).problems if name is None or p.name == name)
for _ in range(repeat):
    count = len(list(find_plans(program, problem, SearchOptions(which=which))))
print(count)
"""
_IREFS = re.compile(r"I\s+refs:\s+([\d,]+)")


def instructions(tree: Path, job: Job) -> tuple[float, int]:
    """The instructions (cachegrind's I refs) of one search of ``job`` by ``tree``'s planner; the plan count."""
    counted = []
    for repeat in (1, 2):
        done = subprocess.run(["valgrind", "--tool=cachegrind", "--cache-sim=no", "--cachegrind-out-file=/dev/null",
                               sys.executable, "-c", _ONCE, str(tree), json.dumps([job[1], job[2], job[3], job[4], repeat])],
                              capture_output=True, text=True, cwd=tree, env={**os.environ, "PYTHONHASHSEED": "0"})
        found = _IREFS.search(done.stderr)
        if done.returncode != 0 or found is None:
            raise SystemExit(f"compare: valgrind on {job[2]} failed: {done.stderr.strip()[-500:]}")
        counted.append(int(found.group(1).replace(",", "")))
    return float(counted[1] - counted[0]), int(done.stdout.split()[-1])


class Planner:
    """A tree's planner process."""

    def __init__(self, tree: Path) -> None:
        self.tree = tree
        self.process = subprocess.Popen([sys.executable, "-c", _WORKER, str(tree)], stdin=subprocess.PIPE,
                                        stdout=subprocess.PIPE, text=True, cwd=tree)

    def plan(self, job: Job, least: float) -> tuple[float, int]:
        """The mean CPU seconds of planning ``job``, repeated for at least ``least`` seconds; the plan count."""
        assert self.process.stdin is not None and self.process.stdout is not None
        self.process.stdin.write(json.dumps([job[1], job[2], job[3], job[4], least]) + "\n")
        self.process.stdin.flush()
        line = self.process.stdout.readline()
        if not line:
            raise SystemExit(f"the planner of {self.tree} stopped on {job[2]} {job[3] or ''}")
        seconds, count = json.loads(line)
        return seconds, count

    def close(self) -> None:
        if self.process.stdin is not None:
            self.process.stdin.close()
        self.process.wait(timeout=60)


def jobs(suites: list[str], only: list[str]) -> list[Job]:
    out: list[Job] = []
    if "race" in suites:
        out += [("race", str(REPO / "shop2_domains" / "race_restaurant.lisp"), str(REPO / "problems" / f"{n}.lisp"),
                 None, "all") for n in RACE]
    for suite in suites:
        if suite == "race" or not (CONF / suite / "expected").is_dir():
            continue
        for ef in sorted((CONF / suite / "expected").glob("*.json")):
            exp = json.loads(ef.read_text())
            out.append((suite, str(CONF / suite / exp["domain_file"]), str(CONF / suite / exp["problem_file"]),
                        exp["problem"], exp["which"]))
    wanted = {name.lower() for name in only}
    return [j for j in out if not wanted or (j[3] or Path(j[2]).stem).lower() in wanted]


def base_tree(base: str, tmp: Path) -> Path:
    """A directory holding BASE's plev_cli: BASE itself, or git's archive of the commit."""
    if Path(base, "plev_cli").is_dir():
        return Path(base).resolve()
    archive = subprocess.run(["git", "-C", str(REPO), "archive", base, "plev_cli"], capture_output=True)
    if archive.returncode != 0:
        raise SystemExit(f"compare: {base!r} is neither a plev tree nor a commit: {archive.stderr.decode().strip()}")
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(tmp, filter="data")
    return tmp


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("base", help="a commit, or a directory with a plev tree")
    ap.add_argument("--runs", type=int, default=5, help="timed runs per tree and problem (the median counts)")
    ap.add_argument("--suite", choices=SUITES, action="append", help="these suites only (default: all)")
    ap.add_argument("--problem", action="append", default=[], help="these problems only (by name, any case)")
    ap.add_argument("--least", type=float, default=0.05, help="a run repeats a search for at least this long (s)")
    ap.add_argument("--slack", type=float, default=0.03, help="the gate: ratio <= 1 + slack")
    ap.add_argument("--instructions", action="store_true",
                    help="count instructions under valgrind's cachegrind instead of timing (slow: few problems)")
    args = ap.parse_args()
    todo = jobs(args.suite or list(SUITES), args.problem)
    if args.instructions and shutil.which("valgrind") is None:
        raise SystemExit("compare: --instructions needs valgrind (Debian: apt-get install valgrind)")
    with tempfile.TemporaryDirectory(prefix="plev-compare-") as tmp:
        trees = {"base": base_tree(args.base, Path(tmp)), "this": REPO}
        if args.instructions:
            counted = {name: {i: instructions(tree, job) for i, job in enumerate(todo)} for name, tree in trees.items()}
            return report(todo, {n: {i: [c[0]] for i, c in cs.items()} for n, cs in counted.items()},
                          {n: {i: c[1] for i, c in cs.items()} for n, cs in counted.items()}, args)
        planners = {name: Planner(tree) for name, tree in trees.items()}
        times: dict[str, dict[int, list[float]]] = {name: {i: [] for i in range(len(todo))} for name in trees}
        counts: dict[str, dict[int, int]] = {name: {} for name in trees}
        try:
            for r in range(args.runs):   # one run per tree and problem a round, the first tree alternating
                order = ["base", "this"] if r % 2 == 0 else ["this", "base"]
                for i, job in enumerate(todo):
                    for name in order:
                        t, counts[name][i] = planners[name].plan(job, args.least)
                        times[name][i].append(t)
        finally:
            for p in planners.values():
                p.close()
    return report(todo, times, counts, args)


def report(todo: list[Job], times: dict[str, dict[int, list[float]]], counts: dict[str, dict[int, int]],
           args: argparse.Namespace) -> int:
    if args.instructions:
        print(f"instructions of one plan search (cachegrind, PYTHONHASHSEED=0, millions): BASE {args.base} "
              f"beside this tree")
        unit, scale, form = "M", 1e-6, "9.1f"
    else:
        print(f"planning CPU seconds per search, median of {args.runs} interleaved runs (each >= {args.least} s): "
              f"BASE {args.base} beside this tree")
        unit, scale, form = "s", 1.0, "9.4f"
    print(f"{'suite':9} {'problem':16} {'which':5} {'base ' + unit:>9} {'this ' + unit:>9} {'this/base':>9}")
    ratios: dict[str, list[float]] = {}
    worst = 0.0
    for i, (suite, _, pfile, name, which) in enumerate(todo):
        b, t = statistics.median(times["base"][i]), statistics.median(times["this"][i])
        ratio = t / b if b > 0 else float("nan")
        mark = "" if counts["base"][i] == counts["this"][i] else \
            f"  PLAN COUNTS DIFFER ({counts['base'][i]} vs {counts['this'][i]})"
        flag = "  SLOWER" if ratio > 1 + args.slack else ""
        print(f"{suite:9} {name or Path(pfile).stem:16} {which:5} {b * scale:{form}} {t * scale:{form}} {ratio:9.3f}"
              f"{flag}{mark}")
        ratios.setdefault(suite, []).append(ratio)
        worst = max(worst, ratio)
    for suite, rs in ratios.items():
        print(f"geometric mean this/base, {suite}: {math.exp(statistics.fmean(map(math.log, rs))):.3f} "
              f"over {len(rs)} problems")
    every = [r for rs in ratios.values() for r in rs]
    if every:
        print(f"geometric mean this/base, all: {math.exp(statistics.fmean(map(math.log, every))):.3f}; "
              f"largest {worst:.3f} (gate <= {1 + args.slack:.2f}: {'ok' if worst <= 1 + args.slack else 'FAIL'})")
    return 0 if worst <= 1 + args.slack else 1


if __name__ == "__main__":
    sys.exit(main())
