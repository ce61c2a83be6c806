"""plev's planning time beside SHOP3's recorded timing_s (blocks, logistics, depots), and on the
RACE domain (door and tour_tables, --which all) beside SHOP3's figures in
../shared/reference/performance.md.

SHOP3's times were recorded on this machine kind in another run, so the ratio is a rough
guide; plev's own time is the median of --runs runs in this process (planning only, reading
and compiling excluded, as SHOP3's timing_s).  Gate: median ratio ≤ 3 over the problems where
SHOP3 takes ≥ 5 ms.  ``--suite race`` runs the RACE problems only.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from plev_cli.shop2.compiler import compile_domain  # noqa: E402
from plev_cli.shop2.search import SearchOptions, find_plans  # noqa: E402
from plev_cli.shop2.model import load_source  # noqa: E402
from plev_cli.shop2.loader import load, load_domain  # noqa: E402

CONF = Path(os.environ.get("PLEV_CONFORMANCE", REPO.parent / "shared" / "conformance"))
PERFORMANCE = Path(os.environ.get("PLEV_SHARED", REPO.parent / "shared")) / "reference" / "performance.md"
SUITES = ("blocks", "logistic", "depots")
RACE = ("door", "tour_tables")
GATE = 3.0
MIN_SHOP3_S = 0.005


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--suite", choices=SUITES + ("race",), action="append")
    args = ap.parse_args()
    if not args.suite or "race" in args.suite:
        race(args.runs)
        if args.suite == ["race"]:
            return 0
    args.suite = [s for s in args.suite or SUITES if s != "race"]
    if not CONF.is_dir():
        print(f"no conformance data at {CONF}: nothing to compare with")
        return 0
    rows = []
    for suite in args.suite or SUITES:
        programs = {}
        for ef in sorted((CONF / suite / "expected").glob("*.json")):
            exp = json.loads(ef.read_text())
            which = exp["which"]
            shop3 = exp["timing_s"].get(which)
            dfile = CONF / suite / exp["domain_file"]
            if dfile not in programs:
                programs[dfile] = compile_domain(load_domain(dfile)[0])
            problem = next(p for p in load_source(CONF / suite / exp["problem_file"]).problems
                           if p.name == exp["problem"])
            times = []
            for _ in range(args.runs):
                t0 = time.perf_counter()
                plans = list(find_plans(programs[dfile], problem, SearchOptions(which=which)))
                times.append(time.perf_counter() - t0)
            ok = len(plans) == exp["plan_count"]
            rows.append((suite, exp["problem"], which, statistics.median(times), shop3, ok))
    print(f"{'suite':9} {'problem':16} {'which':5} {'plev s':>9} {'SHOP3 s':>9} {'ratio':>7}")
    gated = []
    for suite, name, which, t, shop3, ok in rows:
        ratio = t / shop3 if shop3 else float("nan")
        mark = "" if ok else "  PLAN COUNT MISMATCH"
        print(f"{suite:9} {name:16} {which:5} {t:9.4f} {shop3:9.3f} {ratio:7.2f}{mark}")
        if shop3 and shop3 >= MIN_SHOP3_S:
            gated.append(ratio)
    med = statistics.median(gated) if gated else float("nan")
    for suite in args.suite or SUITES:
        rs = [t / s for su, _, _, t, s, _ in rows if su == suite and s and s >= MIN_SHOP3_S]
        if rs:
            print(f"median ratio {suite}: {statistics.median(rs):.2f} over {len(rs)} problems")
    print(f"median ratio plev/SHOP3 over {len(gated)} problems with SHOP3 >= {MIN_SHOP3_S * 1000:.0f} ms: "
          f"{med:.2f} (gate <= {GATE})")
    return 0 if med <= GATE else 1


def race(runs: int) -> None:
    """door and tour_tables with --which all, beside SHOP3's figures (performance.md)."""
    shop3 = _shop3_race_times()
    print(f"{'RACE':9} {'problem':16} {'which':5} {'plev s':>9} {'SHOP3 s':>9} {'ratio':>7}")
    for name in RACE:
        domain, problem = load(REPO / "shop2_domains" / "race_restaurant.lisp", REPO / "problems" / f"{name}.lisp")
        program = compile_domain(domain)
        times = []
        for _ in range(runs):
            t0 = time.perf_counter()
            list(find_plans(program, problem, SearchOptions(which="all")))
            times.append(time.perf_counter() - t0)
        t = statistics.median(times)
        ref = shop3.get(name)
        ratio = f"{t / ref:7.2f}" if ref else "      -"
        print(f"{'race':9} {name:16} {'all':5} {t:9.4f} {ref if ref else float('nan'):9.3f} {ratio}")


def _shop3_race_times() -> dict[str, float]:
    """SHOP3's seconds per RACE problem, from the rows ``| door (54 plans) | 0.016 s | …``."""
    if not PERFORMANCE.is_file():
        return {}
    out = {}
    for match in re.finditer(r"^\| (\w+) \(\d+ plans\) \| ([0-9.]+) s \|", PERFORMANCE.read_text(), re.M):
        out[match.group(1)] = float(match.group(2))
    return out


if __name__ == "__main__":
    sys.exit(main())
