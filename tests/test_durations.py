"""Durations: the thesis table, the CSV format, Algorithm 1 and the TXX store (thesis chapter 4)."""

from __future__ import annotations

import io
import re
import sqlite3
from pathlib import Path

import pytest
from conftest import SHARED

from plev_cli import paths
from plev_cli.errors import DataError
from plev_cli.evaluator.durations.sources import (
    UNKNOWN,
    WINDOW,
    DurationTable,
    Estimate,
    LogRow,
    TxxStore,
    algorithm1,
    export_csv,
    load_csv,
    load_table,
)

RESULTS = SHARED / "reference" / "thesis-results.md"
THESIS_CSV = paths.DEFAULT_DURATIONS


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


# --------------------------------------------------------------------------- durations/thesis.csv


def results_section1() -> dict[tuple[str, tuple[str, ...]], float]:
    """Parse thesis-results.md §1 in place: the single-action table and the MOVE_BASE_PARAM grid."""
    text = RESULTS.read_text(encoding="utf-8")
    section = text.split("## 1.", 1)[1].split("## 2.", 1)[0]
    expected = {}
    for action, mean in re.findall(r"^\| `([^`]+)` \| ([0-9.]+) \|$", section, re.M):
        op, *args = action.split()
        expected[(op, tuple(args))] = float(mean)
    for origin, to, slow, fast in re.findall(r"^\| (\w+) → (\w+) \| ([0-9.]+) \| ([0-9.]+) \|$", section, re.M):
        # !MOVE_BASE_PARAM ?to ?speed ?origin: the origin is the third argument
        expected[("!MOVE_BASE_PARAM", (to, "SLOW", origin))] = float(slow)
        expected[("!MOVE_BASE_PARAM", (to, "FAST", origin))] = float(fast)
    return expected


@pytest.mark.skipif(not RESULTS.exists(), reason="thesis-results.md not available")
def test_thesis_csv_holds_exactly_the_section1_values():
    expected = results_section1()
    assert len(expected) == 9 + 2 * 10  # nine single actions, ten origin→to pairs at two speeds
    table = load_csv(THESIS_CSV)
    assert {k: e.mean for k, e in table.items()} == expected
    assert all(e.std is None and e.n == 0 and e.source == "csv" for _, e in table.items())


def test_thesis_csv_values_typed_from_the_thesis():
    table = load_csv(THESIS_CSV)
    # Listing 6.1 / thesis-results §1-§2
    fast = table.get("!MOVE_BASE_PARAM", ("PREMANIPULATIONAREASOUTHTABLE4", "FAST", "PREMANIPULATIONAREAEASTCOUNTER1"))
    assert fast == Estimate(17.5291590909, None, 0, "csv")
    assert table.get("!MOVE_ARMS_TO_CARRYPOSTURE", ()).mean == 13.5361914894
    assert table.get("!PICK_FROM_TRAY", ("PEPPERMILL", "RIGHTARM1")).mean == 22.0
    # keys are case-insensitive on the way in, numbers as printed
    assert table.get("!tuck_arms", ["armtuckedposture", "ArmTuckedPosture"]).mean == 10.7535128205
    # Listing 6.1's plan B: 11.6365 + 19.0144878049 = 30.6509878049; + 10.7535128205 = 41.4045006254;
    # + 17.5291590909 = 58.9336597163 → the header's "(58.9)"
    b = [("!MOVE_BASE_BLIND", ("PREMANIPULATIONAREAEASTCOUNTER1", "MANIPULATIONAREAEASTCOUNTER1")),
         ("!MOVE_TORSO", ("TORSODOWNPOSTURE",)), ("!TUCK_ARMS", ("ARMTUCKEDPOSTURE", "ARMTUCKEDPOSTURE")),
         ("!MOVE_BASE_PARAM", ("PREMANIPULATIONAREASOUTHTABLE4", "FAST", "PREMANIPULATIONAREAEASTCOUNTER1"))]
    assert sum(table.get(op, args).mean for op, args in b) == pytest.approx(58.9336597163, abs=1e-9)


