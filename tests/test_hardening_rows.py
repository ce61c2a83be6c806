"""One test per row of issue 11's two tables (D1–D14, the two unnamed search rows, T1, T2, T3, T7
and the two CSV/log rows), asserting what the issue asks for, not what the code does today.

Every case runs ``plev`` in a process of its own: deep nesting must not take the test process down
with it, and the time- and memory-heavy rows (D10, D13, D14, the runaway search, T2) run with a
timeout and an address-space limit, so a regression fails in seconds instead of hanging the suite.
The process is a fork of the test process, which has imported plev once: a fresh interpreter spends
some 0.4 s of CPU starting plev and importing what a command needs, ~110 times in this file.  T2 and T7 start real ``plev``
processes (concurrent first imports, kill -9).

The rules the rows share (BRIEF.md, issue 11 "What to build"): no traceback, exit status 0 or 2;
an error is one line ``file:line:col: message`` (or ``plev: error: message``); output is strict
JSON (no ``Infinity``/``NaN``) and text never prints Python's ``inf``/``nan``; nothing is written
on error.  Where a row allowed either a result or an error, each test asserts the one outcome plev
documents: the reader's nesting limit of 200 levels and the number bounds (1000 digits, a finite
single float) of docs/lisp.md, the effect rules of docs/lisp.md ("SHOP3's leniency"), the bound of
10^9 s on durations and the refusal of hand-edited store rows of docs/txx.md."""

from __future__ import annotations

import json
import os
import re
import resource
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import pytest

from plev_cli.cli import main

PLEV = [sys.executable, "-c", "import sys; from plev_cli.cli import main; sys.exit(main())"]
# file:line:col, or the file alone where nothing in it has a position (a TXX store, a database)
LOCATED = re.compile(r"^(?P<file>.+?)(?::(?P<line>\d+):(?P<col>\d+))?: \S")
PY_FLOAT = re.compile(r"(?<![\w.!?-])-?(?:inf|nan)(?:\.0)?(?![\w.-])")   # Lisp symbols print upper case
MEMORY_MB = 1024   # address space for one plev run, beyond what the forked test process already maps
FRESH_RECURSION_LIMIT = sys.getrecursionlimit()   # what a new interpreter starts with


@dataclass
class Run:
    code: int
    out: str
    err: str
    seconds: float  # wall clock: what a time limit is about
    cpu: float = 0.0  # the process's user + system time: how much work it did, whatever the machine's load


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_MB * 2**20, MEMORY_MB * 2**20))


def _mapped_bytes() -> int:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[0]) * resource.getpagesize()


def _run_forked(args: list[str], cwd: Path | None, out: int, err: int) -> None:
    """In the forked child: plev's ``main`` with stdout/stderr on the given files, then exit."""
    code = 1
    try:
        os.dup2(out, 1)
        os.dup2(err, 2)
        sys.stdin = open(os.devnull)
        sys.stdout = open(1, "w", encoding="utf-8", closefd=False)
        sys.stderr = open(2, "w", encoding="utf-8", closefd=False)
        if cwd is not None:
            os.chdir(cwd)
        limit = _mapped_bytes() + MEMORY_MB * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        sys.setrecursionlimit(FRESH_RECURSION_LIMIT)
        main(args, prog_name="plev")
        code = 0
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    except BaseException:   # what an uncaught exception does to a real process
        traceback.print_exc()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


def plev(*args: str | Path, timeout: float = 60, cwd: Path | None = None) -> Run:
    """Run plev in a forked process with a memory limit; fail the test if it outlives ``timeout``."""
    start = time.monotonic()
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            _run_forked([str(a) for a in args], cwd, out.fileno(), err.fileno())
        while (done := os.wait4(pid, os.WNOHANG))[0] == 0:
            if time.monotonic() - start > timeout:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                pytest.fail(f"plev {' '.join(map(str, args))} still running after {timeout} s")
            time.sleep(0.005)
        seconds = time.monotonic() - start
        texts = []
        for f in (out, err):
            f.seek(0)
            texts.append(f.read().decode("utf-8", errors="replace"))
    status = done[1]
    code = os.WEXITSTATUS(status) if os.WIFEXITED(status) else -os.WTERMSIG(status)
    return Run(code, texts[0], texts[1], seconds, done[2].ru_utime + done[2].ru_stime)


