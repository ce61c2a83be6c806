"""Record SHOP3's plans for every entry of manifest.json into expected/<id>.json.

    python tests/corpus/record.py --checkouts FOLDER --core SHOP3_CORE --oracle DIR [--jobs 2] [--force] [ID ...]

FOLDER holds one git checkout per source of the manifest, named by the source's key (``shop3`` is a
checkout of shop-planner/shop3 at the manifest's commit); PLEV_CORPUS_<KEY> (e.g. PLEV_CORPUS_SHOP3) names
one source's checkout elsewhere. SHOP3_CORE is the SBCL core that the oracle's setup.sh built; DIR is the
oracle's folder (the one holding dump.lisp). Each may also come from the environment: PLEV_CORPUS_DIR,
PLEV_SHOP3_CORE, PLEV_SHOP3_ORACLE.

Files that start with ``(ql:quickload "shop3")`` (their authors load SHOP3 with Quicklisp) get a QL package
whose quickload does nothing: SHOP3 is already in the core.

Each problem is first run with ``:which :all`` under a time limit; the enumeration is kept when it
finished within the limit with at most MAX_ALL plans, otherwise the ``:which :first`` plan is recorded.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
MAX_ALL = 500
ALL_LIMIT_S = 10
FIRST_LIMIT_S = 60


def _lisp_string(path: Path) -> str:
    return '"' + str(path).replace("\\", "\\\\").replace('"', '\\"') + '"'


QUICKLISP_STUB = ('(unless (find-package "QL") (defpackage "QL" (:use "CL") (:export "QUICKLOAD")) '
                  '(setf (symbol-function (find-symbol "QUICKLOAD" "QL")) (lambda (&rest r) (declare (ignore r)) nil)))')


def checkout(args: argparse.Namespace, source: str) -> Path:
    """Where one source's checkout is (see the module's docstring)."""
    own = os.environ.get("PLEV_CORPUS_" + "".join(c if c.isalnum() else "_" for c in source).upper())
    if own:
        return Path(own)
    if args.checkouts is None:
        sys.exit(f"record.py: no checkout of source {source}: give --checkouts or PLEV_CORPUS_DIR")
    return args.checkouts / source


def run_oracle(args: argparse.Namespace, entry: dict, which: str, limit: int) -> dict:
    """One SHOP3 run: SHOP3's answer as the oracle's dump.lisp prints it."""
    files = [*entry["prelude"], entry["domain_file"]]
    if entry["problem_file"] != entry["domain_file"]:
        files.append(entry["problem_file"])
    root = checkout(args, entry["source"])
    lines = ["(in-package :shop-user)", QUICKLISP_STUB, f"(load {_lisp_string(args.oracle / 'dump.lisp')})"]
    lines += [f"(load {_lisp_string(root / f)})" for f in files]
    lines += ["(in-package :shop-user)", f"(oracle-run '|{entry['package'].upper()}|::|{entry['problem']}| :{which} {limit})"]
    with tempfile.NamedTemporaryFile("w", suffix=".lisp", delete=False) as script:
        script.write("\n".join(lines) + "\n")
    try:
        out = subprocess.run(["sbcl", "--core", str(args.core), "--non-interactive", "--no-userinit",
                              "--load", script.name], check=False, capture_output=True,
                             text=True, timeout=limit + 120)
    except subprocess.TimeoutExpired:
        return {"status": "timeout", "plan_count": 0, "plans": []}
    finally:
        os.unlink(script.name)
    for line in out.stdout.splitlines():
        if line.startswith("ORACLE "):
            return json.loads(line[len("ORACLE "):])
    tail = (out.stdout + out.stderr).strip().splitlines()[-3:]
    return {"status": "load-error", "error": " | ".join(tail), "plan_count": 0, "plans": []}


def record(args: argparse.Namespace, entry: dict) -> str:
    if not entry["try_all"]:   # the enumeration is known not to finish (README): straight to :first
        result = {"status": "skipped", "plan_count": None}
    else:
        result = run_oracle(args, entry, "all", ALL_LIMIT_S)
    finished = result["status"] == "complete" and result.get("timing_s", 0) < ALL_LIMIT_S * 0.95
    all_status = result["status"] if result["status"] != "complete" or finished else "timeout"
    all_count = result["plan_count"] if finished else None
    if not (finished and result["plan_count"] <= MAX_ALL):
        result = run_oracle(args, entry, "first", FIRST_LIMIT_S)
    out = {"id": entry["id"], "domain_file": entry["domain_file"], "problem_file": entry["problem_file"],
           "problem": entry["problem"], "which": result.get("which", "first"), "status": result["status"],
           "error": result.get("error"), "all_status": all_status, "all_plan_count": all_count,
           "plan_count": result["plan_count"], "timing_s": result.get("timing_s"), "plans": result.get("plans", [])}
    target = HERE / "expected" / f"{entry['id']}.json"
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(_dump(out))
    return f"{entry['id']}: {out['status']} which={out['which']} plans={out['plan_count']} all={all_status}/{all_count}"


def _dump(out: dict) -> str:
    """One key a line and one plan a line: small files whose diffs stay readable."""
    head = [f" {json.dumps(k)}: {json.dumps(v)}" for k, v in out.items() if k != "plans"]
    plans = ",\n".join("  " + json.dumps(p, separators=(",", ":")) for p in out["plans"])
    return "{\n" + ",\n".join(head) + ',\n "plans": [\n' + plans + "\n ]\n}\n"


def _args(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkouts", type=Path, default=os.environ.get("PLEV_CORPUS_DIR"))
    p.add_argument("--core", type=Path, default=os.environ.get("PLEV_SHOP3_CORE"))
    p.add_argument("--oracle", type=Path, default=os.environ.get("PLEV_SHOP3_ORACLE"))
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--force", action="store_true", help="re-record entries that already have a recording")
    p.add_argument("ids", nargs="*", help="only these entries")
    args = p.parse_args(argv)
    for flag in ("core", "oracle"):
        if getattr(args, flag) is None:
            p.error(f"--{flag} is required (or its environment variable)")
    return args


def main(argv: list[str]) -> int:
    args = _args(argv)
    entries = json.loads((HERE / "manifest.json").read_text())["entries"]
    todo = [e for e in entries if (not args.ids or e["id"] in args.ids)
            and (args.force or not (HERE / "expected" / f"{e['id']}.json").exists())]
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for line in pool.map(lambda e: record(args, e), todo):
            print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
