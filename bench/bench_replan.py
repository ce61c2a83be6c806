"""Detection-to-new-plan latency of a replan (docs/replanning.md), per shipped problem, on one core.

For every shipped problem and every action k of its chosen plan (parallel metric, the thesis's
durations): the actions before k in plan order succeeded, action k failed, the others never started —
the executor has reported the segment over.  Timed (median of --runs, wall clock): the replan plev does
then (``replan.what_is_left``: the observed state and the remainders of the task network, then
``replan.first_plan``: plans from there, evaluated and chosen).  Printed per problem: the replans timed,
how many found a plan, p50 and p95 over all of them (nearest rank); the goal is p95 <= 200 ms.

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
from plev_cli.evaluator.replan import choose_from, first_plan, what_is_left  # noqa: E402


def _quantile(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[max(0, math.ceil(q * len(xs)) - 1)]


def bench(problem: str, runs: int) -> tuple[list[float], int]:
    loaded = load_problem(Sources(problem))
    table, settings = ds.load_table(None, None), Settings()
    initial = [tuple(str(x).upper() for x in f) for f in loaded.problem.state]
    tasks = [tuple(str(x).upper() for x in t) for t in loaded.problem.tasks]  # type: ignore[attr-defined]
    _, plan = choose_from(loaded, table, settings, "parallel")
    times, found = [], 0
    for k in range(len(plan.steps)):
        dones = [Done(i, 0.0, "succeeded", 1.0) for i in range(k)] + [Done(k, 0.0, "failed", 1.0)]
        samples = []
        for _ in range(runs):
            t0 = time.perf_counter()
            state, candidates = what_is_left(loaded, initial, initial, tasks, plan.steps, dones)
            result = first_plan(loaded, state, candidates, table, settings, "parallel")
            samples.append(time.perf_counter() - t0)
        found += not isinstance(result, str)
        times.append(statistics.median(samples))
    return times, found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--problem", action="append", default=None)
    args = parser.parse_args()
    problems = args.problem or paths.available_problems()
    every: list[float] = []
    print(f"{'problem':20} {'replans':>7} {'found':>5} {'p50 ms':>8} {'p95 ms':>8}")
    for name in problems:
        times, found = bench(name, args.runs)
        every += times
        print(f"{name:20} {len(times):7} {found:5} {1000 * _quantile(times, 0.5):8.1f} "
              f"{1000 * _quantile(times, 0.95):8.1f}")
    print(f"{'all':20} {len(every):7} {'':5} {1000 * _quantile(every, 0.5):8.1f} {1000 * _quantile(every, 0.95):8.1f}")


if __name__ == "__main__":
    main()
