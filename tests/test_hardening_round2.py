"""One test per row of issue 20's table (hardening, second round), asserting what the issue's "What to
build" asks for: the one documented outcome of each input, never "0 or 2".

Every case runs ``plev`` as a fresh process with an address-space cap (``resource.setrlimit`` in
``preexec_fn``) and a timeout, so a regression fails in seconds instead of taking the suite down.
The rules (RULES.md, docs/fuzz.md): no traceback; a user's mistake is one line ``file:line:col: what``
or ``plev: error: what`` and exit status 2; a limit that ends planning with no plan is such a line.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import socket
import sqlite3
import stat
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PLEV = [sys.executable, "-c", "import sys; from plev_cli.cli import main; sys.exit(main(prog_name='plev'))"]
MEMORY_MB = 1024


@dataclass
class Run:
    code: int
    out: str
    err: str
    seconds: float


def _cap_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_MB * 2**20, MEMORY_MB * 2**20))


def plev(*args: str | Path, timeout: float = 60, cwd: Path | None = None, stdout: int | None = None,
         env: dict[str, str] | None = None, prefix: tuple[str, ...] = ()) -> Run:
    """``plev ARGS`` in a fresh process under a 1 GB address-space cap; killed after ``timeout``."""
    start = time.monotonic()
    proc = subprocess.run([*prefix, *PLEV, *map(str, args)], cwd=cwd, capture_output=stdout is None,
                          stdout=stdout, stderr=None if stdout is None else subprocess.PIPE,
                          stdin=subprocess.DEVNULL, timeout=timeout, preexec_fn=_cap_memory,
                          env={**os.environ, "PYTHONPATH": str(ROOT), **(env or {})})
    out = proc.stdout.decode("utf-8", "replace") if proc.stdout else ""
    return Run(proc.returncode, out, proc.stderr.decode("utf-8", "replace"), time.monotonic() - start)


def assert_error(run: Run, start: str, *, contains: str = "") -> None:
    """Exit 2 and exactly one stderr line starting with ``start``, with no traceback."""
    assert "Traceback" not in run.err, run.err
    assert run.code == 2, (run.code, run.err)
    lines = run.err.splitlines()
    assert len(lines) == 1, run.err
    assert lines[0].startswith(start), lines[0]
    assert contains in lines[0], lines[0]


def assert_ok(run: Run) -> None:
    assert "Traceback" not in run.err, run.err
    assert run.code == 0, (run.code, run.err)


# --------------------------------------------------------------------------- helpers' inputs

LOG = "operator,arguments,start,end,outcome,run\n!move,a b,0,1.5,success,r1\n!move,a b,2,4.5,success,r1\n"


def _store(tmp_path: Path, name: str = "st.sqlite") -> Path:
    (tmp_path / "log.csv").write_text(LOG)
    store = tmp_path / name
    assert_ok(plev("txx", "import", tmp_path / "log.csv", "--store", store))
    return store


# --------------------------------------------------------------------------- row 1: outputs

EXPORT = "operator,arguments,mean,std,n\n!MOVE,A B,2,0.5,2\n"   # (1.5 + 2.5) / 2 = 2, population std 0.5


def test_row1_export_to_a_device_writes_into_it_and_leaves_it_a_device(tmp_path):
    store = _store(tmp_path)
    before = os.stat("/dev/null")
    assert_ok(plev("txx", "export", "--store", store, "-o", "/dev/null"))
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev and after.st_ino == before.st_ino


def test_row1_a_full_device_is_one_line_and_stays_a_device(tmp_path):
    store = _store(tmp_path)
    run = plev("txx", "export", "--store", store, "-o", "/dev/full")
    assert_error(run, "/dev/full: cannot write: No space left on device")
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_row1_a_fifo_is_written_in_place_when_read_and_refused_when_not(tmp_path):
    store, fifo = _store(tmp_path), tmp_path / "out.fifo"
    os.mkfifo(fifo)
    assert_error(plev("txx", "export", "--store", store, "-o", fifo), f"{fifo}: cannot write: a FIFO that nobody reads")
    reader = subprocess.Popen(["cat", str(fifo)], stdout=subprocess.PIPE)
    time.sleep(0.3)   # cat opens the FIFO for reading
    assert_ok(plev("txx", "export", "--store", store, "-o", fifo))
    assert reader.communicate(timeout=10)[0].decode() == EXPORT
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_row1_a_symlink_is_followed_and_stays_a_link(tmp_path):
    store, target, link = _store(tmp_path), tmp_path / "real.csv", tmp_path / "link.csv"
    target.write_text("old\n")
    os.chmod(target, 0o640)
    link.symlink_to(target.name)
    assert_ok(plev("txx", "export", "--store", store, "-o", link))
    assert os.path.islink(link) and target.read_text() == EXPORT
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o640   # the replaced file's permissions are kept


def test_row1_a_socket_or_directory_is_refused(tmp_path):
    store, sock_path = _store(tmp_path), tmp_path / "s.sock"
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(sock_path))
    try:
        assert_error(plev("txx", "export", "--store", store, "-o", sock_path),
                     f"{sock_path}: cannot write: a socket, not a regular file")
        assert stat.S_ISSOCK(os.lstat(sock_path).st_mode)
    finally:
        sock.close()
    assert_error(plev("txx", "export", "--store", store, "-o", tmp_path), "plev: error: --out: ", contains="is a directory")


def test_row1_gantt_out_to_a_device_and_through_a_symlink(tmp_path):
    pytest.importorskip("matplotlib")
    link = tmp_path / "l.svg"
    link.symlink_to("t.svg")
    assert_ok(plev("gantt", "--problem", "door", "--out", link))
    assert os.path.islink(link) and (tmp_path / "t.svg").read_text().startswith("<?xml")
    dev = tmp_path / "null.svg"
    os.symlink("/dev/null", dev)   # a symlink to a device: the device is written, the link stays
    assert_ok(plev("gantt", "--problem", "door", "--out", dev))
    assert os.path.islink(dev) and stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_row1_store_behind_a_symlink_is_written_through_it(tmp_path):
    store = _store(tmp_path)
    link = tmp_path / "link.sqlite"
    link.symlink_to(store.name)
    (tmp_path / "log2.csv").write_text(LOG.replace("r1", "r2"))
    assert_ok(plev("txx", "import", tmp_path / "log2.csv", "--store", link))
    assert os.path.islink(link)
    with sqlite3.connect(store) as con:
        assert con.execute("SELECT count(*) FROM experience").fetchone()[0] == 4
    new_link = tmp_path / "new.sqlite"
    new_link.symlink_to("created.sqlite")   # a dangling link: the store is created at its target
    assert_ok(plev("txx", "import", tmp_path / "log.csv", "--store", new_link))
    assert os.path.islink(new_link) and (tmp_path / "created.sqlite").is_file()


# --------------------------------------------------------------------------- rows 2 and 3: one budget for Lisp work

def _helper_domain(tmp_path: Path, helpers: str, call: str = "(bomb)") -> Path:
    """A domain whose one method binds ``?v`` to ``call`` (line 4, column 16 is the assign's expression)."""
    path = tmp_path / "d.lisp"
    path.write_text(f"{helpers}\n(defdomain d (\n (:operator (!go ?x) () () ())\n (:method (g) ((assign ?v {call})) "
                    f"((!go ?v)))))\n(defproblem p d () ((g)))\n")
    return path


@pytest.mark.parametrize("body, message", [
    # 2^40 elements: stopped at 2^20 > 10^6 elements
    ("(let ((l (list 1 2))) (dotimes (i 40) (setq l (append l l))) (length l))",
     "append made a value of more than 1,000,000 elements as printed"),
    ('(let ((s "ab")) (dotimes (i 40) (setq s (concatenate (quote string) s s))) (length s))',
     "concatenate made a string of 1,048,576 characters, more than plev's limit of 1,000,000"),  # "ab" * 2^19
    # 30 levels of (list l l): 2^30 leaves as printed, though only 30 distinct conses
    ("(let ((l (list 1 2))) (dotimes (i 30) (setq l (list l l))) (prin1-to-string l))",
     "list made a value of more than 1,000,000 elements as printed"),
    ("(let ((l (list 1 2))) (dotimes (i 30) (setq l (list l l))) (remove-duplicates l :test (function equal)))",
     "list made a value of more than 1,000,000 elements as printed"),
])
def test_row2_data_that_doubles_is_stopped_by_the_size_budget(tmp_path, body, message):
    path = _helper_domain(tmp_path, f"(defun bomb () {body})")
    run = plev("find-plans", path, path, "--time-limit", "30", timeout=60)
    assert_error(run, f"{path}:4:16: ", contains=message)


def test_row2_a_sort_by_comparator_shares_one_budget(tmp_path):
    """200 candidates sort with >1,000 comparisons of 50,000 steps each: one shared budget of 100,000 steps
    ends it in the third comparison (it was a fresh budget per comparison: minutes)."""
    facts = " ".join(f"(n {i})" for i in range(200))
    path = tmp_path / "d.lisp"
    path.write_text(f"(defun slow (a b) (dotimes (i 50000) nil) (< a b))\n(defdomain d (\n (:operator (!go ?x) () () ())\n"
                    f" (:method (g) (:sort-by ?x #'slow (n ?x)) ((!go ?x)))))\n(defproblem p d ({facts}) ((g)))\n")
    run = plev("find-plans", path, path, "--time-limit", "30", timeout=60)
    assert_error(run, f"{path}:4:28: :sort-by comparator: Lisp evaluation took more than 100,000 steps")


def test_row2_the_time_limit_is_read_inside_each_evaluation(tmp_path):
    """Every expansion runs a 99,000-step helper (~0.05-0.3 s): the clock read every 1,024 steps ends the
    search within a fraction of a second of --time-limit 2 (it was read every 256 expansions: 20 s)."""
    path = tmp_path / "d.lisp"
    path.write_text("(defun burn (n) (dotimes (i 99000) nil) (+ n 1))\n(defdomain d (\n"
                    " (:operator (!go ?n ?v) () ((c ?n)) ((c ?v)))\n"
                    " (:method (g) ((c ?n) (assign ?v (burn ?n))) ((!go ?n ?v) (g)))))\n(defproblem p d ((c 0)) ((g)))\n")
    start = time.monotonic()
    run = plev("find-plans", path, path, "--time-limit", "2", "--depth-limit", "100000", timeout=60)
    assert_error(run, f"{path}:5:1: stopped at the time limit of 2.0 s after 0 plan(s)")
    assert time.monotonic() - start < 2 + 18   # the limit, plus a loaded machine's start-up (was 20.5 s of search)


@pytest.mark.parametrize("helpers, message", [
    ("(defun bomb () (let ((a nil)) (dotimes (i 2000) (setq a (list a))) (prin1-to-string a)))",
     "list made a list nested more than 200 levels deep, plev's limit"),
    ("(defun bomb () (let ((a nil)) (dotimes (i 2000) (setq a `(,a))) (equal a a)))",
     "a backquote made a list nested more than 200 levels deep, plev's limit"),
    ("(defparameter *q* '(eval *q*)) (defun bomb () (eval *q*))", "Lisp calls nested deeper than 1000 in eval"),
])
def test_row3_deep_data_is_a_positioned_depth_error(tmp_path, helpers, message):
    path = _helper_domain(tmp_path, helpers)
    assert_error(plev("find-plans", path, path, timeout=30), f"{path}:4:16: ", contains=message)


def test_row3_eval_of_a_self_evaluating_form_at_clause_level(tmp_path):
    path = _helper_domain(tmp_path, "(defparameter *q* '(eval *q*))", call="(eval *q*)")
    assert_error(plev("find-plans", path, path, timeout=30), f"{path}:4:16: ",
                 contains="Lisp calls nested deeper than 1000 in eval")


# --------------------------------------------------------------------------- rows 4 and 11: limits for every command that plans

LEFT_RECURSION = "(defdomain d ((:operator (!a) () () ()) (:method (g) () ((g) (!a)))))\n(defproblem p d () ((g)))\n"


@pytest.mark.parametrize("command", [("evaluate",), ("plan",), ("sensitivity", "--vary", "!a"), ("gantt",),
                                     ("show", "--plan", "1")])
def test_row4_every_planning_command_stops_at_its_time_limit(tmp_path, command):
    path = tmp_path / "lr.lisp"
    path.write_text(LEFT_RECURSION)
    run = plev(*command, "--domain", path, "--problem", path, "--time-limit", "0.5", timeout=60)
    assert_error(run, "plev: error: stopped at the time limit of 0.5 s (--time-limit)")
    assert run.seconds < 0.5 + 25   # the limit, plus start-up on a loaded machine (unbounded before: > 40 s)


def test_row4_the_plan_limit_ends_the_enumeration_and_says_so():
    run = plev("plan", "--problem", "door", "--plan-limit", "3", "--format", "json")
    assert_ok(run)
    assert run.err.strip() == "plev: note: stopped after 3 plan(s) (--plan-limit); the choice is among those, the " \
                              "list may be incomplete"
    assert json.loads(run.out)["decompositions"] == 3   # door has 54; the first 3 are evaluated


def test_row4_the_default_time_limit_is_stated_in_the_help():
    run = plev("evaluate", "--help")
    assert_ok(run)
    assert "Default: 60 s (a domain that runs away ends there" in " ".join(run.out.split())


def test_row8_loading_a_million_facts_stops_at_the_time_limit(tmp_path):
    path = tmp_path / "big.lisp"
    with open(path, "w") as f:
        f.write("(defdomain d ((:operator (!a) () () ()) (:method (g) () ((!a)))))\n(defproblem p d (")
        f.writelines(f"(fact-{i % 97} obj-{i} place-{i % 1013})\n" for i in range(1_000_000))
        f.write(") ((g)))\n")
    run = plev("find-plans", path, path, "--time-limit", "3", timeout=60)
    assert_error(run, "plev: error: stopped at the time limit of 3 s (--time-limit)")
    assert run.seconds < 3 + 1 + 25   # the limit, the loading grace, start-up under load (was > 60 s)


@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "-1", "0", "NaN"])
@pytest.mark.parametrize("command", ["evaluate", "find-plans"])
def test_row11_nan_inf_and_negative_limits_are_refused(tmp_path, value, command):
    path = tmp_path / "lr.lisp"
    path.write_text(LEFT_RECURSION)
    args = ("find-plans", path, path) if command == "find-plans" else ("evaluate", "--domain", path, "--problem", path)
    run = plev(*args, f"--time-limit={value}", timeout=30)
    assert_error(run, f"plev: error: --time-limit: {value} is not a finite number of seconds greater than 0")