def assert_clean(run: Run) -> None:
    """No traceback, exit 0 or 2, and on 2 exactly one located line."""
    assert "Traceback" not in run.err, "traceback: " + " | ".join(run.err.strip().splitlines()[-2:])
    assert run.code in (0, 2), (run.code, run.err[-2000:])
    if run.code == 2:
        lines = run.err.strip().splitlines()
        assert len(lines) == 1, run.err[-2000:]
        assert LOCATED.match(lines[0]) or lines[0].startswith("plev: error: "), lines[0]


def assert_error_at(run: Run, path: Path, line: int | None = None) -> re.Match:
    """Exit 2 with one line ``path:line:col: message``."""
    assert_clean(run)
    assert run.code == 2, (run.code, run.out[-500:])
    match = LOCATED.match(run.err.strip())
    assert match and match.group("file") == str(path), run.err
    if line is not None:
        assert match.group("line") and int(match.group("line")) == line, run.err
    return match


def assert_valid_output(run: Run, fmt: str) -> None:
    """Exit 0 output: strict JSON, or text without Python's inf/nan."""
    if run.code != 0:
        return
    if fmt == "json":
        def refuse(name: str):
            raise AssertionError(f"non-JSON number {name} in {run.out[:300]}")
        json.loads(run.out, parse_constant=refuse, parse_int=str)
    else:
        assert not PY_FLOAT.search(run.out), run.out[:500]


def lisp_file(tmp_path: Path, body: str, state: str = "", tasks: str = "((g))", name: str = "d.lisp") -> Path:
    """A domain and its problem in one file."""
    path = tmp_path / name
    path.write_text(f"(defdomain d (\n{body}\n))\n(defproblem p d ({state}) {tasks})\n")
    return path


def find_plans(path: Path, *options: str, timeout: float = 60) -> Run:
    return plev("-q", "find-plans", path, path, *options, timeout=timeout)


OP_A = "(:operator (!a) () () ())"


# ---------------------------------------------------------------------------------- reader, compiler


@pytest.mark.parametrize("depth", [487, 100_000])
@pytest.mark.parametrize("style", ["list", "quote"])
def test_d1_deeply_nested_fact_or_quote_chain(tmp_path, depth, style):
    """D1: nesting of 100,000 levels reads (explicit stacks) or stops at a documented limit with a
    located error; never a RecursionError.  docs/lisp.md: forms nest at most 200 levels in a file, a
    quote being one level ('x is (quote x)), so both depths stop at the fact, on line 4."""
    nested = "(" * depth + "a" + ")" * depth if style == "list" else "'" * depth + "a"
    path = lisp_file(tmp_path, f"{OP_A} (:method (g) () ((!a)))", state=f"(p {nested})")
    match = assert_error_at(find_plans(path), path, line=4)
    assert "nested deeper than 200 levels" in match.string


@pytest.mark.parametrize("depth", [328, 100_000])
def test_d2_deep_and_chain_in_a_precondition(tmp_path, depth):
    """D2: ``(and (and … (q)))`` is just ``(q)``: the plan, or a located nesting-limit error; both
    depths are beyond the reader's 200 levels (docs/lisp.md), so the error, in the method on line 2."""
    chain = "(and " * depth + "(q)" + ")" * depth
    path = lisp_file(tmp_path, f"{OP_A} (:method (g) ({chain}) ((!a)))", state="(q)")
    match = assert_error_at(find_plans(path), path, line=2)
    assert "nested deeper than 200 levels" in match.string


@pytest.mark.parametrize("depth", [329, 100_000])
def test_d3_deeply_nested_bad_effect_is_a_located_error(tmp_path, depth):
    """D3: an add list entry that is not an atom, nested deeply: the error message itself must not
    recurse (the message names the place, not the whole expression)."""
    deep = "(" * depth + "p" + ")" * depth
    path = lisp_file(tmp_path, f"(:operator (!a) () () ({deep})) (:method (g) () ((!a)))")
    assert_error_at(find_plans(path), path)


