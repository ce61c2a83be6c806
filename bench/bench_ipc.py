"""The IPC 2020 HTN total-order set: plev's coverage and agile score, beside HyperTensioN's in the same run.

Each problem runs alone, as a separate process pinned to one core, with a time cap (``--cap``, 60 s by
default; the IPC's was 1,800 s); the time is the whole process's wall time, start-up included.  Every plan
is checked with the IPC's verifier (pandaPIparser, ``../shared/tools/pandaPIparser``): a plan it rejects
scores 0.  plev's modules are compiled to bytecode first, as an installed wheel's are: with
PYTHONDONTWRITEBYTECODE set and a source newer than its ``.pyc``, every run would compile them again
(0.6-0.7 s of CPU a start, measured).  The IPC agile score of a solved problem is 1 within 1 s, else 1 - log t / log 1800.  Per domain
and in total: problems run, solved, score.

HyperTensioN (a git copy of Maumagnaguagno/HyperTensioN: ``--hype DIR`` or the environment variable
HYPERTENSION) runs the same problems as the IPC ran it, ``ruby --disable=all -s Hype.rb -IPC DOMAIN PROBLEM
typredicate pullup dejavu run`` (``-s -IPC``: its IPC plan output), when ruby and the copy are present.

    python bench/bench_ipc.py --sample 2            # 2 problems per domain (the smallest, by file size)
    python bench/bench_ipc.py --domains Transport,Rover-GTOHP --cap 30
"""

from __future__ import annotations

import argparse
import compileall
import importlib.util
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DATA = REPO.parent / "shared" / "ipc2020" / "total-order"
VERIFIER = REPO.parent / "shared" / "tools" / "pandaPIparser" / "pandaPIparser"
IPC_CAP = 1800.0
_TOKEN = re.compile(r"[^\s()]+")


@dataclass(frozen=True)
class Outcome:
    seconds: float
    solved: bool    # a plan the verifier accepted
    why: str        # "", "timeout", "no plan", "rejected", "error"


def problems(domain_dir: Path) -> list[tuple[Path, Path]]:
    """(domain file, problem file) pairs of one IPC domain, smallest problem first."""
    pairs = []
    for p in domain_dir.glob("*.hddl"):
        if p.name.endswith("domain.hddl"):
            continue
        own = p.with_name(p.stem + "-domain.hddl")
        pairs.append((own if own.exists() else domain_dir / "domain.hddl", p))
    return sorted(pairs, key=lambda pair: (pair[1].stat().st_size, pair[1].name))


def agile(outcome: Outcome) -> float:
    if not outcome.solved:
        return 0.0
    return 1.0 if outcome.seconds <= 1.0 else max(0.0, 1.0 - math.log(outcome.seconds) / math.log(IPC_CAP))


def _one_core() -> None:
    if hasattr(os, "sched_setaffinity"):
        cores = sorted(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cores[-1]})


def run(cmd: list[str], cap: float, cwd: Path | None, domain: Path, problem: Path) -> Outcome:
    """Run one planner; its stdout's IPC plan (from ``==>`` to ``<==``) checked by the verifier."""
    start = time.perf_counter()
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=cap, cwd=cwd, preexec_fn=_one_core,
                              env={**os.environ, "RUBY_THREAD_VM_STACK_SIZE": str(256 * 1024 * 1024)})
    except subprocess.TimeoutExpired:
        return Outcome(cap, False, "timeout")
    seconds = time.perf_counter() - start
    out = done.stdout
    if "==>" not in out:
        return Outcome(seconds, False, "no plan" if done.returncode in (0, 2) else f"error {done.returncode}")
    plan = out[out.index("==>"):]
    plan = plan[:plan.index("<==") + 3] if "<==" in plan else plan
    with tempfile.NamedTemporaryFile("w", suffix=".plan", delete=False) as f:
        f.write(respelled(plan, domain, problem) + "\n")
    try:
        check = subprocess.run([str(VERIFIER), "-C", "--verify", str(domain), str(problem), f.name],
                               capture_output=True, text=True, timeout=600)
    finally:
        os.unlink(f.name)
    ok = "Plan verification result: true" in check.stdout
    return Outcome(seconds, ok, "" if ok else "rejected")


def _key(token: str) -> str:
    return token.upper().replace("-", "_")