# --------------------------------------------------------------------------- row 5: the two domain tracebacks

def test_row5_imply_over_a_bagof_of_unbound_values_is_a_positioned_error(tmp_path):
    """``(bagof ?x (s) ?l)``: ?x does not occur in (s), so ?l is a list of an unbound variable; imply's
    condition then has an unbound variable (it was an AttributeError)."""
    path = tmp_path / "d.lisp"
    path.write_text("(defdomain d ((:operator (!go) () () ()) (:method (g) ((bagof ?x (s) ?l) (imply (n ?l) (s))) "
                    "((!go)))))\n(defproblem p d ((s) (n 2)) ((g)))\n")
    assert_error(plev("find-plans", path, path), f"{path}:1:74: imply: the condition has an unbound variable")


def test_row5_a_loop_sum_beyond_single_float_range_is_a_positioned_error(tmp_path):
    """3.4e38 + 3.4e38 = 6.8e38 > the largest single float (3.40282e38): SHOP3 signals a floating-point
    overflow; plev says so at the expression (it was a bare ArithmeticError)."""
    path = _helper_domain(tmp_path, "", call="(loop repeat 2 sum 3.4e38)")
    assert_error(plev("find-plans", path, path),
                 f"{path}:4:16: loop: sum of 3.4e38 and 3.4e38: the result is beyond single-float range")


