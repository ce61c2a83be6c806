"""Gantt charts (plev_cli/gantt.py) and the figures of plev sensitivity: lanes, bars, PNG/SVG files."""

import re
import struct

import pytest
from click.testing import CliRunner
from rich.console import Console

from plev_cli.evaluator import durations, parallel
from plev_cli.analysis import gantt
from plev_cli import paths
from plev_cli.cli import main
from plev_cli.evaluator.durations import LogRow
from plev_cli.errors import DataError
from plev_cli.evaluator.schedule import Par, Seq

TABLE = durations.load_csv(paths.DEFAULT_DURATIONS)
MODEL = parallel.load_resources()
# attend table 4, plan B (Listing 6.2): ( BLIND ( [DOWN TUCK] FAST ) )
STEPS = [("!MOVE_BASE_BLIND", "PREMANIPULATIONAREAEASTCOUNTER1", "MANIPULATIONAREAEASTCOUNTER1"),
         ("!MOVE_TORSO", "TORSODOWNPOSTURE"),
         ("!TUCK_ARMS", "ARMTUCKEDPOSTURE", "ARMTUCKEDPOSTURE"),
         ("!MOVE_BASE_PARAM", "PREMANIPULATIONAREASOUTHTABLE4", "FAST", "PREMANIPULATIONAREAEASTCOUNTER1")]
NESTED = Seq((0, Seq((Par((1, 2)), 3))))


def plan_b(measured=None) -> gantt.Chart:
    acts = [(s[0], s[1:], TABLE.get(s[0], s[1:]).mean) for s in STEPS]
    st = parallel.structure_starts(NESTED, [a[2] for a in acts])
    return gantt.build_chart("attend table 4, plan B", acts, [st[i] for i in range(4)], MODEL.holds,
                             MODEL.resources, measured)


def test_lanes_and_bars_follow_the_resources():
    c = plan_b()
    assert c.lanes == ("base", "torso", "left_arm", "right_arm", "tray")  # base motions hold every lane
    torso = [b for b in c.bars if b.lane == "torso"]
    assert [b.action for b in torso] == [0, 1, 3]
    tuck = [b for b in c.bars if b.action == 2]
    assert {b.lane for b in tuck} == {"left_arm", "right_arm"}
    # the torso and the tuck start together after the blind move (11.6365 s); the drive after the longer
    # one: 11.6365 + 19.0144878049 = 30.6509878049; the chart ends at 48.2 s (thesis: 48.2 parallel)
    assert tuck[0].start == pytest.approx(11.6365) and torso[1].start == pytest.approx(11.6365)
    assert torso[2].start == pytest.approx(30.6509878049)
    assert round(c.makespan, 1) == 48.2


def test_short_label_drops_area_prefixes():
    assert gantt.short_label("!MOVE_BASE_PARAM", ("PREMANIPULATIONAREASOUTHTABLE4", "FAST",
                                                  "PREMANIPULATIONAREAEASTCOUNTER1")) == \
        "MOVE_BASE_PARAM SOUTHTABLE4 FAST EASTCOUNTER1"


def test_measured_durations_from_a_log():
    rows = [LogRow("!MOVE_BASE_BLIND", STEPS[0][1:], "success", 100.0, 112.0),
            LogRow("!MOVE_TORSO", ("TORSODOWNPOSTURE",), "success", 112.0, 130.5),
            LogRow("!TUCK_ARMS", STEPS[2][1:], "failure", 112.0, 113.0)]
    c = plan_b()
    acts = [(s[0], s[1:], 1.0) for s in STEPS]
    m = gantt.measured_from_log(rows, acts, [0, 1, 2, 3])
    # starts relative to the first logged start (100 s); the failed tuck and the missing drive: none
    assert m == [(0.0, 12.0), (12.0, 18.5), None, None]
    c = plan_b(m)
    assert [b for b in c.bars if b.measured and b.lane == "torso"][1].duration == 18.5
    assert gantt.legend_rows(c)[1][4] == "18.5"


def test_terminal_rendering_has_a_row_per_lane():
    c = plan_b()
    console = Console(width=120, record=True)
    for line in gantt.render_text(c, width=60):
        console.print(line)
    text = console.export_text()
    for lane in c.lanes:
        assert re.search(rf"^{lane}\s+\[1 MOVE_BASE", text, re.M)
    assert "[2 MOVE_TORSO" in text and "|0" in text and "(predicted 48.2 s)" in text