def test_unknown_action_costs_zero_and_is_flagged():
    table = load_csv(THESIS_CSV)
    est = table.get("!MOVE_ARM_TO_SIDE", ("LEFTARM1",))  # the thesis prints no left-arm durations (§7)
    assert est == Estimate(0.0, None, 0, "unknown") == UNKNOWN
    assert not est.known
    assert table.get("!MOVE_ARM_TO_SIDE", ("RIGHTARM1",)).known


def test_table_is_immutable():
    table = DurationTable({("!A", ("X",)): Estimate(1.0, None, 0, "csv")})
    with pytest.raises(TypeError):
        table.entries[("!B", ())] = UNKNOWN
    with pytest.raises(AttributeError):
        table.entries = {}


# --------------------------------------------------------------------------- CSV validation

HEADER = "operator,arguments,mean,std,n\n"


@pytest.mark.parametrize("body, line, col, words", [
    # "!MOVE_TORSO," is 12 characters, "TORSODOWNPOSTURE," 17 more: the mean starts at column 30,
    # "1," ends at 31, so an empty std is at column 32 and n at 33
    (HEADER + "!MOVE_TORSO,TORSODOWNPOSTURE,abc,,\n", 2, 30, "not a number"),
    (HEADER + "!MOVE_TORSO,TORSODOWNPOSTURE,1,,\n!MOVE_TORSO,TORSOUPPOSTURE,-2.5,,\n", 3, 28, "negative"),
    (HEADER + "!MOVE_TORSO,TORSODOWNPOSTURE,1,,2.5\n", 2, 33, "whole number"),
    (HEADER + "!MOVE_TORSO,TORSODOWNPOSTURE,1,,-3\n", 2, 33, "negative"),
    (HEADER + "!MOVE_TORSO,TORSODOWNPOSTURE,1,-0.5,\n", 2, 32, "negative"),
    (HEADER + "!MOVE_TORSO,TORSODOWNPOSTURE,nan,,\n", 2, 30, "finite"),
    (HEADER + "!MOVE_TORSO,TORSODOWNPOSTURE,,,\n", 2, 30, "empty"),
    (HEADER + "MOVE_TORSO,TORSODOWNPOSTURE,1,,\n", 2, 1, "primitive operator"),
    (HEADER + "!MOVE_TORSO,TORSODOWNPOSTURE,1,\n", 2, 32, "expected 5 columns"),
    (HEADER + "!A,,1,,\n!a,,2,,\n", 3, 1, "already given on line 2"),
    ("operator,args,mean,std,n\n", 1, 10, "unknown column 'args'"),
    # "operator,arguments,mean,std,n," is 30 characters: the second 'mean' starts at column 31
    ("operator,arguments,mean,std,n,mean\n", 1, 31, "column 'mean' appears twice (first at column 20)"),
])
def test_bad_durations_csv_reports_file_line_col(tmp_path, body, line, col, words):
    path = write(tmp_path / "d.csv", body)
    with pytest.raises(DataError) as err:
        load_csv(path)
    assert str(err.value).startswith(f"{path}:{line}:{col}: ")
    assert words in str(err.value)


@pytest.mark.parametrize("body, message", [
    ("operator,arguments,mean,n\n!A,,1,\n", "missing column 'std'; the header must be operator,arguments,mean,std,n"),
    ("", "empty file; expected the header operator,arguments,mean,std,n"),
])
def test_a_missing_column_is_an_error_about_the_file_without_a_position(tmp_path, body, message):
    """No cell holds a column that is not there: the error names the file only (errors.Loc with line 0)."""
    path = write(tmp_path / "d.csv", body)
    with pytest.raises(DataError) as err:
        load_csv(path)
    assert str(err.value) == f"{path}: {message}"


def test_missing_durations_file(tmp_path):
    with pytest.raises(DataError, match=r"nope\.csv: no such file"):
        load_csv(tmp_path / "nope.csv")