# --------------------------------------------------------------------------- row 6: the command line and the environment

def test_row6_a_path_component_over_255_characters_is_one_line(tmp_path):
    long_name = "a" * 300 + ".lisp"
    run = plev("find-plans", long_name, "x.lisp", cwd=tmp_path)
    assert_error(run, f"plev: error: {long_name[:200]}", contains="File name too long")


def test_row6_a_problem_of_120000_characters_is_one_capped_line(tmp_path):
    run = plev("evaluate", "--problem", "b" * 120_000, cwd=tmp_path)
    assert_error(run, "plev: error: ", contains="characters left out")
    assert len(run.err) < 1_100


def test_row6_execute_dt_nan_is_refused():
    assert_error(plev("execute", "--dt", "nan"), "plev: error: --dt: nan is not a finite number")


def test_row6_stdout_on_dev_full_is_one_line():
    with open("/dev/full", "w") as full:
        run = plev("problems", stdout=full.fileno())
    assert_error(run, "plev: error: cannot write the output: No space left on device")


def test_row6_stdout_closed_is_one_line():
    run = plev("problems", prefix=("sh", "-c", 'exec "$@" >&-', "sh"))
    assert_error(run, "plev: error: cannot write the output: standard output is closed")


def test_row6_a_broken_pipe_ends_quietly_with_the_sigpipe_status():
    read_end, write_end = os.pipe()
    os.close(read_end)   # the reader is gone before plev writes: every write is EPIPE
    try:
        run = plev("problems", stdout=write_end)
    finally:
        os.close(write_end)
    assert (run.code, run.err) == (128 + 13, "")