def png_size(path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def svg_size(path) -> tuple[str, str]:
    head = path.read_text()[:2000]
    m = re.search(r'<svg[^>]*width="([\d.]+)pt" height="([\d.]+)pt"', head)
    return m.group(1), m.group(2)


def test_png_and_svg_have_the_documented_size(tmp_path):
    c = plan_b()
    png, svg = tmp_path / "b.png", tmp_path / "b.svg"
    gantt.save([c], png)
    gantt.save([c, c], svg)
    # 10 in wide at 100 dpi; 1.3 in + 0.55 in per lane high: 1.3 + 5·0.55 = 4.05 in → 1000 × 405 px
    assert png_size(png) == (1000, 405) and png.stat().st_size > 10_000
    # two panels: 2·1.3 + 10·0.55 = 8.1 in; SVG in points (72 per inch): 720 × 583.2
    assert svg_size(svg) == ("720", "583.2") and svg.stat().st_size > 10_000
    assert not list(tmp_path.glob(".*.tmp"))


def test_same_chart_same_svg_bytes(tmp_path):
    a, b = tmp_path / "a.svg", tmp_path / "b.svg"
    gantt.save([plan_b()], a)
    gantt.save([plan_b()], b)
    assert a.read_bytes() == b.read_bytes()


def test_unknown_format_is_a_user_error(tmp_path):
    with pytest.raises(DataError, match="use .png or .svg"):
        gantt.save([plan_b()], tmp_path / "b.jpg")


# --------------------------------------------------------------------------- the commands


def test_gantt_command_in_the_terminal():
    r = CliRunner().invoke(main, ["gantt", "--problem", "attend_table4"])
    assert r.exit_code == 0, r.output
    # M3's choice for table 4 is plan B (thesis §4): blind, [torso down, tuck], FAST, 48.2 s
    assert "48.2 s parallel" in r.output and "TUCK_ARMS" in r.output and "FAST" in r.output
    assert re.search(r"^torso\s+\[1 MOVE_BASE", r.output, re.M)


def test_gantt_command_writes_png_and_svg(tmp_path):
    for name in ("door.png", "door.svg"):
        out = tmp_path / name
        r = CliRunner().invoke(main, ["gantt", "--problem", "door", "--plans", "1,2", "--out", str(out)])
        assert r.exit_code == 0, r.output
        assert out.stat().st_size > 10_000
    lanes = 5 + 5  # two plans, every lane used (base motions hold all five)
    assert png_size(tmp_path / "door.png") == (1000, round((2 * 1.3 + lanes * 0.55) * 100))


def test_gantt_command_errors_are_one_line(tmp_path):
    r = CliRunner().invoke(main, ["gantt", "--problem", "attend_table4", "--plans", "0"])
    assert r.exit_code == 2 and r.output.strip().startswith("plev: error: --plans: ")
    r = CliRunner().invoke(main, ["gantt", "--problem", "attend_table4", "--out", str(tmp_path / "x.gif")])
    assert r.exit_code == 2 and "use .png or .svg" in r.output and not (tmp_path / "x.gif").exists()


def test_sensitivity_plot_png_and_svg(tmp_path):
    vary = "!MOVE_BASE_PARAM * SLOW - !MOVE_BASE_PARAM * FAST"
    for name in ("attend.png", "attend.svg"):
        r = CliRunner().invoke(main, ["sensitivity", "--problem", "attend_table4", "--vary", vary,
                                      "--out", str(tmp_path / name)])
        assert r.exit_code == 0, r.output
    # 8 × 5 in at 100 dpi; in the SVG 576 × 360 pt
    assert png_size(tmp_path / "attend.png") == (800, 500)
    assert svg_size(tmp_path / "attend.svg") == ("576", "360")


def test_gantt_command_with_a_log_and_flags(tmp_path):
    import json
    log = tmp_path / "run.csv"
    log.write_text("operator,arguments,start,end,outcome\n"
                   "!MOVE_BASE_BLIND,PREMANIPULATIONAREAEASTCOUNTER1 MANIPULATIONAREAEASTCOUNTER1,5,17.5,success\n"
                   "!TUCK_ARMS,ARMTUCKEDPOSTURE ARMTUCKEDPOSTURE,17.5,29,success\n")
    r = CliRunner().invoke(main, ["gantt", "--problem", "attend_table1", "--log", str(log), "--format", "json"])
    assert r.exit_code == 0, r.output
    bars = [b for b in json.loads(r.output)["charts"][0]["bars"] if b["lane"] == "left_arm"]
    measured = [(b["label"], b["start"], b["duration"]) for b in bars if b["measured"]]
    # plan A for table 1 (blind, tuck, SLOW); the log's times shifted so its first start (5 s) is 0
    assert measured == [("MOVE_BASE_BLIND EASTCOUNTER1 EASTCOUNTER1", 0.0, 12.5),
                        ("TUCK_ARMS ARMTUCKEDPOSTURE ARMTUCKEDPOSTURE", 12.5, 11.5)]
    bad = CliRunner().invoke(main, ["gantt", "--problem", "attend_table1", "--log", str(tmp_path / "none.csv")])
    assert bad.exit_code == 2 and "no such file" in bad.output


def test_gantt_flags_unknown_actions(tmp_path):
    import json
    lines = paths.DEFAULT_DURATIONS.read_text().splitlines()
    csv = tmp_path / "no_tuck.csv"
    csv.write_text("\n".join(l for l in lines if "TUCK_ARMS" not in l) + "\n")
    r = CliRunner().invoke(main, ["gantt", "--problem", "attend_table1", "--durations", str(csv), "--format", "json"])
    assert r.exit_code == 0, r.output
    labels = {b["label"] for b in json.loads(r.output)["charts"][0]["bars"]}
    assert "TUCK_ARMS ARMTUCKEDPOSTURE ARMTUCKEDPOSTURE (unknown, costed 0)" in labels