@pytest.mark.parametrize("comparator, values", [
    ("#'<", "(v 1) (v b) (v 2)"),      # mixed numbers and symbols: (sort '(1 b 2) #'<) is a type error in Lisp
    ("?cmp", "(v 1) (v 3) (v 2)"),     # an unbound comparator
    ("#'car", "(v 1) (v 3) (v 2)"),    # CAR takes one argument, a comparator gets two
], ids=["mixed", "unbound", "car"])
def test_d4_bad_sort_by_is_a_located_error(tmp_path, comparator, values):
    body = f"(:operator (!a ?x) () () ()) (:method (g) (:sort-by ?x {comparator} ((v ?x))) ((!a ?x)))"
    path = lisp_file(tmp_path, body, state=values)
    assert_error_at(find_plans(path), path)


def test_d5_string_as_branch_label(tmp_path):
    """D5: a string where a branch label (a symbol) may stand: a plan or a located error, no TypeError.
    plev reads the string as the branch's label (as tests/test_lisp_cli.py's D5 case), so the method has
    one branch, precondition () and task list ((!a)): the plan (!A), with no warning of a missing task list."""
    path = lisp_file(tmp_path, f'{OP_A} (:method (g) "label" () ((!a)))')
    run = plev("find-plans", path, path)
    assert_clean(run)
    assert run.code == 0 and "((!A) 1.0)" in run.out and run.err == "", (run.out, run.err)


@pytest.mark.parametrize("body, tasks", [
    ("(:operator (!a ?x) () () (?x)) (:method (g) () ((!a nil)))", "((g))"),   # effect ?x bound to NIL
    ("(:operator (!a) () () ((:protection ()))) (:method (g) () ((!a)))", "((g))"),
], ids=["variable-bound-to-nil", "empty-protection"])
def test_d6_degenerate_effects(tmp_path, body, tasks):
    """D6: an effect that is NIL, or a protection without an atom, loads (docs/lisp.md, SHOP3's leniency)
    and is a located error when the operator is applied, in the operator on line 2, in either format."""
    path = lisp_file(tmp_path, body, tasks=tasks)
    for fmt in ("text", "json"):
        run = find_plans(path, "--format", fmt)
        assert_error_at(run, path, line=2)
        assert run.out == ""


# ---------------------------------------------------------------------------------- arithmetic


def _cost_domain(tmp_path: Path, cost: str) -> Path:
    return lisp_file(tmp_path, f"(:operator (!a) () () () {cost}) (:method (g) () ((!a)))")


@pytest.mark.parametrize("fmt", ["text", "json"])
@pytest.mark.parametrize("where", ["step", "cost"])
def test_d7_float_above_single_precision(tmp_path, where, fmt):
    """D7: 1e39 > most-positive-single-float (3.4028235e38): an error or an infinity by a documented
    rule, but never ``inf.0`` in text or ``Infinity`` in JSON.  docs/lisp.md: the reader refuses a
    literal beyond single precision, so a located error at the literal (the task on line 4, the cost on
    line 2)."""
    if where == "step":
        path = lisp_file(tmp_path, "(:operator (!a ?x) () () ())", tasks="((!a 1e39))")
    else:
        path = _cost_domain(tmp_path, "1e39")
    match = assert_error_at(find_plans(path, "--format", fmt), path, line=4 if where == "step" else 2)
    assert "1E39 is beyond single precision" in match.string


@pytest.mark.parametrize("cost", ["(expt 2.0 5000)", "(float (expt 10 400))", "(sqrt (expt 10 400))"])
@pytest.mark.parametrize("fmt", ["text", "json"])
def test_d8_float_overflow_in_a_cost(tmp_path, cost, fmt):
    """D8: 2.0^5000 and 10^400 as a float exceed every float format: no OverflowError, but the documented
    bound (docs/lisp.md: a float must stay finite), a located error at the operator whose cost it is."""
    path = _cost_domain(tmp_path, cost)
    match = assert_error_at(find_plans(path, "--format", fmt), path, line=2)
    assert "cost of !a" in match.string


