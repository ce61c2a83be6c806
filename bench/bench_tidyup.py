"""Large enumerations beside SHOP3, in one run: ``plev find-plans --which all`` against SHOP3's whole
process and SHOP3's planning time, on the tidy-up domain (bench/tidyup.py: N objects put away in any
order, N! plans of 6·N steps) and on one IPC-2002 timed depots problem (helpers that compute time
stamps in Lisp at every step).

Per case and round: plev's whole process (``plev find-plans DOMAIN PROBLEM --which all``, its plans
printed); plev's planning in this process (``find_plans``, reading and compiling excluded); SHOP3's
whole process (``sbcl --core CORE``, loading the same files in SHOP-USER and printing the plans with
``(find-plans 'NAME :which :all :verbose :plans)``); and SHOP3's planning time, measured inside a second
SBCL process around ``(find-plans 'NAME :which :all :verbose 0)``: the first call in that process
("SHOP3 planning"), then a second ("SHOP3 again": warm, what a long-running SHOP3 would take).  Each figure is the median of
``--runs`` rounds after one untimed warm-up round, wall clock and CPU (user + system; a shared machine's load inflates it far less).
Both planners must find the same number of plans.  Gate: plev's whole process no slower than SHOP3's
on the tidy-up case (CPU time); the depots figures are reported.

SHOP3 runs where ``PLEV_SHOP3_CORE`` names the ``shop3.core`` that ``../shared/tools/shop3-oracle/setup.sh``
builds (``sbcl`` on PATH); the depots case needs the SHOP3 checkout named by ``PLEV_CORPUS_SHOP3``
(its ``examples/IPC-2002/Depots/Time``: the domain, and a PDDL problem converted here as SHOP3's own
converter in that folder does: typed objects as facts, ``(= (f x) v)`` as ``(f x v)``, the goals as
``(achieve-goals (...))``).  Without them the lines say what is missing.
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "bench"))

import tidyup  # noqa: E402

from plev_cli.shop2.compiler import compile_domain  # noqa: E402
from plev_cli.shop2.loader import load  # noqa: E402
from plev_cli.shop2.search import SearchOptions, find_plans  # noqa: E402

PLEV = str(Path(sys.executable).parent / "plev")  # the plev of the interpreter running this (make: .venv)
DEPOTS = Path("examples") / "IPC-2002" / "Depots" / "Time"
GATE = 1.0
# plev as installed runs from compiled bytecode: an environment that forbids writing it would time
# Python compiling plev's sources in every process instead (the warm-up round writes it)
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


@dataclass
class Case:
    name: str          # the problem's name
    domain: Path
    problem: Path
    gated: bool


def lisp_string(path: Path) -> str:
    """``path`` as a Common Lisp string literal (CLHS 2.4.5)."""
    return '"' + str(path).replace("\\", "\\\\").replace('"', '\\"') + '"'


def pddl_problem(text: str, name: str) -> str:
    """A PDDL problem as the defproblem that the converter beside the timed depots domain writes."""
    tokens = re.findall(r"\(|\)|[^\s()]+", re.sub(r";[^\n]*", "", text))
    stack: list[list[object]] = [[]]
    for token in tokens:
        if token == "(":
            stack.append([])
        elif token == ")":
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(token)
    form = stack[0][0]
    assert isinstance(form, list)
    parts = {str(p[0]).lower(): p[1:] for p in form[2:] if isinstance(p, list)}

    def show(x: object) -> str:
        return "(" + " ".join(show(y) for y in x) + ")" if isinstance(x, list) else str(x)

    facts, pending = [], []
    objects = parts[":objects"]
    i = 0
    while i < len(objects):
        if objects[i] == "-":
            facts += [f"({objects[i + 1]} {o})" for o in pending]
            pending, i = [], i + 2
        else:
            pending.append(objects[i])
            i += 1
    for fact in parts[":init"]:
        assert isinstance(fact, list)
        facts.append(show([*fact[1], fact[2]]) if fact[0] == "=" else show(fact))
    goal = parts[":goal"][0]
    assert isinstance(goal, list)
    goals = goal[1:] if str(goal[0]).lower() == "and" else [goal]
    domain = parts[":domain"][0]
    return (f"(defproblem {name} {domain}\n  ({' '.join(facts)})\n"
            f"  ((achieve-goals ({' '.join(show(g) for g in goals)}))))\n")


def cases(work: Path, objects: int, depots_problem: str) -> tuple[list[Case], str]:
    """The cases to time, and a note on what is missing."""
    domain, problem = work / "tidyup.lisp", work / f"tidy-{objects}.lisp"
    domain.write_text(tidyup.DOMAIN)
    problem.write_text(tidyup.problem(objects))
    out = [Case(f"tidy-{objects}", domain, problem, True)]
    checkout = os.environ.get("PLEV_CORPUS_SHOP3")
    folder = Path(checkout) / "shop3" / DEPOTS if checkout else None
    if folder is None or not (folder / "tdepots.lisp").is_file():
        return out, "timed depots: no SHOP3 checkout (set PLEV_CORPUS_SHOP3 to one): not timed"
    converted = work / f"{depots_problem}.lisp"
    converted.write_text(pddl_problem((folder / "easy_probs" / depots_problem).read_text(), depots_problem))
    out.append(Case(depots_problem, folder / "tdepots.lisp", converted, False))
    return out, ""


def run(command: list[str], cwd: Path) -> tuple[float, float, str]:
    """(wall, CPU, stdout) of a whole process; its failure stops the benchmark."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=900,
                          env=ENV)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed ({done.returncode}): {done.stderr[-400:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), done.stdout


def plev_whole(case: Case, cwd: Path) -> tuple[float, float, int]:
    wall, cpu, out = run([PLEV, "find-plans", str(case.domain), str(case.problem), "--which", "all",
                          "--plan-limit", "1000000"], cwd)
    return wall, cpu, sum(1 for line in out.splitlines() if line.startswith("(("))


def plev_planning(case: Case) -> tuple[float, float, int]:
    domain, problem = load(case.domain, case.problem)
    program = compile_domain(domain)
    t0, c0 = time.perf_counter(), time.process_time()
    count = sum(1 for _ in find_plans(program, problem, SearchOptions(which="all")))
    return time.perf_counter() - t0, time.process_time() - c0, count


def shop3_scripts(case: Case, work: Path) -> tuple[Path, Path]:
    """The whole-process script (plans printed) and the planning-time script."""
    head = f"(in-package :shop-user)\n(load {lisp_string(case.domain)})\n(load {lisp_string(case.problem)})\n"
    whole = work / f"{case.name}-whole.lisp"
    whole.write_text(head + f"(find-plans '{case.name} :which :all :verbose :plans)\n")
    timed = work / f"{case.name}-timed.lisp"
    once = f"""(let* ((t0 (get-internal-real-time)) (c0 (get-internal-run-time))
       (plans (find-plans '{case.name} :which :all :verbose 0))
       (c1 (get-internal-run-time)) (t1 (get-internal-real-time)))
  (format t "~&BENCH ~d ~f ~f~%" (length plans)
          (/ (- t1 t0) (float internal-time-units-per-second))
          (/ (- c1 c0) (float internal-time-units-per-second))))
"""
    timed.write_text(head + once + once)   # the first call in a process, then a second (warm)
    return whole, timed


Timing = tuple[float, float]


def shop3_runs(core: str, case: Case, work: Path, cwd: Path) -> tuple[Timing, Timing, Timing, int]:
    whole, timed = shop3_scripts(case, work)
    sbcl = ["sbcl", "--core", core, "--non-interactive", "--no-userinit", "--load"]
    w = run([*sbcl, str(whole)], cwd)
    out = run([*sbcl, str(timed)], cwd)[2]
    found = re.findall(r"^BENCH (\d+) ([0-9.eE+-]+) ([0-9.eE+-]+)", out, re.M)
    if len(found) != 2:
        raise SystemExit(f"SHOP3 printed no timing for {case.name}: {out[-400:]}")
    (n, wall, cpu), (_, warm_wall, warm_cpu) = found
    return (w[0], w[1]), (float(wall), float(cpu)), (float(warm_wall), float(warm_cpu)), int(n)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3, help="timed rounds (the median is reported)")
    ap.add_argument("--objects", type=int, default=7, help="tidy-up objects (N! plans)")
    ap.add_argument("--depots", default="pfile3", help="the timed depots problem (easy_probs/NAME)")
    args = ap.parse_args()
    core = os.environ.get("PLEV_SHOP3_CORE")
    if not core or not Path(core).is_file() or shutil.which("sbcl") is None:
        core = None
    ok = True
    with tempfile.TemporaryDirectory(prefix="plev-tidyup-") as tmp:
        work = Path(tmp)
        empty = work / "cwd"
        empty.mkdir()
        todo, missing = cases(work, args.objects, args.depots)
        print(f"median of {args.runs} rounds, seconds: wall / CPU (user + system)")
        for case in todo:
            ok &= report(case, args.runs, core, work, empty)
        if missing:
            print(missing)
        if core is None:
            print("SHOP3: not built (set PLEV_SHOP3_CORE to the shop3.core of ../shared/tools/shop3-oracle/setup.sh): "
                  "no comparison")
    return 0 if ok else 1


