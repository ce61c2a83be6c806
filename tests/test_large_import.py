"""Issue 20 row 8: large durations CSVs and logs are read by a fast path (whole rows checked at once) that
must agree exactly with the cell-by-cell reading, positions of errors included; a bad row near the end of a
million-row file is positioned right and nothing is imported.  Speed itself: bench/bench_import.py."""

from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path

import pytest

from plev_cli.errors import DataError
from plev_cli.evaluator.durations import logs
from plev_cli.evaluator.durations.logs import (
    LOG_COLUMNS,
    LOG_OPTIONAL,
    LogRow,
    LogStream,
    _check_columns,
    _log_row,
    make_record,
    row_identities,
)
from plev_cli.evaluator.durations.sources import DURATION_COLUMNS, _estimate_from_row, load_csv
from plev_cli.evaluator.durations.store import TxxStore
from plev_cli.evaluator.durations.table import format_action
from plev_cli.evaluator.files import iter_csv_rows

ROOT = Path(__file__).resolve().parent.parent
PLEV = [sys.executable, "-c", "import sys; from plev_cli.cli import main; sys.exit(main(prog_name='plev'))"]

# --------------------------------------------------------------------------- the reference: cell by cell


def _reference_table(path: Path) -> dict[object, object]:
    entries: dict[object, object] = {}
    lines: dict[object, int] = {}
    for row in iter_csv_rows(path, DURATION_COLUMNS):   # every row with positions, no fast path
        key, est = _estimate_from_row(row)
        if key in entries:
            raise DataError(f"action {format_action(key)} already given on line {lines[key]}", row.cells["operator"].loc)
        entries[key], lines[key] = est, row.line
    return entries


def _reference_records(path: Path) -> list[object]:
    seen: dict[str, int] = {}
    records = []
    for row in iter_csv_rows(path, LOG_COLUMNS, LOG_OPTIONAL):   # every row with positions, no fast path
        if not records:
            _check_columns(str(path), row.cells)
        records.append(make_record(_log_row(row), str(path), row.line, seen))
    return records


def _outcome(read, path: Path) -> object:
    try:
        return read(path)
    except DataError as e:
        return str(e)


# --------------------------------------------------------------------------- mutated files: both ways agree

LOG = ("operator,arguments,start,end,outcome,duration,run\n"
       "!MOVE_TORSO,TORSODOWNPOSTURE,12.0,31.5,success,,door\n"
       "!tuck_arms,a b,,,success,10.75,door\n"
       "!tuck_arms,a b,,,success,10.75,door\n"
       "!look, table1 ,3,4.25,failure,1.25,\n"
       "!X,Q R,1,2,collision,,run-1\n"
       "!drive,A,-0.0,1e2,success,100,r\n"
       "!pick,C D E,,,precondition,,\n")
DURATIONS = ("operator,arguments,mean,std,n\n!MOVE_TORSO,TORSODOWNPOSTURE,19,1,3\n!a,b c,1e3,,\n"
             "!b, x ,0.5,0,\n!c,,2,0.25,7\n!A,B D,4,,12\n")
PIECES = ['"', ",", "\r", "\n", "\r\n", "\u2028", "\x00", " ", "\t", "x", "1e999", "-", "nan", "\\", "é", "５",
          "9" * 12, '"""', "1_0", "+", "Success", "!"]


def _mutate(text: str, rnd: random.Random) -> str:
    chars = list(text)
    for _ in range(rnd.randint(1, 3)):
        pos = rnd.randrange(len(chars) + 1)
        if rnd.random() < 0.7:
            chars.insert(pos, rnd.choice(PIECES))
        elif chars:
            del chars[min(pos, len(chars) - 1)]
    return "".join(chars)


@pytest.mark.parametrize("seed", range(4))
def test_the_fast_durations_reading_agrees_with_the_cell_by_cell_one(tmp_path, seed):
    rnd = random.Random(seed)   # fixed seeds: the same files on every run
    path = tmp_path / "d.csv"
    for _ in range(150):
        text = _mutate(DURATIONS, rnd)
        path.write_text(text, encoding="utf-8", newline="")
        fast = _outcome(lambda p: dict(load_csv(p).entries), path)
        assert fast == _outcome(_reference_table, path), repr(text)


# Logs of one shape each, so that whole chunks are plain and read column by column (LOG mixes timed and
# untimed rows, which the chunk reading leaves to the row-by-row one).
TIMED = ("operator,arguments,start,end,outcome,run\n!MOVE,A B,0,1.5,success,r1\n!wait,,2,3,failure,\n"
         "!look, t1 ,3,4.25,collision,r2\n!X,Q,1,2,precondition,r1\n!MOVE,a  b,0,1.5,success,r1\n")
UNTIMED = ("operator,arguments,duration,outcome,run\n!MOVE,A B,1.5,success,\n!MOVE,A B,1.5,success,\n"
           "!wait,,2,failure,r\n!MOVE,A B,1.5,success,r\n!MOVE,A B,1.50,success,\n")
NO_OUTCOME = "Arguments,Operator,Start,End,Duration\n a ,!m,0,1,1\n,!w,1,3.5,2.5\n,!w,1,3.5,\n"