@pytest.mark.parametrize("fmt", ["text", "json"])
def test_d9_huge_integer_cost(tmp_path, fmt):
    """D9, first half: 10^5000 (5001 digits) as a cost: a located error beyond the documented bound,
    or the exact integer; never Python's int→str ValueError.  The bound is 1000 digits (docs/lisp.md)."""
    path = _cost_domain(tmp_path, "(expt 10 5000)")
    match = assert_error_at(find_plans(path, "--format", fmt), path, line=2)
    assert "more than 1000 digits" in match.string


def test_d9_huge_integer_literal_is_not_read_as_infinity(tmp_path):
    """D9, second half: a 5000-digit literal is an integer (Lisp reads it as a bignum), not ``inf``; the
    reader refuses it beyond plev's documented bound of 1000 digits (docs/lisp.md), at the literal."""
    literal = "7" * 5000
    path = _cost_domain(tmp_path, literal)
    match = assert_error_at(find_plans(path, "--format", "json"), path, line=2)
    assert "more than 1000 digits" in match.string


def test_d10_time_limit_holds_inside_arithmetic(tmp_path):
    """D10: 10^100000000 takes minutes to compute; --time-limit 2 (or the size bound) must stop it
    within seconds (20 s of CPU).  The size bound (1000 digits, docs/lisp.md)
    stops it first: a located error at the operator."""
    path = _cost_domain(tmp_path, "(expt 10 100000000)")
    run = find_plans(path, "--time-limit", "2", timeout=40)
    match = assert_error_at(run, path, line=2)
    assert "more than 1000 digits" in match.string
    assert run.cpu < 20, run.cpu


@pytest.mark.parametrize("fmt", ["text", "json"])
@pytest.mark.parametrize("factor, message", [
    ("1e200", "the float 1E200 is beyond single precision"),   # a single float (docs/lisp.md): refused as read
    ("1d200", "the result is not a finite float"),             # a double: the product overflows when evaluated
], ids=["single", "double"])
def test_d11_float_product_overflowing_to_infinity(tmp_path, fmt, factor, message):
    """D11: 1e200 * 1e200 overflows a double: never ``Infinity`` in JSON (not JSON) nor ``inf`` in text,
    but the documented bound (docs/lisp.md: a float must stay finite), a located error in line 2."""
    path = _cost_domain(tmp_path, f"(* {factor} {factor})")
    match = assert_error_at(find_plans(path, "--format", fmt), path, line=2)
    assert message in match.string


# ---------------------------------------------------------------------------------- messages


@pytest.mark.parametrize("line", [100, 1234])
def test_d12_error_location_is_printed_verbatim(tmp_path, line):
    """D12: ``:100:`` and ``:1234:`` are emoji codes to rich; the location must print as digits."""
    path = tmp_path / "e.lisp"
    path.write_text("\n" * (line - 1) + "(defdomain d (()\n")   # unbalanced: the error is on ``line``
    run = plev("find-plans", path, path)
    assert_error_at(run, path, line)
    assert f"{path}:{line}:" in run.err


# ---------------------------------------------------------------------------------- limits


def test_d13_left_recursion_stops_in_seconds_and_bounded_memory(tmp_path):
    """D13: ``(g) → (g) (!a)`` never makes progress. Default limits only: it must end within seconds
    (20 s of CPU, which a busy machine does not inflate) in 1 GB of address space, with no plan: exit 2, one located line."""
    path = lisp_file(tmp_path, f"{OP_A} (:method (g) () ((g) (!a)))")
    run = find_plans(path, timeout=60)
    assert_error_at(run, path)
    assert run.cpu < 20, run.cpu   # CPU seconds: the load of a shared machine does not count


def _binary_domain(tmp_path: Path, choices: int) -> Path:
    """``choices`` tasks of two alternatives each (two methods: SHOP tries both; the branches of one
    method would be if-then-else): 2**choices plans."""
    body = "(:operator (!l ?i) () () ()) (:operator (!r ?i) () () ()) (:method (c ?i) () ((!l ?i))) (:method (c ?i) () ((!r ?i)))"
    tasks = "(" + " ".join(f"(c {i})" for i in range(choices)) + ")"
    return lisp_file(tmp_path, body, tasks=tasks)