def test_row6_an_extension_that_fails_when_called_is_one_line(tmp_path):
    path = tmp_path / "lr.lisp"
    path.write_text(LEFT_RECURSION)
    assert_error(plev("find-plans", path, path, "--extensions", "os:system"),
                 "plev: error: Invalid value for --extensions: os:system: calling it with the registry failed: TypeError")


# --------------------------------------------------------------------------- row 7: special files as inputs

DEVICE = "a character device, not a regular file: plev reads only files and FIFOs"


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_row7_a_device_as_domain_csv_or_log_is_refused_before_reading(tmp_path, device):
    assert_error(plev("find-plans", device, device, timeout=30), f"{device}: {DEVICE}")
    assert_error(plev("evaluate", "--durations", device, timeout=30), f"{device}: {DEVICE}")
    assert_error(plev("txx", "import", device, "--store", tmp_path / "s.sqlite", timeout=30), f"{device}: {DEVICE}")
    assert not (tmp_path / "s.sqlite").exists()


def test_row7_a_fifo_that_never_ends_is_read_up_to_the_size_cap(tmp_path):
    fifo = tmp_path / "d.fifo"
    os.mkfifo(fifo)
    writer = subprocess.Popen(["sh", "-c", f"yes '(a)' > '{fifo}'"], stderr=subprocess.DEVNULL)
    try:
        run = plev("find-plans", fifo, fifo, timeout=60)
    finally:
        writer.kill()
        writer.wait()
    assert_error(run, f"{fifo}: larger than plev's limit of 128 MiB for one input file")


