"""The experience store under contention and bad data (issue 11, table rows T1–T7 and the CSV rows),
the default store and the source precedence (issue 10.3)."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import platformdirs
import pytest
from click.testing import CliRunner

from plev_cli import paths
from plev_cli.cli import main
from plev_cli.errors import DataError
from plev_cli.evaluator.durations import store as txx
from plev_cli.evaluator.durations import storedb as storedb
from plev_cli.evaluator.durations.sources import (
    UNKNOWN,
    Estimate,
    LogRow,
    Removal,
    TxxStore,
    default_store_path,
    load_csv,
    load_table,
    lookup_table,
    prior_path,
)

REPO = Path(__file__).resolve().parent.parent
HEADER = "operator,arguments,start,end,outcome,run\n"
TORSO = ("!MOVE_TORSO", ("TORSODOWNPOSTURE",))
TUCK = ("!TUCK_ARMS", ("ARMTUCKEDPOSTURE", "ARMTUCKEDPOSTURE"))


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8", newline="")
    return path


def big_log(path: Path, rows: int, run: str) -> Path:
    """``rows`` successful torso moves of 19–19.6 s, all distinct events of run ``run``."""
    lines = [f"!MOVE_TORSO,TORSODOWNPOSTURE,{i * 100},{i * 100 + 19 + (i % 7) / 10},success,{run}\n"
             for i in range(rows)]
    return write(path, HEADER + "".join(lines))


def count_rows(store: Path) -> int:
    con = sqlite3.connect(store)
    try:
        return con.execute("SELECT count(*) FROM experience").fetchone()[0]
    finally:
        con.close()


def plev(*args: object, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    """The real CLI in a fresh process (the way concurrent users run it)."""
    return subprocess.run([sys.executable, "-c", "from plev_cli.cli import main; main()", *map(str, args)],
                          capture_output=True, text=True, cwd=REPO, env=env, timeout=300)


def cli(*args: object, env: dict[str, str] | None = None):
    return CliRunner().invoke(main, [str(a) for a in args], env=env)


# --------------------------------------------------------------------------- T1: infinite durations


def test_t1_infinite_duration_is_refused_at_its_cell(tmp_path):
    store = tmp_path / "s.sqlite"
    log = write(tmp_path / "log.csv", "operator,arguments,start,end,outcome\n!A,,-1e308,1e308,success\n")
    result = cli("txx", "import", log, "--store", store)
    # 1e308 - (-1e308) overflows to inf; "!A,,-1e308," is 11 characters: the end starts at column 12
    assert result.exit_code == 2
    assert result.stderr.startswith(f"{log}:2:12: end - start (1e308 - -1e308) is not a finite number")
    assert len(result.stderr.splitlines()) == 1 and not store.exists()
    with pytest.raises(DataError, match=r"^record:1:1: .*not a finite number of seconds"):
        TxxStore(store).record([LogRow("!A", (), start=-1e308, end=1e308)])
    assert not store.exists()


def test_t1_schema_refuses_an_infinite_duration_too(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    store.record([LogRow("!A", (), duration=1.0)])
    con = sqlite3.connect(store.path)
    with pytest.raises(sqlite3.IntegrityError):  # defence in depth: the CHECK constraint
        con.execute("UPDATE experience SET duration = 9e999")
    con.close()


# --------------------------------------------------------------------------- T3: hand-edited rows


@pytest.mark.parametrize("bad", ["NULL", "'twenty'", "9e999", "-4"])
def test_t3_hand_edited_row_is_one_line_naming_its_id(tmp_path, bad):
    store = tmp_path / "s.sqlite"
    TxxStore(store).record([LogRow(*TORSO, duration=d) for d in (19.0, 20.0, 21.0)])
    con = sqlite3.connect(store)
    con.execute("PRAGMA ignore_check_constraints = ON")  # what a hand edit with the sqlite3 shell can do
    con.execute(f"UPDATE experience SET duration = {bad} WHERE id = 2")
    con.commit()
    con.close()
    for argv in (["txx", "show"], ["txx", "show", "--format", "json"], ["txx", "export"]):
        result = cli(*argv, "--store", store)
        assert result.exit_code == 2, result.output
        assert result.stderr.startswith(f"{store}: row id 2: duration ")
        assert "plev txx remove --id 2" in result.stderr and len(result.stderr.splitlines()) == 1
    with pytest.raises(DataError, match="row id 2"):
        lookup_table(store, None)  # what evaluate reads
    assert cli("txx", "remove", "--id", 2, "--store", store).exit_code == 0
    shown = json.loads(cli("txx", "show", "--store", store, "--format", "json").stdout)
    # 19 and 21 remain: mean 20, population std 1, both within one std
    assert [(a["n"], a["mean"], a["std"]) for a in shown["actions"]] == [(2, 20, 1)]


# --------------------------------------------------------------------------- T2: contention


def test_t2_eight_concurrent_first_imports_all_succeed_and_add_up(tmp_path):
    store = tmp_path / "shared.sqlite"
    sizes = [3000 + 500 * i for i in range(8)]  # different logs, different sizes: 38,000 rows in all
    logs = [big_log(tmp_path / f"log{i}.csv", n, f"run{i}") for i, n in enumerate(sizes)]
    procs = [subprocess.Popen([sys.executable, "-c", "from plev_cli.cli import main; main()", "txx", "import",
                               str(log), "--store", str(store), "--format", "json"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO) for log in logs]
    results = [(p.wait(timeout=300), p.stdout.read(), p.stderr.read()) for p in procs]
    for p in procs:
        p.stdout.close()
        p.stderr.close()
    assert [(code, err) for code, _, err in results] == [
        (0, f"plev: wrote {store} (experience store, {n} new rows from {log})\n") for n, log in zip(sizes, logs)]
    assert sum(json.loads(out)["added"] for _, out, _ in results) == sum(sizes)
    assert count_rows(store) == sum(sizes)
    assert list(tmp_path.glob(".shared.sqlite.*")) == []  # no temporary file left behind


def test_t2_reads_during_imports_wait_instead_of_failing(tmp_path):
    store = tmp_path / "shared.sqlite"
    TxxStore(store).import_log(big_log(tmp_path / "seed.csv", 10, "seed"))
    logs = [big_log(tmp_path / f"log{i}.csv", 4000, f"run{i}") for i in range(6)]
    cmd = [sys.executable, "-c", "from plev_cli.cli import main; main()"]
    writers = [subprocess.Popen(cmd + ["txx", "import", str(log), "--store", str(store)], cwd=REPO,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for log in logs]
    readers = [subprocess.Popen(cmd + ["txx", "show", "--store", str(store), "--format", "json"], cwd=REPO,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    for p, log in zip(writers, logs):
        _, err = p.communicate(timeout=300)
        assert (p.returncode, err) == (0, f"plev: wrote {store} (experience store, 4000 new rows from {log})\n")
    for p in readers:
        _, err = p.communicate(timeout=300)
        assert (p.returncode, err) == (0, "")
    assert count_rows(store) == 10 + 6 * 4000


def _hold_write_lock(path: Path, seconds: float, ready: threading.Event) -> None:
    con = sqlite3.connect(path, isolation_level=None)
    con.execute("BEGIN IMMEDIATE")
    try:
        con.execute("INSERT INTO experience (operator, arguments, outcome, duration, source) "
                    "VALUES ('!HELD', '', 'success', 1.0, 'test')")
    finally:
        ready.set()   # a failed insert must not leave the test waiting
    time.sleep(seconds)
    con.execute("COMMIT")
    con.close()


def test_t2_a_held_lock_is_waited_for(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    store.record([LogRow(*TORSO, duration=19.0)])
    ready = threading.Event()
    holder = threading.Thread(target=_hold_write_lock, args=(store.path, 1.0, ready))
    holder.start()
    ready.wait()
    report = store.record([LogRow(*TUCK, duration=10.0)])  # waits for the holder's commit
    holder.join()
    assert report.added == 1 and count_rows(store.path) == 3


def test_t2_busy_is_never_reported_as_not_a_store(tmp_path, monkeypatch):
    store = TxxStore(tmp_path / "s.sqlite")
    store.record([LogRow(*TORSO, duration=19.0)])
    monkeypatch.setattr(txx, "BUSY_TIMEOUT", 0.05)
    monkeypatch.setattr(storedb, "BUSY_DEADLINE", 0.3)
    ready = threading.Event()
    holder = threading.Thread(target=_hold_write_lock, args=(store.path, 2.0, ready))
    holder.start()
    ready.wait()
    try:
        with pytest.raises(DataError) as err:
            store.record([LogRow(*TUCK, duration=10.0)])
    finally:
        holder.join()
    assert "stayed busy" in str(err.value) and "not a plev" not in str(err.value)
    assert count_rows(store.path) == 2  # the holder's row committed, ours not


def test_t2_store_from_before_wal_waits_for_a_reader_lock(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    store.record([LogRow(*TORSO, duration=19.0)])
    con = sqlite3.connect(store.path, isolation_level=None)
    con.execute("PRAGMA journal_mode = DELETE")  # a store made before WAL mode
    con.close()
    ready = threading.Event()

    def exclusive() -> None:
        holder = sqlite3.connect(store.path, isolation_level=None)
        holder.execute("BEGIN EXCLUSIVE")  # blocks readers too, in rollback-journal mode
        ready.set()
        time.sleep(0.8)
        holder.execute("COMMIT")
        holder.close()

    thread = threading.Thread(target=exclusive)
    thread.start()
    ready.wait()
    [stats] = store.stats()
    thread.join()
    assert stats.mean == 19
    store.record([LogRow(*TUCK, duration=10.0)])  # the next write switches the store to WAL
    check = sqlite3.connect(store.path)
    assert check.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    check.close()


# --------------------------------------------------------------------------- T7: killed imports

KILLABLE = """
import sys, time
from plev_cli.evaluator.durations import store as txx
real_insert = txx.insert
def insert_then_hang(con, batch, **how):
    counts = real_insert(con, batch, **how)
    print("inserted", flush=True)  # every row is in, the transaction not committed
    time.sleep(600)
    return counts
