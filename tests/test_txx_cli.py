"""``plev txx import / show / export`` through click's CliRunner."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from plev_cli.cli import main
from plev_cli.evaluator.durations.sources import Estimate, load_csv

LOG = """operator,arguments,start,end,outcome,duration,run
!MOVE_TORSO,TORSODOWNPOSTURE,0,19,success,,r1
!MOVE_TORSO,TORSODOWNPOSTURE,100,121,success,,r1
!MOVE_TORSO,TORSODOWNPOSTURE,200,200,success,,r1
!MOVE_TORSO,TORSODOWNPOSTURE,300,310,failure,,r1
!TUCK_ARMS,ARMTUCKEDPOSTURE ARMTUCKEDPOSTURE,,,success,10.75,r1
!MOVE_BASE_PARAM,PREMANIPULATIONAREASOUTHTABLE4 FAST PREMANIPULATIONAREAEASTCOUNTER1,400,417.5,success,17.5,r1
"""
# !MOVE_TORSO TORSODOWNPOSTURE: durations 19, 21, 0 → mean 40/3 = 13.33; squared deviations
# (17/3)² + (23/3)² + (40/3)² = (289 + 529 + 1600)/9 = 2418/9; population std sqrt(2418/27) = 9.46.
# 0 is 13.33 away → filtered out; 19 (5.67 away) and 21 (7.67 away) stay → mean 20, std 1, n 2.


@pytest.fixture()
def runner():
    return CliRunner()


def run(runner, *args):
    return runner.invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_import_show_export_round_trip(runner, tmp_path):
    log = tmp_path / "log.csv"
    log.write_text(LOG, encoding="utf-8")
    store = tmp_path / "exp.sqlite"

    first = run(runner, "txx", "import", log, "--store", store)
    assert first.exit_code == 0, first.output
    assert "6 rows, 5 new durations, 1 new unsuccessful rows (failure 1 in the log)" in first.stdout
    again = run(runner, "txx", "import", log, "--store", store, "--format", "json")
    assert json.loads(again.stdout)["added"] == 0 and json.loads(again.stdout)["duplicates"] == 6

    shown = run(runner, "txx", "show", "--store", store, "--format", "json")
    assert shown.exit_code == 0
    actions = {(a["op"], tuple(a["args"])): a for a in json.loads(shown.stdout)["actions"]}
    torso = actions[("!MOVE_TORSO", ("TORSODOWNPOSTURE",))]
    assert (torso["n"], torso["mean"], torso["std"], torso["filtered_out"], torso["stored"]) == (2, 20, 1, 1, 3)
    assert torso["unsuccessful"]["failure"] == 1
    assert actions[("!TUCK_ARMS", ("ARMTUCKEDPOSTURE", "ARMTUCKEDPOSTURE"))]["mean"] == 10.75

    text = run(runner, "txx", "show", "--store", store)
    assert text.exit_code == 0
    line = next(ln for ln in text.stdout.splitlines() if "!MOVE_TORSO TORSODOWNPOSTURE" in ln)
    assert [c.strip() for c in line.split("│")[2:9]] == ["2", "20", "1", "1", "3", "3", "1"]
    assert "filtered out" in text.stdout

    out = tmp_path / "learned.csv"
    exported = run(runner, "txx", "export", "--store", store, "-o", out)
    assert exported.exit_code == 0
    table = load_csv(out)  # the export is a valid --durations file
    assert table.get("!MOVE_TORSO", ("TORSODOWNPOSTURE",)) == Estimate(20.0, 1.0, 2, "csv")
    key = ("!MOVE_BASE_PARAM", ("PREMANIPULATIONAREASOUTHTABLE4", "FAST", "PREMANIPULATIONAREAEASTCOUNTER1"))
    assert table.get(*key).mean == 17.5
    to_stdout = run(runner, "txx", "export", "--store", store)
    assert to_stdout.stdout == out.read_text(encoding="utf-8")


def test_default_store_comes_from_plev_store(runner, tmp_path, monkeypatch):
    store = tmp_path / "env.sqlite"
    monkeypatch.setenv("PLEV_STORE", str(store))
    log = tmp_path / "log.csv"
    log.write_text(LOG, encoding="utf-8")
    assert run(runner, "txx", "import", log).exit_code == 0
    assert store.exists()
    assert "!TUCK_ARMS" in run(runner, "txx", "show").stdout


def test_bad_row_exits_2_with_one_line(runner, tmp_path):
    store = tmp_path / "exp.sqlite"
    log = tmp_path / "bad.csv"
    log.write_text("operator,arguments,start,end,outcome\n"
                   "!MOVE_TORSO,TORSOUPPOSTURE,0,21,success\n"
                   "!MOVE_TORSO,TORSOUPPOSTURE,50,40,success\n", encoding="utf-8")
    result = run(runner, "txx", "import", log, "--store", store)
    assert result.exit_code == 2
    # "!MOVE_TORSO,TORSOUPPOSTURE,50," is 30 characters: the end is at column 31
    assert result.stderr == f"{log}:3:31: end 40 is before start 50\n"
    assert result.stdout == ""
    assert not store.exists()  # nothing half-written


@pytest.mark.parametrize("argv, message", [
    (["txx", "show"], "no such TXX store"),
    (["txx", "export"], "no such TXX store"),
    (["txx", "import", "{tmp}/missing.csv"], "missing.csv: no such file"),
])
def test_missing_inputs_exit_2(runner, tmp_path, monkeypatch, argv, message):
    monkeypatch.setenv("PLEV_STORE", str(tmp_path / "none.sqlite"))
    result = run(runner, *[a.format(tmp=tmp_path) for a in argv])
    assert result.exit_code == 2
    assert message in result.stderr and len(result.stderr.splitlines()) == 1


def test_help_has_examples(runner):
    for sub in ("import", "show", "export", "remove"):
        result = run(runner, "txx", sub, "--help")
        assert result.exit_code == 0 and "Example" in result.stdout
    assert "plev txx import" in run(runner, "txx", "--help").stdout


def test_export_does_not_touch_the_target_on_error(runner, tmp_path):
    target = tmp_path / "keep.csv"
    target.write_text("precious\n", encoding="utf-8")
    result = run(runner, "txx", "export", "--store", tmp_path / "none.sqlite", "-o", target)
    assert result.exit_code == 2
    assert Path(target).read_text(encoding="utf-8") == "precious\n"


@pytest.mark.parametrize("columns", ["60", "80", "120"])
def test_show_wraps_actions_between_names_never_inside_one(tmp_path, columns):
    """Issue 19.5: at 80 columns `txx show` broke names mid-word.  Every operator and argument name of the
    log must come out whole (as one word of some line), and no line may be wider than the terminal."""
    log = tmp_path / "log.csv"
    log.write_text(LOG, encoding="utf-8")
    store = tmp_path / "exp.sqlite"
    assert run(CliRunner(), "txx", "import", log, "--store", store).exit_code == 0
    text = CliRunner(env={"COLUMNS": columns}).invoke(main, ["txx", "show", "--store", str(store)]).stdout
    head, *lines = text.splitlines()
    assert head == f"TXX store {store}"  # a path is printed whole, however long
    assert all(len(line.rstrip()) <= int(columns) for line in lines), text
    words = {w for line in lines for w in line.replace("│", " ").replace("┃", " ").split()}
    names = {w for row in LOG.splitlines()[1:] for w in " ".join(row.split(",")[:2]).split()}
    assert len(names) == 8 and names <= words, sorted(names - words)  # 3 operators, 5 argument names
    # the longest name, PREMANIPULATIONAREASOUTHTABLE4 (30), fits any of these widths: no fragment of it is
    # printed as a word of its own
    assert not any(w != n and w in n for w in words for n in names if len(w) > 3), text


def test_import_dash_reads_a_pipe_once(tmp_path):
    """Issue 19.5: `txx import -` from a pipe said 'empty file': the log was read twice (the header and
    first row are checked before the store is touched), and a pipe cannot be read again."""
    import subprocess
    import sys
    store = tmp_path / "exp.sqlite"
    argv = [sys.executable, "-c", "from plev_cli.cli import main; main()", "txx", "import", "-", "--store", str(store)]
    r = subprocess.run(argv, input=LOG, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("/dev/stdin: 6 rows, 5 new durations, 1 new unsuccessful rows (failure 1 in the log)")
    assert run(CliRunner(), "txx", "export", "--store", store).stdout.count("\n") == 1 + 3  # header, 3 actions


def test_import_says_what_it_wrote_into_the_store_once(runner, tmp_path):
    """Issue 19's one 'plev: wrote' line for every file and the store, on stderr: the six rows of LOG are
    new the first time (five successes and one failure kept as an unsuccessful row); the second import
    of the same log adds nothing and writes nothing, so it says nothing of the store."""
    log, store = tmp_path / "log.csv", tmp_path / "exp.sqlite"
    log.write_text(LOG, encoding="utf-8")
    first = run(runner, "txx", "import", log, "--store", store)
    assert first.exit_code == 0 and first.stderr == f"plev: wrote {store} (experience store, 6 new rows from {log})\n"
    again = run(runner, "txx", "import", log, "--store", store)
    assert again.exit_code == 0 and again.stderr == "" and "6 already stored" in again.stdout