def test_quoted_fields_and_blank_lines(tmp_path):
    path = write(tmp_path / "d.csv", HEADER + '"!MOVE_TORSO","torsoDownPosture",19.5,0.25,7\n\n')
    assert load_csv(path).get("!MOVE_TORSO", ("TORSODOWNPOSTURE",)) == Estimate(19.5, 0.25, 7, "csv")


# --------------------------------------------------------------------------- Algorithm 1


def test_algorithm1_drops_the_outlier():
    # [10, 10, 10, 10, 20]: mean 60/5 = 12; deviations -2 -2 -2 -2 +8; squares sum 4·4 + 64 = 80;
    # population std sqrt(80/5) = 4.  |20 - 12| = 8 > 4 is dropped, |10 - 12| = 2 <= 4 kept.
    f = algorithm1([10, 10, 10, 10, 20])
    assert f.kept == (10, 10, 10, 10) and f.dropped == (20,)
    assert (f.mean, f.std) == (10, 0)


def test_algorithm1_uses_the_population_std():
    # [10, 16, 28]: mean 54/3 = 18; deviations -8, -2, +10; squares 64 + 4 + 100 = 168.
    # population std sqrt(168/3) = sqrt(56) = 7.48: 8 and 10 exceed it, only 16 stays → mean 16, std 0.
    # (The sample std sqrt(168/2) = sqrt(84) = 9.17 would keep 10 too: mean (10+16)/2 = 13.)
    f = algorithm1([10, 16, 28])
    assert f.kept == (16,) and f.mean == 16 and f.std == 0


def test_algorithm1_keeps_a_duration_exactly_one_std_away():
    # [2, 4, 4, 4, 5, 5, 7, 9]: mean 40/8 = 5; squared deviations 9+1+1+1+0+0+4+16 = 32; std sqrt(32/8) = 2.
    # |7 - 5| = 2 <= 2 stays (the thesis keeps |d - mean| <= deviation); 2 (3 away) and 9 (4 away) go.
    # Kept 4 4 4 5 5 7: mean 29/6; squared deviations 3·(5/6)² + 2·(1/6)² + (13/6)² = 246/36;
    # std sqrt(246/36/6) = sqrt(41)/6.
    f = algorithm1([2, 4, 4, 4, 5, 5, 7, 9])
    assert f.dropped == (2, 9)
    assert f.mean == pytest.approx(29 / 6)
    assert f.std == pytest.approx(41 ** 0.5 / 6)


def test_algorithm1_single_and_equal_values():
    assert (algorithm1([7.5]).mean, algorithm1([7.5]).std) == (7.5, 0)
    f = algorithm1([0.1, 0.1, 0.1])  # float sums must not turn equal values into "outliers"
    assert f.kept == (0.1, 0.1, 0.1) and f.std == 0


# --------------------------------------------------------------------------- the TXX store

LOG_HEADER = "operator,arguments,start,end,outcome\n"


def store_rows(path: Path) -> list[tuple]:
    con = sqlite3.connect(path)
    try:
        return con.execute("SELECT * FROM experience ORDER BY id").fetchall()
    finally:
        con.close()