def test_d14_all_plans_of_a_huge_space_has_a_default_limit(tmp_path):
    """D14: 2**20 plans with --which all and no option: a documented default plan limit, the JSON says
    the list is incomplete (a ``limit`` field), in bounded memory and time."""
    path = _binary_domain(tmp_path, 20)
    run = find_plans(path, "--which", "all", "--format", "json", timeout=180)
    assert_clean(run)
    assert run.code == 0
    out = json.loads(run.out)
    assert out["plan_count"] < 2**20 and out["plan_count"] == len(out["plans"])
    assert out.get("limit"), sorted(out)


def test_d14_time_limit_covers_formatting(tmp_path):
    """D14: --time-limit 8 bounds the whole command, search and printing: at most 10 s more (start-up
    on a busy machine). Today the JSON for the plans found in 8 s takes about 20 s more to print."""
    path = _binary_domain(tmp_path, 20)
    run = find_plans(path, "--which", "all", "--time-limit", "8", "--format", "json", timeout=180)
    assert_clean(run)
    assert_valid_output(run, "json")
    assert run.seconds < 18, run.seconds


def _runaway_domain(tmp_path: Path) -> Path:
    """Two branching recursive methods (SHOP tries both methods of a task, unlike the branches of
    one method): every decomposition leaves a (g) behind, so no plan exists and the tree is infinite."""
    body = ("(:operator (!a) () () ()) (:operator (!b) () () ()) "
            "(:method (g) () ((!a) (g))) (:method (g) () ((!b) (g)))")
    return lisp_file(tmp_path, body)


def test_runaway_branching_recursion_stops_within_default_limits(tmp_path):
    """Unnamed row 1: no options, no plan: the default limits end the search in seconds (30 s of CPU,
    which a busy machine does not inflate) and bounded memory; no plan is exit 2 with one located line."""
    path = _runaway_domain(tmp_path)
    run = find_plans(path, timeout=60)
    assert_error_at(run, path)
    assert run.cpu < 30, run.cpu


def test_runaway_outcome_under_time_limit_is_deterministic(tmp_path):
    """Unnamed row 1: whichever limit ends it (here the time limit, whatever its value), a search that
    found no plan is exit 2 with one located line, every time: never exit 0 with an empty list."""
    path = _runaway_domain(tmp_path)
    for seconds in ("0.5", "1", "2"):
        run = find_plans(path, "--time-limit", seconds, "--format", "json", timeout=60)
        assert_error_at(run, path)


def test_depth_limit_message_names_the_real_limit(tmp_path):
    """Unnamed row 2: ``(:- (loop ?x) ((loop ?x)))`` is stopped with a message naming a limit of N nested
    goals; an axiom chain whose proof nests 0.9·N goals (well inside the limit) must then be provable.
    Each link of ``(reach ?x) <- (next ?x ?y) (reach ?y)`` nests three goals in the prover's
    continuation order (the ``next`` fact, the ``reach`` call, the axiom's body it opens), so the chain
    has 0.9·N / 3 links."""
    looping = lisp_file(tmp_path, f"(:- (loop ?x) ((loop ?x))) {OP_A} (:method (g) ((loop a)) ((!a)))", name="l.lisp")
    run = find_plans(looping, timeout=120)
    assert_error_at(run, looping)
    numbers = [int(n) for n in re.findall(r"\b\d{3,}\b", run.err.split(": ", 1)[1])]
    assert numbers, run.err
    depth = int(max(numbers) * 0.9) // 3
    facts = " ".join(f"(next {i} {i + 1})" for i in range(depth)) + f" (end {depth})"
    chain = (f"(:- (reach ?x) ((end ?x))) (:- (reach ?x) ((next ?x ?y) (reach ?y))) {OP_A} "
             f"(:method (g) ((reach 0)) ((!a)))")
    run = find_plans(lisp_file(tmp_path, chain, state=facts, name="chain.lisp"), timeout=300)
    assert_clean(run)
    assert run.code == 0 and "(!A)" in run.out, (run.err, max(numbers))


