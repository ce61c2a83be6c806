"""The shared file helpers: the atomic write (fsync before rename) and numbers written without noise."""

from __future__ import annotations

import os
import random
import re
import stat
from pathlib import Path

import pytest

from plev_cli.errors import DataError
from plev_cli.evaluator import files
from plev_cli.evaluator.durations.logs import parse_log
from plev_cli.evaluator.durations.sources import load_csv
from plev_cli.evaluator.files import format_number, read_text, round_measurement, write_atomically


def test_atomic_write_fsyncs_before_the_rename(tmp_path, monkeypatch):
    events: list[str] = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd: int) -> None:
        events.append("fsync")
        real_fsync(fd)

    def replace(src: str, dst: Path) -> None:
        events.append("replace")
        real_replace(src, dst)

    monkeypatch.setattr(files.os, "fsync", fsync)
    monkeypatch.setattr(files.os, "replace", replace)
    target = tmp_path / "out.csv"
    write_atomically(target, lambda stream: stream.write("a,b\r\nc\n"))
    assert target.read_bytes() == b"a,b\r\nc\n"  # newlines written as given
    # the file's data, then the rename, then the directory that holds the new name
    assert events == ["fsync", "replace", "fsync"]


def test_atomic_write_leaves_the_target_alone_on_error(tmp_path):
    target = tmp_path / "keep.csv"
    target.write_text("precious\n", encoding="utf-8")

    def half_then_fail(stream) -> None:
        stream.write("half")
        raise OSError(28, "No space left on device")

    with pytest.raises(DataError, match=r"keep\.csv: cannot write: No space left on device"):
        write_atomically(target, half_then_fail)
    assert target.read_text(encoding="utf-8") == "precious\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.csv"]  # no temporary file left


def test_atomic_write_binary(tmp_path):
    target = tmp_path / "picture.png"
    write_atomically(target, lambda stream: stream.write(b"\x89PNG\r\n"), binary=True)
    assert target.read_bytes() == b"\x89PNG\r\n"


def test_read_text_keeps_line_ends(tmp_path):
    path = tmp_path / "t.csv"
    path.write_bytes(b"a\rb\r\nc\n")
    assert read_text(path) == "a\rb\r\nc\n"
    path.write_bytes(b"\xff")
    with pytest.raises(DataError, match=r"t\.csv: not UTF-8 text"):
        read_text(path)


@pytest.mark.parametrize("value, measured, text", [
    (24.38 - 0.1, True, "24.28"),  # 24.279999999999998 is float noise on a measured 24.28 s
    (24.38 - 0.1, False, "24.279999999999998"),  # not a measurement: written exactly, so it reads back
    (19.0144878049, True, "19.0144878049"),  # the thesis's 12 significant digits survive
    (13.0, True, "13"),
    (0.0, True, "0"),
    (None, True, ""),
    (1e-7 / 3, True, "3.33333333333e-08"),  # small values keep 12 significant digits, not 12 decimals
])
def test_format_number(value, measured, text):
    assert format_number(value, measured) == text
    if value is not None:
        assert float(text) == (round_measurement(value) if measured else value)


# --------------------------------------------------------------------------- mutated CSV files

LOG = ('operator,arguments,start,end,outcome,duration,run\n!MOVE_TORSO,TORSODOWNPOSTURE,12.0,31.5,success,,door\n'
       '!TUCK_ARMS,A B,,,success,10.75,door\n"!X","Q ""R""",1,2,failure,,"a,b"\n')
DURATIONS = 'operator,arguments,mean,std,n\n!MOVE_TORSO,TORSODOWNPOSTURE,19,1,3\n"!A","B\nC",1e3,,\n'
PIECES = ['"', ",", "\r", "\n", "\r\n", "\u2028", "\x85", "\x0c", "\x00", " ", "x", "1e999", "-", "\ufeff", "nan",
          "9" * 400, '"""']


def _mutate(text: str, rnd: random.Random) -> str:
    chars = list(text)
    for _ in range(rnd.randint(1, 4)):
        pos = rnd.randrange(len(chars) + 1)
        roll = rnd.random()
        if roll < 0.5:
            chars.insert(pos, rnd.choice(PIECES))
        elif roll < 0.8 and chars:
            del chars[min(pos, len(chars) - 1)]
        else:
            chars = chars[:pos]
    return "".join(chars)


def test_mutated_csv_files_give_one_positioned_line_or_load(tmp_path):
    rnd = random.Random(11)  # fixed seed: the same 400 files on every run
    path = tmp_path / "f.csv"
    for _ in range(400):
        base = rnd.choice([LOG, DURATIONS])
        text = _mutate(base, rnd)
        path.write_text(text, encoding="utf-8", newline="")
        try:
            parse_log(path) if base is LOG else load_csv(path)
        except DataError as e:
            assert "\n" not in str(e) and "\r" not in str(e), repr(text)
            if str(e).startswith(f"{path}: "):  # about the whole file: a column or the header is missing
                assert re.match(r"(missing column|empty file)", str(e)[len(f"{path}: "):]), (repr(text), str(e))
                continue
            where, line, col, _ = str(e).split(":", 3)
            assert where == str(path), repr(text)
            assert 1 <= int(line) <= text.count("\n") + 1 and int(col) >= 1, (repr(text), str(e))


@pytest.mark.parametrize("umask, expected", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_a_new_file_gets_the_umasks_mode_not_the_temporary_files_0600(tmp_path, umask, expected):
    # what open(2) gives a new file: 0666 less the umask (POSIX); the temporary file it is written through is 0600
    target = tmp_path / "run.csv"
    old = os.umask(umask)
    try:
        write_atomically(target, lambda stream: stream.write("a\n"))
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(target).st_mode) == expected and target.read_text() == "a\n"