def report(case: Case, runs: int, core: str | None, work: Path, cwd: Path) -> bool:
    rows: dict[str, list[Timing]] = {"plev whole": [], "plev planning": [], "SHOP3 whole": [],
                                     "SHOP3 planning": [], "SHOP3 again": []}
    counts: set[tuple[str, int]] = set()
    plev_whole(case, cwd)   # the warm-up round: bytecode and the file cache
    if core is not None:
        shop3_runs(core, case, work, cwd)
    for _ in range(runs):
        w, c, n = plev_whole(case, cwd)
        rows["plev whole"].append((w, c))
        counts.add(("plev", n))
        w, c, n = plev_planning(case)
        rows["plev planning"].append((w, c))
        counts.add(("plev", n))
        if core is not None:
            whole, planning, again, n = shop3_runs(core, case, work, cwd)
            rows["SHOP3 whole"].append(whole)
            rows["SHOP3 planning"].append(planning)
            rows["SHOP3 again"].append(again)
            counts.add(("SHOP3", n))
    med = {k: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v)) for k, v in rows.items() if v}
    plans = sorted(counts)
    print(f"{case.name}: plans {', '.join(f'{who} {n}' for who, n in plans)}")
    for name, (w, c) in med.items():
        print(f"  {name:<15} {w:8.3f} / {c:7.3f}")
    if core is None:
        return True
    same = len({n for _, n in plans}) == 1
    ratio_whole = med["plev whole"][1] / med["SHOP3 whole"][1]
    ratio_plan = med["plev planning"][1] / max(med["SHOP3 planning"][1], 1e-9)
    ratio_again = med["plev planning"][1] / max(med["SHOP3 again"][1], 1e-9)
    passed = ratio_whole <= GATE
    gate = f"(gate <= {GATE}: {'ok' if passed else 'FAIL'})" if case.gated else "(reported)"
    print(f"  plev / SHOP3, CPU: whole process {ratio_whole:.2f} {gate}; planning {ratio_plan:.2f} (against SHOP3's second call {ratio_again:.2f}); "
          f"wall: whole {med['plev whole'][0] / med['SHOP3 whole'][0]:.2f}")
    if not same:
        print("  PLAN COUNT MISMATCH")
    return same and (passed or not case.gated)


if __name__ == "__main__":
    sys.exit(main())