def respelled(plan: str, domain: Path, problem: Path) -> str:
    """The plan's names as the files spell them.  HDDL is case-insensitive and the verifier is not;
    HyperTensioN prints names in lower case (and - as _), so both planners' plans are respelled alike."""
    spelled: dict[str, str] = {}
    for path in (problem, domain):
        for token in _TOKEN.findall(re.sub(r";[^\n]*", "", path.read_text(encoding="utf-8"))):
            spelled.setdefault(_key(token), token)
    lines = []
    for line in plan.splitlines():
        words = line.split()
        if words and words[0].isdigit():
            head, arrow, tail = line.partition("->")
            words = [spelled.get(_key(w), w) for w in head.split()]
            if arrow:
                rest = tail.split()
                words += ["->"] + [spelled.get(_key(rest[0]), rest[0])] + rest[1:] if rest else ["->"]
            line = " ".join(words)
        lines.append(line)
    return "\n".join(lines)


def _load() -> str:
    return " ".join(f"{x:.1f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "unknown"


def compile_plev() -> None:
    """plev's modules as bytecode (what ``pip install`` does for a wheel), so that no run pays for it."""
    spec = importlib.util.find_spec("plev_cli")
    for folder in (spec.submodule_search_locations or []) if spec is not None else []:
        compileall.compile_dir(folder, quiet=1)


def plev_cmd(domain: Path, problem: Path, cap: float) -> list[str]:
    plev = Path(sys.executable).with_name("plev")
    return [str(plev), "find-plans", str(domain), str(problem), "--format", "ipc", "--time-limit", str(cap)]


def hype_cmd(hype: Path, domain: Path, problem: Path) -> list[str]:
    return ["ruby", "--disable=all", "-s", str(hype / "Hype.rb"), "-IPC", str(domain), str(problem),
            "typredicate", "pullup", "dejavu", "run"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DATA, help="the total-order set's folder")
    ap.add_argument("--cap", type=float, default=60.0, help="seconds per problem and planner (default 60)")
    ap.add_argument("--sample", type=int, default=None, metavar="K", help="the K smallest problems per domain")
    ap.add_argument("--domains", default=None, help="comma-separated domain folders (default: all)")
    ap.add_argument("--hype", type=Path, default=Path(os.environ["HYPERTENSION"]) if "HYPERTENSION" in os.environ
                    else None, help="a git copy of HyperTensioN (or $HYPERTENSION)")
    ap.add_argument("--no-hype", action="store_true", help="plev only")
    args = ap.parse_args()
    if not args.data.is_dir() or not VERIFIER.exists():
        print(f"bench_ipc: skipped (needs {args.data} and the verifier {VERIFIER})")
        return 0
    hype = None if args.no_hype else args.hype
    if hype is not None and (not (hype / "Hype.rb").exists() or shutil.which("ruby") is None):
        print(f"bench_ipc: HyperTensioN not run ({hype}/Hype.rb or ruby missing)")
        hype = None
    names = sorted(d.name for d in args.data.iterdir() if d.is_dir())
    if args.domains:
        names = [n for n in names if n in args.domains.split(",")]
    compile_plev()
    planners = ["plev"] + (["HyperTensioN"] if hype is not None else [])
    print(f"IPC 2020 total order, cap {args.cap:g} s per problem, one core, "
          f"{'all problems' if args.sample is None else f'{args.sample} smallest per domain'}; "
          f"agile score: 1 within 1 s, else 1 - log t / log {IPC_CAP:g}; load average {_load()}")
    header = f"{'domain':28} {'n':>3}" + "".join(f" {p + ' solved':>20} {p + ' score':>19}" for p in planners)
    print(header)
    totals = {p: [0, 0.0] for p in planners}
    count = 0
    for name in names:
        pairs = problems(args.data / name)[:args.sample]
        row = {p: [0, 0.0] for p in planners}
        for domain, problem in pairs:
            outcomes = {"plev": run(plev_cmd(domain, problem, args.cap), args.cap, None, domain, problem)}
            if hype is not None:
                outcomes["HyperTensioN"] = run(hype_cmd(hype, domain, problem), args.cap, hype, domain, problem)
            for p, o in outcomes.items():
                row[p][0] += o.solved
                row[p][1] += agile(o)
            print("   " + problem.name + "  " + "  ".join(f"{p}: {o.seconds:.2f} s {o.why or 'ok'}"
                                                          for p, o in outcomes.items()), file=sys.stderr, flush=True)
        count += len(pairs)
        for p in planners:
            totals[p][0] += row[p][0]
            totals[p][1] += row[p][1]
        print(f"{name:28} {len(pairs):3d}" + "".join(f" {row[p][0]:20d} {row[p][1]:19.2f}" for p in planners),
              flush=True)
    print(f"{'total':28} {count:3d}" + "".join(f" {totals[p][0]:20d} {totals[p][1]:19.2f}" for p in planners))
    print(f"load average at the end: {_load()} (wall times grow with it)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
