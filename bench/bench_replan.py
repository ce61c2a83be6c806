"""Detection-to-new-plan latency of a replan (docs/replanning.md), per shipped problem, on one core.

For every shipped problem and every action k of its chosen plan (parallel metric, the thesis's
durations): the actions before k in plan order succeeded (each taking its predicted time), action k
failed, the others never started — the executor has reported the segment over.  Timed, wall clock and
CPU time (median of --runs): what ``replan.fly`` does between that report and the new plan chosen —
``replan.what_is_left`` (the observed state, the remainders of the mission's decomposition tree), the
durations measured so far averaged in (``measured_table``), ``replan.first_plan`` (plans from there,
evaluated and chosen).  Not on that path, and shown apart (``known``): the new plan's decomposition tree
and step effects (``replan.Known``), which ``fly`` computes once the new plan's first actions are running.

Printed per problem: the replans timed, how many found a plan, p50 and p95 (nearest rank) of wall and
CPU time, then the same over all problems and a gate line: every problem's wall p95 <= 200 ms.  Run it
on one core (``taskset -c 0``); on a loaded machine the CPU figures are the steadier ones.

    .venv/bin/python bench/bench_replan.py [--runs 3] [--problem door ...]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from plev_cli import paths  # noqa: E402
from plev_cli.evaluator.choice.evaluation import Settings  # noqa: E402
from plev_cli.evaluator.durations import sources as ds  # noqa: E402
from plev_cli.evaluator.pipeline import Sources, load_problem  # noqa: E402
from plev_cli.evaluator.protocol import Done  # noqa: E402
from plev_cli.evaluator.replan import (  # noqa: E402
    Executed,
    Known,
    choose_from,
    first_plan,
    measured_table,
    problem_at,
    relabel,
    what_is_left,
)

GATE = 0.200  # seconds: the goal for every problem's p95


def _quantile(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[max(0, math.ceil(q * len(xs)) - 1)]


def bench(problem: str, runs: int) -> tuple[list[float], list[float], list[float], int]:
    """Per failing action k: the median wall and CPU seconds of the replan, the median wall seconds of the
    new plan's ``Known`` (off the path); and how many replans found a plan."""
    loaded = load_problem(Sources(problem))
    table, settings = ds.load_table(None, None), Settings()
    initial = [tuple(str(x).upper() for x in f) for f in loaded.problem.state]
    tasks = [tuple(str(x).upper() for x in t) for t in loaded.problem.tasks]  # type: ignore[attr-defined]
    _, plan = choose_from(loaded, table, settings, "parallel")
    known = Known(problem_at(loaded, initial, tasks), plan.steps).compute()  # fly: while the plan runs
    tree = [relabel(node, 0) for node in known.tree] if known.tree is not None else None
    walls, cpus, offs, found = [], [], [], 0
    for k in range(len(plan.steps)):
        dones = [Done(i, 0.0, "succeeded", 1.0) for i in range(k)] + [Done(k, 0.0, "failed", 1.0)]
        executed = [Executed(0, i, " ".join((a.op,) + a.args), 0.0, a.duration, "succeeded", a.duration, a.std)
                    for i, a in enumerate(plan.actions[:k])]
        wall, cpu, off = [], [], []
        for _ in range(runs):
            w0, c0 = time.perf_counter(), time.process_time()
            left = what_is_left(initial, tasks, known, dones, tree, set(), 0)
            result = first_plan(loaded, left.state, left.candidates, measured_table(table, executed), settings,
                                "parallel")
            wall.append(time.perf_counter() - w0)
            cpu.append(time.process_time() - c0)
            if not isinstance(result, str):
                w0 = time.perf_counter()
                Known(problem_at(loaded, left.state, result[0]), result[2].steps).compute()
                off.append(time.perf_counter() - w0)
        found += not isinstance(result, str)
        walls.append(statistics.median(wall))
        cpus.append(statistics.median(cpu))
        offs.extend([statistics.median(off)] if off else [])
    return walls, cpus, offs, found


def _row(name: str, n: int, found: str, walls: list[float], cpus: list[float], offs: list[float]) -> str:
    ms = [1000 * _quantile(xs, q) if xs else math.nan for xs in (walls, cpus) for q in (0.5, 0.95)]
    return (f"{name:20} {n:7} {found:>5} {ms[0]:9.1f} {ms[1]:9.1f} {ms[2]:8.1f} {ms[3]:8.1f} "
            f"{1000 * _quantile(offs, 0.95) if offs else math.nan:9.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--problem", action="append", default=None)
    args = parser.parse_args()
    problems = args.problem or paths.available_problems()
    every: tuple[list[float], list[float], list[float]] = ([], [], [])
    worst: list[tuple[float, str]] = []
    print(f"{'problem':20} {'replans':>7} {'found':>5} {'wall p50':>9} {'wall p95':>9} {'cpu p50':>8} "
          f"{'cpu p95':>8} {'known p95':>9}   (ms)")
    for name in problems:
        walls, cpus, offs, found = bench(name, args.runs)
        for into, xs in zip(every, (walls, cpus, offs)):
            into.extend(xs)
        worst.append((_quantile(walls, 0.95), name))
        print(_row(name, len(walls), str(found), walls, cpus, offs))
    print(_row("all", len(every[0]), "", *every))
    slowest, which = max(worst)
    verdict = "PASS" if slowest <= GATE else "FAIL"
    print(f"gate: every problem's wall p95 <= {1000 * GATE:.0f} ms: {verdict} "
          f"(slowest {which} {1000 * slowest:.1f} ms)")


if __name__ == "__main__":
    main()