def test_window_is_the_50_newest_by_import_order(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    old = "".join(f"!MOVE_TORSO,TORSODOWNPOSTURE,{i * 100},{i * 100 + 30},success\n" for i in range(30))
    new = "".join(f"!MOVE_TORSO,TORSODOWNPOSTURE,{i * 100},{i * 100 + 20},success\n" for i in range(40))
    store.import_log(write(tmp_path / "old.csv", "operator,arguments,start,end,outcome,run\n"
                           + old.replace("success\n", "success,r1\n")))
    store.import_log(write(tmp_path / "new.csv", "operator,arguments,start,end,outcome,run\n"
                           + new.replace("success\n", "success,r2\n")))
    # window = the 40 new 20 s durations + the last 10 of the 30 old 30 s ones (50 in all).
    # mean (40·20 + 10·30)/50 = 22; squared deviations 40·4 + 10·64 = 800; std sqrt(800/50) = 4.
    # |30 - 22| = 8 > 4: the ten 30 s go; |20 - 22| = 2 <= 4: the forty 20 s stay → mean 20, std 0.
    [s] = store.stats()
    assert (s.stored, s.window, s.kept, s.filtered) == (70, WINDOW, 40, 10)
    assert (s.mean, s.std) == (20, 0)
    assert store.table().get("!MOVE_TORSO", ("TORSODOWNPOSTURE",)) == Estimate(20.0, 0.0, 40, "store")


def test_window_drops_older_durations_entirely(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    store.record([LogRow("!TUCK_ARMS", ("X",), duration=1000.0, run=f"old{i}") for i in range(10)])
    store.record([LogRow("!TUCK_ARMS", ("X",), duration=10.0 + 2 * (i % 2), run="new") for i in range(50)])
    # the newest 50 alternate 10 and 12: mean 11, every deviation 1, std 1 → all kept.
    [s] = store.stats()
    assert (s.stored, s.window, s.kept, s.filtered, s.mean, s.std) == (60, 50, 50, 0, 11, 1)


def test_keys_use_all_arguments(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    store.record([LogRow("!MOVE_ARM_TO_SIDE", ("LEFTARM1",), duration=5.0),
                  LogRow("!MOVE_ARM_TO_SIDE", ("RIGHTARM1",), duration=9.0)])
    table = store.table()
    assert table.get("!MOVE_ARM_TO_SIDE", ("LEFTARM1",)).mean == 5
    assert table.get("!MOVE_ARM_TO_SIDE", ("RIGHTARM1",)).mean == 9
    assert table.get("!MOVE_ARM_TO_SIDE", ()) == UNKNOWN  # unknown to the store → 0, flagged


def test_reimport_adds_nothing(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    log = write(tmp_path / "log.csv", "operator,arguments,start,end,outcome,duration\n"
                "!MOVE_TORSO,TORSOUPPOSTURE,0,21,success,\n"
                "!MOVE_TORSO,TORSOUPPOSTURE,,,success,22\n"
                "!MOVE_TORSO,TORSOUPPOSTURE,,,success,22\n"  # two executions that took 22 s each
                "!MOVE_TORSO,TORSOUPPOSTURE,30,31,collision,\n")
    first = store.import_log(log)
    assert (first.rows, first.added, first.durations_added, first.duplicates) == (4, 4, 3, 0)
    assert dict(first.outcomes) == {"success": 3, "failure": 0, "collision": 1, "precondition": 0}
    before = store_rows(store.path)
    second = store.import_log(log)
    assert (second.added, second.duplicates) == (0, 4)
    copy = write(tmp_path / "copy-of-log.csv", log.read_text())  # same content under another name
    assert store.import_log(copy).added == 0
    assert store_rows(store.path) == before
    [s] = store.stats()
    # durations 21, 22, 22: mean 65/3; deviations -2/3, 1/3, 1/3; std sqrt((4/9 + 1/9 + 1/9)/3) = sqrt(2)/3 ≈ 0.47
    # 21 is 2/3 ≈ 0.67 away → dropped; the two 22 s stay
    assert (s.stored, s.kept, s.filtered, s.mean, s.std) == (3, 2, 1, 22, 0)
    assert dict(s.unsuccessful) == {"failure": 0, "collision": 1, "precondition": 0}


def test_bad_row_in_the_middle_leaves_the_store_unchanged(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    store.import_log(write(tmp_path / "a.csv", LOG_HEADER + "!MOVE_TORSO,TORSOUPPOSTURE,0,21,success\n"))
    before = store_rows(store.path)
    bad = write(tmp_path / "b.csv", LOG_HEADER
                + "!MOVE_TORSO,TORSOUPPOSTURE,100,120,success\n"
                + "!MOVE_TORSO,TORSOUPPOSTURE,200,190,success\n"  # end before start
                + "!MOVE_TORSO,TORSOUPPOSTURE,300,322,success\n")
    with pytest.raises(DataError) as err:
        store.import_log(bad)
    # "!MOVE_TORSO,TORSOUPPOSTURE,200," is 31 characters: end starts at column 32 of line 3
    assert str(err.value) == f"{bad}:3:32: end 190 is before start 200"
    assert store_rows(store.path) == before


def test_failed_first_import_creates_no_store(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    with pytest.raises(DataError):
        store.import_log(write(tmp_path / "b.csv", LOG_HEADER + "!A,,0,1,exploded\n"))
    assert not store.path.exists()


def test_interrupted_transaction_is_rolled_back(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    store.record([LogRow("!A", (), duration=1.0)])
    con = sqlite3.connect(store.path)  # make the database itself fail half-way through a write
    con.execute("CREATE TRIGGER boom BEFORE INSERT ON experience WHEN NEW.operator = '!BOOM' "
                "BEGIN SELECT RAISE(ABORT, 'disk on fire'); END")
    con.commit()
    con.close()
    before = store_rows(store.path)
    with pytest.raises(DataError, match="nothing was stored"):
        store.record([LogRow("!A", (), duration=2.0), LogRow("!B", (), duration=3.0),
                      LogRow("!BOOM", (), duration=4.0), LogRow("!C", (), duration=5.0)])
    assert store_rows(store.path) == before


@pytest.mark.parametrize("line, col, words", [
    # columns: "!A" 1-2, arguments (empty) 4, start 5, end 7, outcome 9
    ("!A,,5,,success", 7, "start and end must be given together"),
    ("!A,,,,success", 5, "needs start and end, or duration"),
    ("!A,,0,1,crashed", 9, "outcome 'crashed' is not one of"),
    ("!A,,x,1,success", 5, "start 'x' is not a number"),
    ("A,,0,1,success", 1, "primitive operator"),
])
def test_bad_log_rows(tmp_path, line, col, words):
    path = write(tmp_path / "log.csv", LOG_HEADER + line + "\n")
    with pytest.raises(DataError) as err:
        TxxStore(tmp_path / "s.sqlite").import_log(path)
    assert str(err.value).startswith(f"{path}:2:{col}: ") and words in str(err.value)


def test_log_duration_column_checks(tmp_path):
    head = "operator,arguments,start,end,outcome,duration\n"
    store = TxxStore(tmp_path / "s.sqlite")
    # "!A,,0,1,success," is 16 characters: the duration is at column 17
    with pytest.raises(DataError, match=r":2:17: duration 3 disagrees with end - start = 1"):
        store.import_log(write(tmp_path / "a.csv", head + "!A,,0,1,success,3\n"))
    with pytest.raises(DataError, match=r":2:17: duration -1 is negative"):
        store.import_log(write(tmp_path / "b.csv", head + "!A,,0,1,success,-1\n"))
    with pytest.raises(DataError, match=r"c\.csv: missing column 'operator'"):
        store.import_log(write(tmp_path / "c.csv", "arguments,start,end,outcome\n,0,1,success\n"))
    # failures need no timing; they are counted, not turned into durations
    report = store.import_log(write(tmp_path / "d.csv", head + "!A,,,,precondition,\n!A,,0,1.5,success,1.5\n"))
    assert (report.added, report.durations_added) == (2, 1)
    assert store.table().get("!A", ()) == Estimate(1.5, 0.0, 1, "store")


@pytest.mark.parametrize("header, expected", [
    # "operator,arguments," is 19 characters: the third header cell starts at column 20
    ("operator,arguments,start,duration", ":1:20: column 'start' without 'end': the columns start and end come together"),
    ("operator,arguments,end,duration", ":1:20: column 'end' without 'start': the columns start and end come together"),
    # "operator,arguments,duration," is 28 characters: the second 'duration' starts at column 29
    ("operator,arguments,duration,duration", ":1:29: column 'duration' appears twice (first at column 20)"),
    # no cell holds a column that is missing: the error is about the file, without a position
    ("operator,arguments,outcome", ": missing column 'start' (with 'end') or 'duration': a log needs timing"),
])
def test_a_log_header_error_is_at_the_cell_or_at_the_file(tmp_path, header, expected):
    """Both readers of a log (the store's streaming import and parse_log) say the same line."""
    from plev_cli.evaluator.durations.logs import parse_log
    cell = {"operator": "!A", "arguments": "", "start": "0", "end": "1", "duration": "1", "outcome": "success"}
    log = write(tmp_path / "log.csv", header + "\n" + ",".join(cell[c] for c in header.split(",")) + "\n")
    for read in (TxxStore(tmp_path / "s.sqlite").import_log, parse_log):
        with pytest.raises(DataError) as err:
            read(log)
        assert str(err.value) == f"{log}{expected}"


def test_record_validates_rows(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    with pytest.raises(DataError, match=r"^record:2:1: end 1.0 is before start 2.0"):
        store.record([LogRow("!A", (), start=0.0, end=1.0), LogRow("!A", (), start=2.0, end=1.0)])
    assert not store.path.exists()


def test_not_a_store(tmp_path):
    junk = write(tmp_path / "junk.sqlite", "this is not sqlite" * 100)
    with pytest.raises(DataError, match=r"junk\.sqlite: not a plev TXX store"):
        TxxStore(junk).stats()
    with pytest.raises(DataError, match=r"missing\.sqlite: no such TXX store"):
        TxxStore(tmp_path / "missing.sqlite").stats()


def test_export_reads_back_as_durations_csv(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    store.record([LogRow("!MOVE_TORSO", ("TORSODOWNPOSTURE",), duration=d) for d in (19.1, 18.7, 19.4, 40.0)]
                 + [LogRow("!MOVE_ARMS_TO_CARRYPOSTURE", (), duration=13.5)])
    out = tmp_path / "learned.csv"
    assert export_csv(store.table(), out) == 2
    # 19.1, 18.7, 19.4, 40: mean 24.3, population std ≈ 8.9; 40 is 15.7 away and goes; the rest are
    # within 0.4 → mean (19.1 + 18.7 + 19.4)/3 = 57.2/3 = 19.0666…; deviations 0.1/3, -1.1/3, 1/3, so
    # std = sqrt((0.01 + 1.21 + 1)/9/3) = sqrt(2.22/27) = 0.286744175568…; n 3 (12 significant digits written)
    assert load_csv(out).items() == [
        (("!MOVE_ARMS_TO_CARRYPOSTURE", ()), Estimate(13.5, 0.0, 1, "csv")),
        (("!MOVE_TORSO", ("TORSODOWNPOSTURE",)), Estimate(19.0666666667, 0.286744175568, 3, "csv"))]
    stream = io.StringIO()
    export_csv(store.table(), stream)
    assert stream.getvalue().splitlines()[:2] == ["operator,arguments,mean,std,n", "!MOVE_ARMS_TO_CARRYPOSTURE,,13.5,0,1"]


# --------------------------------------------------------------------------- which source wins


def test_load_table_which_source_wins(tmp_path):
    store = TxxStore(tmp_path / "s.sqlite")
    store.record([LogRow("!MOVE_TORSO", ("TORSODOWNPOSTURE",), duration=30.0)])
    torso = ("!MOVE_TORSO", ("TORSODOWNPOSTURE",))
    tuck = ("!TUCK_ARMS", ("ARMTUCKEDPOSTURE", "ARMTUCKEDPOSTURE"))
    default = load_table()  # the default store (PLEV_STORE: a fresh path per test) is empty: thesis.csv
    assert default.get(*torso).mean == 19.0144878049 and default.get(*torso).source == "csv"
    only_store = load_table("none", store.path)  # --durations none: the store alone, unseen actions cost 0
    assert only_store.get(*torso) == Estimate(30.0, 0.0, 1, "store")
    assert only_store.get(*tuck) == UNKNOWN
    both = load_table(store_path=store.path)  # a store and the default prior: the store wins, the CSV fills
    assert both.get(*torso).source == "store" and both.get(*tuck).mean == 10.7535128205
    assert load_table(THESIS_CSV, store.path) == both
    with pytest.raises(DataError, match="no such TXX store"):
        load_table(store_path=tmp_path / "typo.sqlite")