@pytest.mark.parametrize("chunk", [2, 10_000])
@pytest.mark.parametrize("log", [LOG, TIMED, UNTIMED, NO_OUTCOME], ids=["mixed", "timed", "untimed", "no-outcome"])
@pytest.mark.parametrize("seed", range(3))
def test_the_fast_log_reading_agrees_with_the_cell_by_cell_one(tmp_path, monkeypatch, seed, log, chunk):
    """Column by column (a plain chunk), row by row (any other chunk) and cell by cell give the same records
    and the same first error, for chunks of 2 rows (boundaries everywhere) and of 10,000."""
    monkeypatch.setattr(logs, "CHUNK_ROWS", chunk)
    rnd = random.Random(100 + seed)
    path = tmp_path / "log.csv"
    for _ in range(100):
        text = _mutate(log, rnd)
        path.write_text(text, encoding="utf-8", newline="")
        assert _outcome(lambda p: LogStream(p).records(), path) == _outcome(_reference_records, path), repr(text)


@pytest.mark.parametrize("log", [TIMED, UNTIMED, NO_OUTCOME], ids=["timed", "untimed", "no-outcome"])
def test_a_plain_log_is_read_column_by_column(tmp_path, monkeypatch, log):
    """The chunk reading really is taken for a plain log (not only agrees): the row-at-a-time path is not used."""
    def refuse(*_):
        raise AssertionError("read row by row")
    monkeypatch.setattr(logs.LogStream, "_one_by_one", refuse)
    path = tmp_path / "log.csv"
    path.write_text(log.replace(",!w,1,3.5,\n", ",!w,1,3.5,2.5\n"), encoding="utf-8")
    assert LogStream(path).records() == _reference_records(path)


def test_the_identity_of_an_experience(tmp_path):
    """What makes re-imports idempotent (docs/txx.md): a timed row is run, operator, arguments, outcome, start
    and end; an untimed row is run, operator, arguments, outcome and duration, and how many equal rows came
    before it in the same log (its repeat)."""
    path = tmp_path / "log.csv"
    path.write_text("operator,arguments,start,end,outcome,duration,run\n!move,a b,0,1.5,success,,r1\n"
                    "!wait,,,,success,2,\n!wait,,,,success,2,\n!wait,,,,success,2,r1\n!wait,,,,success,2.0,\n")
    records = LogStream(path).records()
    assert records == [("!MOVE", "A B", "success", 0.0, 1.5, 1.5, "r1", 0, str(path), 2),
                       ("!WAIT", "", "success", None, None, 2.0, None, 0, str(path), 3),
                       ("!WAIT", "", "success", None, None, 2.0, None, 1, str(path), 4),
                       ("!WAIT", "", "success", None, None, 2.0, "r1", 0, str(path), 5),
                       ("!WAIT", "", "success", None, None, 2.0, None, 2, str(path), 6)]
    rows = [LogRow("!MOVE", ("A", "B"), "success", 0.0, 1.5, run="r1"), LogRow("!WAIT", (), duration=2.0),
            LogRow("!WAIT", (), duration=2.0)]
    assert row_identities(rows) == [("!MOVE", "A B", "success", "r1", 0.0, 1.5, 1.5, 0),
                                    ("!WAIT", "", "success", None, None, None, 2.0, 0),
                                    ("!WAIT", "", "success", None, None, None, 2.0, 1)]


# --------------------------------------------------------------------------- a million rows, one bad near the end

ROWS = 1_000_000
BAD_LINE = 999_999


def _plev(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*PLEV, *map(str, args)], capture_output=True, text=True, stdin=subprocess.DEVNULL,
                          timeout=900, env={**os.environ, "PYTHONPATH": str(ROOT)})


def test_a_bad_row_on_line_999999_of_a_million_row_log_is_positioned_and_imports_nothing(tmp_path):
    log, store = tmp_path / "log.csv", tmp_path / "store.sqlite"
    bad = "!op_3,s7 t2,40,39.5,success,r"   # end before start
    with open(log, "w") as f:
        f.write("operator,arguments,start,end,outcome,run\n")
        for line in range(2, ROWS + 1):
            f.write(f"{bad}\n" if line == BAD_LINE else f"!op_{line % 12},s{line % 1000} t{line % 37},{line},{line + 1.5},"
                    f"success,r\n")
    run = _plev("txx", "import", log, "--store", store)
    col = bad.index(",39.5") + 2   # the end cell
    assert run.returncode == 2, run.stderr
    assert run.stderr.splitlines() == [f"{log}:{BAD_LINE}:{col}: end 39.5 is before start 40"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["log.csv"]   # no store, no temporary file left


def test_a_bad_row_on_line_999999_of_a_million_row_durations_csv_is_positioned_and_loads_nothing(tmp_path):
    path = tmp_path / "d.csv"
    with open(path, "w") as f:
        f.write("operator,arguments,mean,std,n\n")
        for line in range(2, ROWS + 1):
            f.write("!op_1,s1 t1,4,-1,3\n" if line == BAD_LINE else f"!op_{line % 12},s{line} t1,4.5,0.5,3\n")
    with pytest.raises(DataError) as caught:
        load_csv(path)
    assert str(caught.value) == f"{path}:{BAD_LINE}:{len('!op_1,s1 t1,4,') + 1}: std -1 is negative"
    store = tmp_path / "s.sqlite"
    with pytest.raises(DataError):   # and the same file as a log is refused at its header, nothing stored
        TxxStore(store).import_log(path)
    assert not store.exists()