def test_row7_a_fifo_holding_a_domain_is_read(tmp_path):
    fifo, source = tmp_path / "d.fifo", ROOT / "shop2_domains" / "basic.lisp"
    os.mkfifo(fifo)
    writer = subprocess.Popen(["sh", "-c", f"cat '{source}' > '{fifo}'"])
    run = plev("find-plans", fifo, source, timeout=60)
    writer.wait(timeout=10)
    assert_ok(run)
    assert "Plans:" in run.out


# --------------------------------------------------------------------------- row 12: the small ones

def test_row12_expt_of_600_digits_is_computed_and_of_1001_refused(tmp_path):
    path = _helper_domain(tmp_path, "(defun bomb () (length (prin1-to-string (expt 10 600))))")
    run = plev("find-plans", path, path)
    assert_ok(run)
    assert "((!GO 601) 1.0)" in run.out   # 10^600 prints as a 1 and 600 zeros
    path = _helper_domain(tmp_path, "(defun bomb () (expt 10 1000))")   # 1,001 digits, over docs/lisp.md's 1,000
    assert_error(plev("find-plans", path, path), f"{path}:4:16: (EXPT 10 1000): ", contains="more than 1000 digits")


@pytest.mark.parametrize("name", ["car", "+", "mapcar"])
def test_row12_a_defun_of_a_common_lisp_function_is_refused_at_its_name(tmp_path, name):
    path = _helper_domain(tmp_path, f"(defun {name} (x) 7) (defun bomb () 1)")
    assert_error(plev("find-plans", path, path),
                 f"{path}:1:8: defun {name}: {name} is a Common Lisp function, which a domain file cannot redefine")


def test_row12_control_characters_in_a_symbol_are_escaped_in_text_output(tmp_path):
    path = tmp_path / "d.lisp"
    path.write_text("(defdomain d ((:operator (!go\x1b[31m\x07) () () ()) (:method (g) () ((!go\x1b[31m\x07)))))\n"
                    "(defproblem p d () ((g)))\n")
    run = plev("find-plans", path, path)
    assert_ok(run)
    assert "\x1b" not in run.out and "\x07" not in run.out
    assert "((!GO\\x1b[31M\\x07) 1.0)" in run.out


