"""Run fuzz cases through plev's CLI in this process and check what the project promises:

- no Python traceback (an exception escaping the command), exit status 0 or 2;
- on exit 2, stderr is exactly one line, ``file:line:col: message``, ``file: message`` (an error
  of a whole file, which has no position) or ``plev: error: message``,
  with no raw control characters;
- on exit 2, nothing written: files a step must not create do not exist, a store a failed import
  touched holds the same rows as before;
- on exit 0 with ``--format json``, stdout is strict JSON (no ``Infinity``/``NaN``);
  with text, no Python ``inf``/``nan`` (or ``inf.0``) numbers.

``run_case`` is the API (tests call it in-process); ``python -m fuzz.worker`` is the protocol the
supervisor (harness.py) speaks: one JSON case per stdin line, one JSON result per stdout line."""

from __future__ import annotations

import base64
import faulthandler
import json
import re
import resource
import sqlite3
import sys
import tempfile
import time
import traceback
from pathlib import Path

from click.testing import CliRunner

from plev_cli.cli import main

from .corpus import REPO, Case, Step

# file:line:col: message; file: message for a whole file (Loc line 0, e.g. "no plan for this problem"); plev: error:
ERROR_LINE = re.compile(r"^(?:[^\n]*?:\d+:\d+: \S|[^\s:]+\.[A-Za-z]+: \S|plev: error: \S)")
CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f\x85\u2028\u2029]")
TEXT_INF = re.compile(r"(?<![\w.!?-])-?(?:inf|nan)(?:\.0)?(?![\w.-])")   # Lisp symbols print upper case
OURS = ("plev_cli", "sim")
FRESH_RECURSION_LIMIT = sys.getrecursionlimit()  # what a new `plev` process starts with

Violation = tuple[str, str]


def _args(step: Step, directory: str) -> list[str]:
    return [a.replace("{dir}", directory).replace("{repo}", str(REPO)) for a in step.args]


def _snapshot(path: str | None) -> list[str] | None:
    """The rows of a SQLite store (None: no file), read without changing it."""
    if path is None or not Path(path).exists():
        return None
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        return list(con.iterdump())
    except sqlite3.DatabaseError as e:
        return [f"unreadable: {e}"]
    finally:
        con.close()


def where(exc: BaseException) -> str:
    """The innermost frame of plev's own code in a traceback (``path:function``)."""
    frames = traceback.extract_tb(exc.__traceback__)
    ours = [f for f in frames if any(f"/{pkg}/" in f.filename for pkg in OURS)]
    frame = (ours or frames or [None])[-1]
    if frame is None:
        return "?"
    path = Path(frame.filename)
    parts = path.parts
    for pkg in OURS:
        if pkg in parts:
            path = Path(*parts[parts.index(pkg):])
            break
    return f"{path}:{frame.name}"


def _strict_json(text: str) -> str | None:
    """None if ``text`` is strict JSON, else what is wrong with it."""
    def refuse(name: str):
        raise ValueError(f"non-JSON constant {name}")
    try:
        json.loads(text, parse_constant=refuse)
    except ValueError as e:
        return str(e).split(":")[0]
    return None


def _check_error(stderr: str) -> list[Violation]:
    lines = stderr.rstrip("\n").split("\n") if stderr.strip() else []
    if not lines:
        return [("exit 2 without an error message", "")]
    found = []
    if len(lines) > 1:
        found.append(("error message of more than one line", f"{len(lines)} lines: {lines[0][:160]!r}"))
    if not ERROR_LINE.match(lines[-1]):
        found.append(("error line not 'file:line:col: ...' nor 'plev: error: ...'", repr(lines[-1][:200])))
    if CONTROL.search(lines[-1]):
        found.append(("raw control character in an error line", repr(lines[-1][:200])))
    return found


def _check_step(step: Step, result, directory: str, before) -> list[Violation]:
    stdout = result.stdout_bytes.decode("utf-8", "replace")
    stderr = result.stderr_bytes.decode("utf-8", "replace")
    exc = result.exception
    if exc is not None and not isinstance(exc, SystemExit):
        return [(f"{type(exc).__name__} at {where(exc)}", str(exc)[:300].replace(directory, "<dir>"))]
    found = []
    if "Traceback (most recent call last)" in stdout + stderr:
        found.append(("traceback text in the output", ""))
    if result.exit_code not in (0, 2):
        found.append((f"exit status {result.exit_code}", stderr[-200:]))
    if result.exit_code == 2:
        found.extend(_check_error(stderr.replace(directory, "<dir>")))
        for name in step.absent:
            if Path(name.replace("{dir}", directory)).exists():
                found.append(("file written by a failed command", Path(name).name))
        if step.unchanged and _snapshot(step.unchanged.replace("{dir}", directory)) != before:
            found.append(("store changed by a failed command", ""))
    elif result.exit_code == 0 and step.json_out:
        problem = _strict_json(stdout)
        if problem:
            found.append((f"invalid JSON on stdout ({problem})", ""))
    elif result.exit_code == 0 and TEXT_INF.search(stdout):
        found.append(("Python inf/nan in text output", TEXT_INF.search(stdout).group(0)))
    return found


def run_case(case: Case) -> list[Violation]:
    """Write the case's files to a fresh directory, run its steps, return what went wrong."""
    runner = CliRunner()
    with tempfile.TemporaryDirectory(prefix="plev-fuzz-") as directory:
        for name, data in case.files.items():
            Path(directory, name).write_bytes(data)
        for step in case.steps:
            unchanged = step.unchanged.replace("{dir}", directory) if step.unchanged else None
            before = _snapshot(unchanged)
            result = runner.invoke(main, _args(step, directory), catch_exceptions=True)
            found = _check_step(step, result, directory, before)
            if found:
                return [(cause, f"step {' '.join(step.args[:3])}: {detail}") for cause, detail in found]
            if result.exit_code != 0 and step.stop_on_error:
                break
    return []


def case_to_json(case: Case) -> str:
    return json.dumps({
        "index": case.index, "kind": case.kind, "seed_file": case.seed_file, "mutations": case.mutations,
        "target": case.target, "files": {k: base64.b64encode(v).decode() for k, v in case.files.items()},
        "steps": [{"args": s.args, "json_out": s.json_out, "unchanged": s.unchanged, "absent": s.absent,
                   "stop_on_error": s.stop_on_error} for s in case.steps]})


def case_from_json(line: str) -> Case:
    d = json.loads(line)
    steps = tuple(Step(tuple(s["args"]), s["json_out"], s["unchanged"], tuple(s["absent"]), s["stop_on_error"])
                  for s in d["steps"])
    files = {k: base64.b64decode(v) for k, v in d["files"].items()}
    return Case(d["index"], d["kind"], d["seed_file"], tuple(d["mutations"]), files, steps, d["target"])


def serve(memory_mb: int) -> None:
    """The supervisor's protocol: a case per stdin line, ``{"violations": [...], "seconds": t}`` back."""
    if memory_mb:
        resource.setrlimit(resource.RLIMIT_AS, (memory_mb * 2**20, memory_mb * 2**20))
    faulthandler.enable(sys.stderr)
    for line in sys.stdin:
        sys.setrecursionlimit(FRESH_RECURSION_LIMIT)   # each case as in a fresh process
        start = time.perf_counter()
        violations = run_case(case_from_json(line))
        sys.stdout.write(json.dumps({"violations": violations, "seconds": time.perf_counter() - start}) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    serve(int(sys.argv[1]) if len(sys.argv) > 1 else 0)
