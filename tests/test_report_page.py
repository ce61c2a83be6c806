"""The run as a page (``plev campaign --record DIR`` → report.html), loaded in a real headless browser
(Debian's ``chromium``; ``.ci/run`` installs it, the test skips without it): no console errors, the charts
are there, and a screenshot is taken (pytest keeps the tmp directory of a failed test, with the picture)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from plev_cli import api

BROWSER = os.environ.get("PLEV_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(BROWSER is None, reason="no chromium on this machine (.ci/run installs it)")
DOOR_CLOSES = '{"events": [{"at": 5, "close": "DOOR1"}]}'


def _browse(page: Path, profile: Path, *args: str) -> subprocess.CompletedProcess[str]:
    assert BROWSER is not None
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0", "--window-size=1000,1400"]
    return subprocess.run([BROWSER, *flags, *args, page.as_uri()], capture_output=True, text=True, timeout=120)


def _console_errors(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line]


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("record")
    done = api.campaign(["door"], faults=DOOR_CLOSES, runs=1, seed=0, record=str(out))
    assert done.report == out / "report.html" and done.runs[0].mission.replans == 1
    return done.report


def test_the_page_is_self_contained(report):
    text = report.read_text(encoding="utf-8")
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text)  # nothing fetched from anywhere
    assert "<script src" not in text and "<link" not in text


def test_the_page_loads_without_console_errors_and_has_its_charts(report, tmp_path):
    shot = tmp_path / "door-closed.png"
    taken = _browse(report, tmp_path / "profile-shot", f"--screenshot={shot}")
    assert shot.is_file() and shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", taken.stderr[-2000:]
    dumped = _browse(report, tmp_path / "profile-dom", "--dump-dom")
    dom = dumped.stdout
    assert _console_errors(dumped.stderr) == [], f"screenshot: {shot}"
    bars = re.search(r'id="summary" data-bars="(\d+)"', dom)  # set by the page's script: it ran to its end
    assert bars and int(bars.group(1)) > 0, f"screenshot: {shot}"
    assert dom.count('class="replan"') == 1 and 'class="fault"' in dom and 'id="durations"' in dom
    assert 'class="bar planned abandoned"' in dom  # the first plan's drives through DOOR1, replaced
    assert dom.count('class="measured"') >= 6  # every succeeded action of the run, measured against predicted


def test_a_broken_script_would_be_caught(report, tmp_path):
    """The check above can fail: the same page with a script error is reported."""
    broken = tmp_path / "broken.html"
    broken.write_text(report.read_text(encoding="utf-8").replace('"use strict";', '"use strict"; undefinedName();'),
                      encoding="utf-8")
    dumped = _browse(broken, tmp_path / "profile-broken", "--dump-dom")
    assert _console_errors(dumped.stderr) and "data-bars" not in dumped.stdout


def test_plev_execute_records_its_run_as_the_same_page(tmp_path):
    """``plev execute --record DIR`` (issue 21 item 5: "a run") writes report.html beside its pictures: one
    plan, no replan, every action of the plan measured against predicted, loaded without console errors."""
    from click.testing import CliRunner

    from plev_cli.cli import main
    out = tmp_path / "rec"
    res = CliRunner().invoke(main, ["execute", "--problem", "door", "--dt", "0.1", "--store", "none",
                                    "--record", str(out)])
    assert res.exit_code == 0, res.output
    page = out / "report.html"
    assert f"wrote {page}" in res.output
    text = page.read_text(encoding="utf-8")
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text) and "<script src" not in text
    dumped = _browse(page, tmp_path / "profile", "--dump-dom")
    dom = dumped.stdout
    assert _console_errors(dumped.stderr) == []
    bars = re.search(r'id="summary" data-bars="(\d+)"', dom)
    assert bars and int(bars.group(1)) > 0
    assert "mission succeeded" in dom and "0 replan(s)" in dom and 'class="replan"' not in dom
    assert "tasks: DRIVE_TO PREMANIPULATIONAREASOUTHTABLE4" in dom  # problems/door.lisp's one top-level task
    succeeded = len(re.findall(r"│ success", res.output))  # the execute table's rows
    assert succeeded > 0 and dom.count('class="measured"') == succeeded