# ---------------------------------------------------------------------------------- the store


LOG_HEADER = "operator,arguments,start,end,outcome,duration,run\n"


def _store_rows(store: Path) -> list[tuple]:
    con = sqlite3.connect(store)
    try:
        return con.execute("SELECT id, duration FROM experience ORDER BY id").fetchall()
    finally:
        con.close()


def _show_total(store: Path) -> int:
    run = plev("-q", "txx", "show", "--store", store, "--format", "json")
    assert run.code == 0, run.err
    return sum(a["stored"] + sum(a["unsuccessful"].values()) for a in json.loads(run.out)["actions"])


def test_t1_infinite_duration_is_refused_on_import(tmp_path):
    """T1: end − start = 1e308 − (−1e308) overflows to inf: refused at the row (log:2:…), nothing stored."""
    log, store = tmp_path / "log.csv", tmp_path / "exp.sqlite"
    log.write_text(LOG_HEADER + "!MOVE_TORSO,TORSODOWNPOSTURE,-1e308,1e308,success,,r1\n")
    assert_error_at(plev("-q", "txx", "import", log, "--store", store), log, line=2)
    assert not store.exists()


def _log(path: Path, rows: int, run: str) -> Path:
    """``rows`` successful timed rows of one run (different runs: different experiences)."""
    lines = [f"!ACT{i % 7},ARG{i % 5},{i}.0,{i}.5,success,,{run}" for i in range(rows)]
    path.write_text(LOG_HEADER + "\n".join(lines) + "\n")
    return path