@pytest.mark.parametrize("cell, message", [
    ("１２", "2:6: mean '１２' is not a number (digits are ASCII 0-9)"),   # full-width 12
    ("1\x002", "2:7: a NUL character in a cell"),
])
def test_row12_nul_and_full_width_digits_in_csv_cells_are_refused(tmp_path, cell, message):
    path = tmp_path / "d.csv"
    path.write_text(f"operator,arguments,mean,std,n\n!A,X,{cell},0,1\n", encoding="utf-8")
    assert_error(plev("evaluate", "--durations", path), f"{path}:{message}")


# --------------------------------------------------------------------------- rows 9 and 10: the store

def _digest(path: Path) -> bytes:
    return path.read_bytes()


def test_row9_a_foreign_sqlite_file_is_refused_and_left_byte_for_byte(tmp_path):
    other = tmp_path / "other.sqlite"
    with sqlite3.connect(other) as con:
        con.execute("CREATE TABLE t (x)")
    before, listing = _digest(other), sorted(os.listdir(tmp_path))
    (tmp_path / "log.csv").write_text(LOG)
    run = plev("txx", "import", tmp_path / "log.csv", "--store", other)
    assert_error(run, f"{other}: not a plev TXX store (schema version 0, expected 2)")
    assert _digest(other) == before   # journal mode unchanged (it was switched to WAL)
    assert sorted(os.listdir(tmp_path)) == sorted(listing + ["log.csv"])   # no -journal, -wal, -shm


def test_row9_a_text_file_as_store_is_refused_unchanged(tmp_path):
    text = tmp_path / "notes.txt"
    text.write_text("my notes\n")
    (tmp_path / "log.csv").write_text(LOG)
    assert_error(plev("txx", "import", tmp_path / "log.csv", "--store", text),
                 f"{text}: not a plev TXX store (not an SQLite database)")
    assert text.read_text() == "my notes\n" and sorted(os.listdir(tmp_path)) == ["log.csv", "notes.txt"]


def test_row9_dev_null_as_store_is_refused_and_leaves_nothing_in_dev(tmp_path):
    (tmp_path / "log.csv").write_text(LOG)
    assert_error(plev("txx", "import", tmp_path / "log.csv", "--store", "/dev/null"),
                 "/dev/null: not a plev TXX store (not a regular file)")
    assert not os.path.exists("/dev/null-journal") and stat.S_ISCHR(os.stat("/dev/null").st_mode)


def _read_only_mount(source: Path, target: Path) -> tuple[str, ...]:
    """A command prefix running plev in a mount namespace where ``target`` is ``source`` mounted read-only
    (skips the test where that cannot be done)."""
    if shutil.which("unshare") is None:
        pytest.skip("no unshare")
    target.mkdir()
    probe = subprocess.run(["unshare", "-m", "sh", "-c", f"mount --bind '{source}' '{target}' && "
                            f"mount -o remount,bind,ro '{target}' && ! touch '{target}/x' 2>/dev/null"],
                           capture_output=True)
    if probe.returncode != 0:
        pytest.skip("cannot make a read-only bind mount here")
    return ("unshare", "-m", "sh", "-c", f"mount --bind '{source}' '{target}' && mount -o remount,bind,ro '{target}' "
            f"&& exec \"$@\"", "sh")


def test_row10_a_store_on_read_only_media_is_readable(tmp_path):
    media = tmp_path / "media"
    media.mkdir()
    _store(media)
    before = sorted(os.listdir(media))
    prefix = _read_only_mount(media, tmp_path / "ro")
    store = tmp_path / "ro" / "st.sqlite"
    run = plev("txx", "show", "--store", store, "--format", "json", prefix=prefix)
    assert_ok(run)
    action = json.loads(run.out)["actions"][0]
    assert (action["op"], action["stored"], action["mean"]) == ("!MOVE", 2, 2)   # (1.5 + 2.5) / 2
    run = plev("txx", "export", "--store", store, prefix=prefix)
    assert_ok(run)
    assert run.out == EXPORT
    assert_ok(plev("evaluate", "--problem", "door", "--store", store, prefix=prefix))
    assert sorted(os.listdir(media)) == before