txx.insert = insert_then_hang
txx.TxxStore(sys.argv[1]).import_log(sys.argv[2])
"""


def _kill_mid_transaction(store: Path, log: Path) -> None:
    proc = subprocess.Popen([sys.executable, "-c", KILLABLE, str(store), str(log)], cwd=REPO,
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline() == "inserted\n"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    proc.stdout.close()


def test_t7_kill_during_a_first_import_leaves_no_store(tmp_path):
    store = tmp_path / "s.sqlite"
    log = big_log(tmp_path / "log.csv", 2000, "r1")
    _kill_mid_transaction(store, log)
    assert not store.exists()
    assert cli("txx", "show", "--store", store).exit_code == 2  # "no such TXX store", not an empty one
    assert TxxStore(store).import_log(log).added == 2000  # the next import works and cleans up
    assert sorted(p.name for p in tmp_path.iterdir()) == ["log.csv", "s.sqlite"]


def test_t7_kill_during_an_import_into_a_store_changes_nothing(tmp_path):
    store = tmp_path / "s.sqlite"
    TxxStore(store).import_log(big_log(tmp_path / "first.csv", 100, "r0"))
    _kill_mid_transaction(store, big_log(tmp_path / "second.csv", 2000, "r1"))
    assert count_rows(store) == 100
    [stats] = TxxStore(store).stats()
    assert stats.stored == 100


@pytest.mark.parametrize("delay", [0.3, 0.9, 1.8])
def test_t7_kill_at_any_moment_is_all_or_nothing(tmp_path, delay):
    store = tmp_path / "s.sqlite"
    log = big_log(tmp_path / "log.csv", 20000, "r1")
    proc = subprocess.Popen([sys.executable, "-c", "from plev_cli.cli import main; main()", "txx", "import",
                             str(log), "--store", str(store)], cwd=REPO,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(delay)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not store.exists() or count_rows(store) == 20000
    TxxStore(store).import_log(log)  # finishing the job afterwards gives exactly the log
    assert count_rows(store) == 20000


# --------------------------------------------------------------------------- logs from other executors


def test_log_without_outcome_imports_successes_and_says_so(tmp_path):
    store = tmp_path / "s.sqlite"
    log = write(tmp_path / "other.csv", "operator,arguments,duration\n!MOVE_TORSO,TORSODOWNPOSTURE,19\n"
                "!MOVE_TORSO,TORSODOWNPOSTURE,21\n")
    result = cli("txx", "import", log, "--store", store)
    assert result.exit_code == 0
    assert "2 rows, 2 new durations" in result.stdout
    assert f"{log}: note: no outcome column: all 2 rows imported as successes" in result.stderr
    as_json = json.loads(cli("txx", "import", log, "--store", store, "--format", "json").stdout)
    assert as_json["outcomes"]["success"] == 2 and "no outcome column" in as_json["notes"][0]
    assert TxxStore(store).table().get(*TORSO) == Estimate(20.0, 1.0, 2, "store")


def test_log_needs_some_timing(tmp_path):
    log = write(tmp_path / "log.csv", "operator,arguments,outcome\n!A,,success\n")
    with pytest.raises(DataError, match=r"log\.csv: missing column 'start' \(with 'end'\) or 'duration'"):
        TxxStore(tmp_path / "s.sqlite").import_log(log)


# --------------------------------------------------------------------------- CSV rows of the table


def test_unicode_line_separators_and_form_feed_stay_in_their_cell(tmp_path):
    # U+2028, U+0085 and form feed are line breaks to str.splitlines, but not to CSV: one record each
    log = write(tmp_path / "log.csv", HEADER + "!A,,0,1,success,run\u2028one\n!A,,0,2,success,run\x85two\n"
                "!A,,0,3,success,run\x0cthree\n!A,,0,-1,success,x\n")
    with pytest.raises(DataError) as err:
        TxxStore(tmp_path / "s.sqlite").import_log(log)
    # the bad row is the 4th record on line 5; "!A,,0," is 6 characters: the end is at column 7
    assert str(err.value) == f"{log}:5:7: end -1 is before start 0"
    write(log, log.read_text(encoding="utf-8").replace("0,-1", "0,4"))
    store = TxxStore(tmp_path / "s.sqlite")
    assert store.import_log(log).added == 4
    con = sqlite3.connect(store.path)
    runs = [r for (r,) in con.execute("SELECT run FROM experience ORDER BY id")]
    con.close()
    assert runs == ["run\u2028one", "run\x85two", "run\x0cthree", "x"]


def test_quoted_newline_is_valid_and_later_line_numbers_are_right(tmp_path):
    path = write(tmp_path / "d.csv", 'operator,arguments,mean,std,n\n"!MOVE_TORSO","TORSODOWNPOSTURE\n",19,,\r\n'
                 "!TUCK_ARMS,,10,,\n!BAD,,x,,\n")
    with pytest.raises(DataError) as err:
        load_csv(path)
    # record 1 spans lines 2–3, !TUCK_ARMS is line 4, !BAD line 5; "!BAD,," is 6 characters → column 7
    assert str(err.value) == f"{path}:5:7: mean 'x' is not a number"
    write(path, path.read_text(encoding="utf-8").replace("!BAD,,x,,\n", ""))
    assert load_csv(path).get(*TORSO).mean == 19


@pytest.mark.parametrize("body, line, col, words", [
    # a lone carriage return is not a line end: "!A,X" is 4 characters, the \r is the 5th
    ("!A,X\rY,1,,\n", 2, 5, "carriage return"),
    # an unclosed quote: the error points at the quote that opened the cell, line 3 column 4
    ("!A,,1,,\n!B,\"abc,1,,\n\n", 3, 4, "malformed CSV"),
    # a cell spanning two lines, then a bad cell on its second line: "TWO\"," is 5 characters → column 6
    ("!A,\"ONE\nTWO\",oops,,\n", 3, 6, "not a number"),
])
def test_csv_errors_point_at_the_right_place(tmp_path, body, line, col, words):
    path = write(tmp_path / "d.csv", "operator,arguments,mean,std,n\n" + body)
    with pytest.raises(DataError) as err:
        load_csv(path)
    assert str(err.value).startswith(f"{path}:{line}:{col}: ") and words in str(err.value)


# --------------------------------------------------------------------------- remove


def test_remove_by_action_run_and_id(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    store.record([LogRow(*TORSO, duration=19.0, run="a"), LogRow(*TORSO, duration=20.0, run="b"),
                  LogRow(*TUCK, duration=10.0, run="a"), LogRow(*TUCK, duration=11.0, run="b")])
    # ids 1..4 in that order.  Both kinds given: the torso row of run a only.
    result = cli("txx", "remove", "--action", "!move_torso torsodownposture", "--run", "a", "--store", store.path)
    assert (result.exit_code, result.stdout) == (0, f"1 rows removed from {store.path}\n")
    assert store.table().get(*TORSO).mean == 20
    assert cli("txx", "remove", "--run", "b", "--store", store.path, "--format", "json").stdout.count('"removed": 2')
    assert store.remove(Removal(ids=(3, 99))) == 1
    assert count_rows(store.path) == 0
    empty = cli("txx", "remove", "--store", store.path)
    assert empty.exit_code == 2 and "--id, --run or --action" in empty.output
    bad = cli("txx", "remove", "--action", "MOVE_TORSO", "--store", store.path)
    assert bad.exit_code == 2
    assert cli("txx", "remove", "--id", 1, "--store", tmp_path / "none.sqlite").exit_code == 2
    assert not (tmp_path / "none.sqlite").exists()


# --------------------------------------------------------------------------- the default store, the prior


def test_default_store_is_per_user_unless_plev_store(monkeypatch, tmp_path, private_store):
    assert default_store_path() == private_store  # conftest: tests never see the user's store
    assert str(private_store).startswith(str(Path(os.environ["PLEV_STORE"]).parent))
    monkeypatch.setenv("PLEV_STORE", str(tmp_path / "mine.sqlite"))
    assert default_store_path() == tmp_path / "mine.sqlite"
    monkeypatch.delenv("PLEV_STORE")
    assert default_store_path() == platformdirs.user_data_path("plev", appauthor=False) / "experience.sqlite"


def test_import_creates_the_default_store_and_its_directory(tmp_path, monkeypatch):
    target = tmp_path / "new" / "dir" / "experience.sqlite"
    monkeypatch.setenv("PLEV_STORE", str(target))
    log = write(tmp_path / "log.csv", HEADER + "!MOVE_TORSO,TORSODOWNPOSTURE,0,19,success,r\n")
    assert cli("txx", "import", log).exit_code == 0
    shown = cli("txx", "show")
    assert shown.stdout.splitlines()[0] == f"TXX store {target}"  # says which store it read


def test_lookup_table_precedence_and_sources(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    store.record([LogRow(*TORSO, duration=30.0)])
    thesis = prior_path(None)
    assert thesis == paths.DEFAULT_DURATIONS and prior_path("none") is None and prior_path("x.csv") == Path("x.csv")
    both = lookup_table(store.path, thesis)
    assert both.get(*TORSO) == Estimate(30.0, 0.0, 1, "store")  # the store wins
    assert both.get(*TUCK) == Estimate(10.7535128205, None, 0, "csv")  # thesis-results §1 fills the rest
    assert both.get("!MOVE_ARM_TO_SIDE", ("LEFTARM1",)) == UNKNOWN and UNKNOWN.source == "unknown"
    store_only = lookup_table(store.path, None)  # --durations none
    assert store_only.get(*TUCK) == UNKNOWN
    assert lookup_table(None, thesis).get(*TORSO).source == "csv"
    fresh = lookup_table(tmp_path / "not-yet.sqlite", thesis)  # a new user's default store: the prior alone
    assert fresh.get(*TORSO).source == "csv" and not (tmp_path / "not-yet.sqlite").exists()
    with pytest.raises(DataError, match="no such TXX store"):
        lookup_table(tmp_path / "typo.sqlite", thesis, require_store=True)
    assert len(load_table("none")) == 0 and load_table("NONE", store.path).get(*TUCK) == UNKNOWN
    with pytest.raises(ValueError):
        Estimate(1.0, None, 0, "estimated")  # the four sources are the only ones


# --------------------------------------------------------------------------- output


def test_show_fits_80_columns_without_losing_a_column(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    drive = ("!MOVE_BASE_PARAM", ("PREMANIPULATIONAREASOUTHTABLE4", "FAST", "PREMANIPULATIONAREAEASTCOUNTER1"))
    store.record([LogRow(*drive, duration=d) for d in (17.0, 18.0, 17.0, 18.0)] + [LogRow(*TORSO, duration=19.0)])
    result = cli("txx", "show", "--store", store.path, env={"COLUMNS": "80"})
    assert result.exit_code == 0
    title, *lines = result.stdout.splitlines()
    assert title == f"TXX store {store.path}"  # a path is printed whole, for copying
    assert max(len(line) for line in lines) <= 80
    # the drive's longest name (31) does not leave room for the boxed layout at 80: the borderless one
    header = next(line for line in lines if "action" in line)
    assert header.split() == ["action", "n", "mean", "std", "out", "window", "stored", "failed"]
    # the drive: 17, 18, 17, 18 → mean 17.5, every deviation 0.5, population std 0.5: all four kept
    row = next(line for line in lines if "!MOVE_BASE_PARAM" in line)
    assert row.split()[-7:] == ["4", "17.5", "0.5", "0", "4", "4", "0"]
    assert "PREMANIPULATIONAREAEASTCOUNTER1" in {w for ln in lines for w in ln.split()}  # whole, on a line


def test_exports_carry_no_float_noise(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    # 24.38 - 0.1 is 24.279999999999998 in binary floating point; the measurement is 24.28 s
    store.record([LogRow("!A", (), start=0.1, end=24.38)])
    assert store.table().get("!A", ()).mean == 24.38 - 0.1 != 24.28
    exported = cli("txx", "export", "--store", store.path).stdout
    assert exported.splitlines()[1] == "!A,,24.28,0,1"
    shown = json.loads(cli("txx", "show", "--store", store.path, "--format", "json").stdout)
    assert shown["actions"][0]["mean"] == 24.28


# --------------------------------------------------------------------------- a store of schema version 1

# Version 1's table as plev wrote it until 2026-12-20: a SHA-256 digest of each row's identity (hex) where
# version 2 has the identity's columns and `repeat`.  Its digests' values do not matter to version 2.
V1_TABLE = """CREATE TABLE experience (
    id INTEGER PRIMARY KEY AUTOINCREMENT, digest TEXT NOT NULL UNIQUE, operator TEXT NOT NULL,
    arguments TEXT NOT NULL, outcome TEXT NOT NULL, start REAL, "end" REAL, duration REAL, run TEXT,
    source TEXT NOT NULL)"""
V1_LOG = ("operator,arguments,start,end,outcome,duration,run\n!MOVE,A B,0,2,success,,r1\n!WAIT,,,,success,3,\n"
          "!WAIT,,,,success,3,\n!WAIT,,,,failure,,\n")


def _v1_store(path: Path) -> None:
    """The store version 1 made of V1_LOG: its two equal untimed rows were its 0th and 1st repeat."""
    con = sqlite3.connect(path)
    con.execute(V1_TABLE)
    con.execute("CREATE INDEX experience_action ON experience (operator, arguments, id)")   # as version 1 had it
    con.executemany('INSERT INTO experience (digest, operator, arguments, outcome, start, "end", duration, run, '
                    "source) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    [("d1", "!MOVE", "A B", "success", 0.0, 2.0, 2.0, "r1", "log.csv:2"),
                     ("d2", "!WAIT", "", "success", None, None, 3.0, None, "log.csv:3"),
                     ("d3", "!WAIT", "", "success", None, None, 3.0, None, "log.csv:4"),
                     ("d4", "!WAIT", "", "failure", None, None, None, None, "log.csv:5")])
    con.execute("PRAGMA user_version = 1")
    con.commit()
    con.close()


def test_a_version_1_store_is_read_as_it_is(tmp_path):
    store = tmp_path / "old.sqlite"
    _v1_store(store)
    before = store.read_bytes()
    stats = {s.operator: s for s in TxxStore(store).stats()}
    assert (stats["!MOVE"].stored, stats["!MOVE"].mean) == (1, 2.0)
    assert (stats["!WAIT"].stored, stats["!WAIT"].mean, dict(stats["!WAIT"].unsuccessful)["failure"]) == (2, 3.0, 1)
    assert store.read_bytes() == before   # reading never migrates


def test_a_version_1_store_is_migrated_by_its_next_write_keeping_every_identity(tmp_path):
    store = tmp_path / "old.sqlite"
    _v1_store(store)
    log = write(tmp_path / "log.csv", V1_LOG)
    assert TxxStore(store).import_log(log).added == 0   # the same log again: every row is known
    con = sqlite3.connect(store)
    assert con.execute("PRAGMA user_version").fetchone()[0] == 2
    assert con.execute("SELECT id, operator, repeat FROM experience ORDER BY id").fetchall() == \
        [(1, "!MOVE", 0), (2, "!WAIT", 0), (3, "!WAIT", 1), (4, "!WAIT", 0)]
    con.close()
    # a third equal untimed row is a new experience, a fourth timed copy is not
    more = write(tmp_path / "more.csv", V1_LOG + "!WAIT,,,,success,3,\n!MOVE,A B,0,2,success,,r1\n")
    report = TxxStore(store).import_log(more)
    assert (report.added, report.durations_added, report.duplicates) == (1, 1, 5)


def test_a_first_import_whose_log_repeats_a_row_keeps_it_once(tmp_path):
    """A new store's identity index is built after its rows are in; a log that repeats a timed row (the same
    run, action, outcome, start and end) stores it once, as an import into an existing store would."""
    log = write(tmp_path / "log.csv", "operator,arguments,start,end,outcome,run\n!A,X,0,2,success,r\n"
                "!A,X,0,2,success,r\n!B,,2,3,failure,r\n")
    store = tmp_path / "s.sqlite"
    report = TxxStore(store).import_log(log)
    assert (report.rows, report.added, report.durations_added, report.duplicates) == (3, 2, 1, 1)
    assert count_rows(store) == 2
    assert TxxStore(store).import_log(log).added == 0