def test_t2_concurrent_imports_all_succeed_and_add_up(tmp_path):
    """T2: 8 processes import 8 different logs into one store at once: all exit 0, and the store holds
    exactly the sum of their rows; a ``txx show`` during the imports waits instead of failing.
    20,000 rows each (the issue used 60,000) keeps it within a minute on 2 cores."""
    rows, store = 20_000, tmp_path / "exp.sqlite"
    logs = [_log(tmp_path / f"log{k}.csv", rows, f"run{k}") for k in range(8)]
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    procs = [subprocess.Popen(PLEV + ["-q", "txx", "import", str(log), "--store", str(store)], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for log in logs]
    deadline = time.monotonic() + 240
    while not store.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert store.exists(), [p.poll() for p in procs]
    running = sum(p.poll() is None for p in procs)
    reader = plev("-q", "txx", "show", "--store", store, "--format", "json", timeout=240)
    results = [p.communicate(timeout=240) + (p.returncode,) for p in procs]
    failures = [(code, err.strip()) for _, err, code in results if code != 0]
    assert not failures, failures
    assert running >= 1, "every import had ended before the store appeared: the reader did not run during one"
    assert reader.code == 0, reader.err
    assert _show_total(store) == 8 * rows


@pytest.mark.parametrize("value", [None, "abc", float("inf")], ids=["null", "text", "9e999"])
def test_t3_hand_edited_bad_duration_is_skipped_or_reported(tmp_path, value):
    """T3: a row whose duration is NULL, text or 9e999 (SQLite's +inf): every reader skips it or stops
    with one line naming the row id (exit 2); ``txx remove --id`` then deletes it.  docs/txx.md
    ("Validation on the way out"): ``show``, ``export`` and every evaluation stop, exit 2, with one line
    ``exp.sqlite: row id N: …`` that names ``plev txx remove --id N``."""
    store = tmp_path / "exp.sqlite"
    assert plev("-q", "txx", "import", _log(tmp_path / "log.csv", 3, "r1"), "--store", store).code == 0
    bad_id = _store_rows(store)[1][0]
    con = sqlite3.connect(store)
    # the store's schema refuses such values itself; a hand edit with another tool may not check
    con.execute("PRAGMA ignore_check_constraints = ON")
    con.execute("UPDATE experience SET duration = ? WHERE id = ?", (value, bad_id))
    con.commit()
    con.close()
    for command in (("txx", "show"), ("txx", "show", "--format", "json"), ("txx", "export"),
                    ("evaluate", "--domain", "shop2_domains/basic.lisp", "--problem", "shop2_domains/basic.lisp")):
        run = plev("-q", *command, "--store", store, cwd=Path(__file__).resolve().parent.parent)
        match = assert_error_at(run, store)  # a store has no lines: the file alone
        assert f"row id {bad_id}:" in match.string and f"plev txx remove --id {bad_id}" in match.string, run.err
        assert run.out == "", run.out[:500]
    removed = plev("-q", "txx", "remove", "--id", str(bad_id), "--store", store)
    assert removed.code == 0, removed.err
    assert plev("-q", "txx", "show", "--store", store).code == 0


@pytest.mark.parametrize("delay", [0.0, 0.05, 0.3])
def test_t7_kill_during_first_import_leaves_all_or_nothing(tmp_path, delay):
    """T7: kill -9 a first import ``delay`` s after it starts writing: afterwards either no store
    exists, or it holds every row of the log (all or nothing) and reads cleanly."""
    rows, store = 50_000, tmp_path / "store" / "exp.sqlite"
    store.parent.mkdir()
    log = _log(tmp_path / "log.csv", rows, "r1")
    proc = subprocess.Popen(PLEV + ["-q", "txx", "import", str(log), "--store", str(store)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while not any(store.parent.iterdir()) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    time.sleep(delay)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    if store.exists():
        assert _show_total(store) == rows
    else:
        run = plev("-q", "txx", "show", "--store", store)   # a missing store: one clean error line
        assert_clean(run)
        assert run.code == 2


@pytest.mark.parametrize("separator", ["\u2028", "\u0085", "\x0c"], ids=["U+2028", "U+0085", "form-feed"])
def test_csv_unicode_line_separators_stay_inside_a_cell(tmp_path, separator):
    """Store row 1: only \\n and \\r\\n end a CSV line. A run name holding U+2028, U+0085 or a form feed
    is one cell: the log has 2 rows, and an error on the third line is reported at line 3."""
    log, store = tmp_path / "log.csv", tmp_path / "exp.sqlite"
    log.write_text(LOG_HEADER + f"!A,X,0,1,success,,run{separator}one\n!B,Y,1,2,success,,r\n", encoding="utf-8")
    run = plev("-q", "txx", "import", log, "--store", store, "--format", "json")
    assert run.code == 0, run.err
    assert json.loads(run.out)["rows"] == 2
    bad = tmp_path / "bad.csv"
    bad.write_text(LOG_HEADER + f"!A,X,0,1,success,,run{separator}one\n!B,Y,1,2,exploded,,r\n", encoding="utf-8")
    assert_error_at(plev("-q", "txx", "import", bad, "--store", store), bad, line=3)


def test_csv_quoted_newline_is_one_field(tmp_path):
    """Store row 1: a quoted field with a newline is valid CSV (RFC 4180): one row; the row after it
    starts on physical line 4 and an error there says line 4."""
    log, store = tmp_path / "log.csv", tmp_path / "exp.sqlite"
    log.write_text(LOG_HEADER + '!A,X,0,1,success,,"run\none"\n!B,Y,1,2,success,,r\n')
    run = plev("-q", "txx", "import", log, "--store", store, "--format", "json")
    assert run.code == 0, run.err
    assert json.loads(run.out)["rows"] == 2
    bad = tmp_path / "bad.csv"
    bad.write_text(LOG_HEADER + '!A,X,0,1,success,,"run\none"\n!B,Y,1,2,exploded,,r\n')
    assert_error_at(plev("-q", "txx", "import", bad, "--store", store), bad, line=4)


def test_log_without_outcome_column_imports_every_row_as_success(tmp_path):
    """Store row 2: other executors log only completed actions, without ``outcome``: every row is a
    success, and plev says so (one note, not silence)."""
    log, store = tmp_path / "log.csv", tmp_path / "exp.sqlite"
    log.write_text("operator,arguments,start,end\n!A,X,0,1.5\n!B,,2,4\n")
    run = plev("txx", "import", log, "--store", store, "--format", "json")
    assert run.code == 0, run.err
    report = json.loads(run.out)
    assert report["rows"] == 2 and report["durations_added"] == 2
    assert "outcome" in run.err


# ---------------------------------------------------------------------------------- found by make fuzz
# Not rows of the tables: causes the long fuzz run (docs/fuzz.md) found on the same rules.

PANTRY = Path(__file__).resolve().parent / "fuzz" / "seeds" / "pantry.lisp"


def test_fuzz_markup_in_an_action_name_is_printed_verbatim(tmp_path):
    """``txx show`` renders a rich table: an argument ``[/]`` (or ``[bold]``) from a log must print as
    typed, not be read as markup (today: MarkupError)."""
    log, store = tmp_path / "log.csv", tmp_path / "exp.sqlite"
    log.write_text("operator,arguments,start,end,outcome\n!W,[/],0,1,success\n!W,[bold]x,0,2,success\n")
    assert plev("-q", "txx", "import", log, "--store", store).code == 0
    run = plev("-q", "txx", "show", "--store", store)
    assert_clean(run)
    # arguments are stored upper case
    assert run.code == 0 and "[/]" in run.out and "[BOLD]X" in run.out, run.out


@pytest.mark.parametrize("rows", [
    "!WALK,HALL KITCHEN,12.5,1e308,8\n",                                  # std 1e308: its square overflows
    "!WALK,HALL KITCHEN,1e308,,\n!WALK,KITCHEN PANTRY,1e308,,\n",          # two means whose sum overflows
], ids=["std-squared", "sum-of-means"])
@pytest.mark.parametrize("fmt", ["text", "json"])
def test_fuzz_finite_but_huge_durations(tmp_path, rows, fmt):
    """Durations that are finite but whose sums or squares overflow a double: a located error (a
    documented bound on durations) or valid output.  docs/txx.md bounds a CSV's durations at 10^9 s, so
    the first row's 1e308 is refused there (line 2), before anything is evaluated."""
    csv = tmp_path / "d.csv"
    csv.write_text("operator,arguments,mean,std,n\n" + rows)
    run = plev("-q", "evaluate", "--domain", PANTRY, "--problem", PANTRY, "--durations", csv, "--format", fmt)
    assert_error_at(run, csv, line=2)
    assert run.out == ""


def test_fuzz_control_characters_in_an_error_are_escaped(tmp_path):
    """Issue item 4: an error quoting a NUL (or ESC, U+2028) from the input prints it escaped, so the
    one line stays one line on any terminal."""
    path = lisp_file(tmp_path, "(:operator (!a) \x00 () ()) (:method (g) () ((!a)))")
    run = find_plans(path)
    assert_error_at(run, path)
    assert not re.search(r"[\x00-\x08\x0b-\x1f\x7f\u2028\u2029]", run.err.rstrip("\n")), repr(run.err)


@pytest.mark.parametrize("fmt", ["text", "json"])
def test_fuzz_a_float_cost_plus_a_huge_integer_cost_is_an_error_at_the_operator(tmp_path, fmt):
    """make fuzz, case 1412 of seed 0: 1.5 + 10**400 overflows a float; the plan's total cost is then an
    error located at the operator whose cost made it overflow (line 3 of the file), not OverflowError."""
    path = lisp_file(tmp_path, "(:operator (!a) () () () 1.5)\n(:operator (!b) () () () (expt 10 400))\n"
                               "(:method (g) () ((!a) (!b)))")
    assert_error_at(find_plans(path, "--format", fmt), path, line=3)


def test_fuzz_a_variable_called_as_a_function_that_the_clause_never_binds(tmp_path):
    """make fuzz, case 9741 of seed 0: a cost ``(?i (* 0.5 2))`` whose ?i occurs nowhere else is an
    unbound variable when the cost is evaluated (SHOP3's substitution finds no value), not IndexError."""
    path = lisp_file(tmp_path, "(:operator (!walk ?from ?to) () () () (?i (* 0.5 2)))\n(:method (g) () ((!walk a b)))")
    match = assert_error_at(find_plans(path), path)
    assert "?I is unbound" in match.string
