"""The README's figures, checked against what the commands print (issue 16): every number and listing
is parsed from README.md itself, so a test fails as soon as the code and the README drift apart."""

from __future__ import annotations

import json
import re

import pytest
from click.testing import CliRunner
from conftest import CONFORMANCE, REPO

from plev_cli.cli import main
from plev_cli.shop2.compiler import compile_domain
from plev_cli.shop2.loader import load_domain
from plev_cli.shop2.model import load_source
from plev_cli.shop2.search import SearchOptions, SearchStats, find_plans

README = (REPO / "README.md").read_text(encoding="utf-8")
DOMAIN = str(REPO / "shop2_domains" / "race_restaurant.lisp")


def plev(*args: str) -> str:
    result = CliRunner().invoke(main, list(args))
    assert result.exit_code == 0, (args, result.output[-2000:])
    return result.stdout


def block_after(command: str) -> list[str]:
    """The lines of the README's code block that follows ``$ command``."""
    start = README.index(f"$ {command}\n") + len(command) + 3
    return README[start:README.index("```", start)].rstrip("\n").split("\n")


def figure(pattern: str) -> tuple[str, ...]:
    match = re.search(pattern, README, re.S)
    assert match, f"README no longer says {pattern!r}"
    return match.groups()


def test_demo_output_is_the_readme_block():
    """`make demo`'s command prints exactly the README's first listing (output to a pipe: 120 columns)."""
    printed = [line.rstrip() for line in plev("evaluate", "--problem", "door", "--metric", "parallel").splitlines()]
    assert printed == block_after("plev evaluate --problem door --metric parallel")


def test_demo_sentence_quotes_the_table():
    m1, m3 = figure(r"SHOP2's own choice \(M1, fewest steps\) drives slowly through the wide door: ([\d.]+) s\..*?"
                    r"takes ([\d.]+) s \(Listing 6\.3")
    doc = json.loads(plev("evaluate", "--problem", "door", "--format", "json"))
    by_number = {p["plan"]: p for p in doc["plans"]}
    assert f"{by_number[doc['best']['steps']]['parallel']:.1f}" == m1
    assert f"{by_number[doc['best']['parallel']]['parallel']:.1f}" == m3


def test_execute_output_is_the_readme_block():
    """The simulated run prints the README's rows and total; only the speed against real time depends
    on the machine."""
    shown = block_after("plev execute --sim --problem door")
    printed = [line.rstrip() for line in plev("execute", "--sim", "--problem", "door").splitlines()]
    cut = shown.index("…")
    assert printed[:cut] == shown[:cut]
    speed = re.compile(r"\d+x real time$")
    assert speed.sub("", printed[-2]) == speed.sub("", shown[-2]) and speed.search(printed[-2])
    assert printed[-1] == shown[-1] and printed[-1].startswith("Durations: ")  # which durations chose the plan


def test_switch_points():
    """Beyond the thesis: the switch points of attend table 4 and pepper mill 4, varying slow - fast."""
    at_par, at_seq, pm_par, pm_seq = figure(
        r"Attend table, varying slow − fast: \*\*([\d.]+) s\*\* \(parallel\)\s+and \*\*([\d.]+) s\*\* \(sequential\)"
        r".*?pepper mill\s+\*\*([\d.]+) s\*\* and \*\*([\d.]+) s\*\*")
    vary = "!MOVE_BASE_PARAM * SLOW - !MOVE_BASE_PARAM * FAST"
    for problem, extra, par, seq in (("attend_table4", (), at_par, at_seq),
                                     ("pepper_mill4", ("--unknown", "skip"), pm_par, pm_seq)):
        doc = json.loads(plev("sensitivity", "--problem", problem, *extra, "--vary", vary, "--format", "json"))
        points = {m: [f"{x:.2f}" for x in doc["metrics"][m]["switch_points"]] for m in ("parallel", "sequential")}
        assert points == {"parallel": [par], "sequential": [seq]}, problem


def test_problem_names_are_the_shipped_ones():
    """The names the Commands section lists are exactly `plev problems`'s first column."""
    (listed,) = figure(r"Problems are the shipped names `plev problems` lists \((.*?)\) or a\s+path")
    names = set()
    for part in re.findall(r"`(\w+?)(\d*)`(?:\s+…\s+`\w+?(\d+)`)?", listed):
        stem, first, last = part
        names |= {f"{stem}{i}" for i in range(int(first), int(last) + 1)} if last else {stem + first}
    printed = {line.split()[0] for line in plev("problems").splitlines() if line.strip()}
    assert names == printed


def test_conformance_counts():
    """The conformance paragraph: problems per suite, the total and the cases under two encodings, against
    ../shared/conformance; and no case of tests/test_conformance.py is marked (every one must match)."""
    if not CONFORMANCE.is_dir():
        pytest.skip("no ../shared/conformance")
    f, b, lg, d, total = map(int, figure(r"\(features (\d+), blocks (\d+), logistics (\d+), depots (\d+): (\d+) problems\)"))
    (cases,) = map(int, figure(r"as SHOP3's own tests do: (\d+) cases\. Every one matches"))
    counts = {s.name: len(list((s / "expected").glob("*.json"))) for s in CONFORMANCE.iterdir() if s.is_dir()}
    assert counts == {"features": f, "blocks": b, "logistic": lg, "depots": d}
    assert total == sum(counts.values()) and cases == 2 * total
    import test_conformance
    assert [p for p in test_conformance._cases() if p.marks] == []


def test_plan_counts_in_the_speed_table_and_thesis_paragraph():
    door_all, tour_all = map(int, figure(r"door, `--which all` \((\d+) plans\).*?tour_tables, `--which all` \((\d+) plans\)"))
    distinct, decompositions = map(int, figure(r"door (\d+) distinct from (\d+) decompositions"))
    for problem, count in (("door", door_all), ("tour_tables", tour_all)):
        doc = json.loads(plev("find-plans", DOMAIN, str(REPO / "problems" / f"{problem}.lisp"), "--which", "all",
                              "--format", "json"))
        assert doc["plan_count"] == count, problem
    assert door_all == decompositions
    doc = json.loads(plev("plan", "--problem", "door", "--format", "json"))
    assert len(doc["plans"]) == distinct


def test_replayed_subtrees_of_tour_tables():
    """`plev -v find-plans` says how many nodes it expanded and replayed; the plain search's count comes
    from the library with the replay turned off."""
    expanded, replayed, plain = (int(x.replace(",", "")) for x in figure(
        r"on `tour_tables`\s+with `--which all`: ([\d,]+) search nodes expanded, ([\d,]+) replayed, where the plain"
        r"\s+search expands ([\d,]+)\)"))
    result = CliRunner().invoke(main, ["-v", "find-plans", DOMAIN, str(REPO / "problems" / "tour_tables.lisp"),
                                       "--which", "all", "--format", "json"])
    assert result.exit_code == 0
    assert f"{expanded} search nodes expanded, {replayed} replayed" in result.stderr
    domain, _ = load_domain(DOMAIN)
    (problem,) = load_source(str(REPO / "problems" / "tour_tables.lisp")).problems
    stats = SearchStats()
    list(find_plans(compile_domain(domain), problem, SearchOptions(which="all", reuse=False, stats=stats)))
    assert stats.expansions == plain


def test_fuzz_cases_in_make_test():
    (cases,) = figure(r"`make test` runs (\d+) of them")
    source = (REPO / "tests" / "test_fuzz.py").read_text()
    assert re.search(r"^FAST_CASES = (\d+)$", source, re.M).group(1) == cases


def test_every_path_the_readme_names_exists():
    """Files and folders in backticks (``plev_cli/shop2/reuse.py``, ``tests/test_sim_cli.py``, …); the
    installed wheel's ``plev_cli/data/`` is not a folder of the checkout."""
    named = set(re.findall(r"`((?:plev_cli|tests|bench|sim|docs|durations|shop2_domains|problems)/[\w/.]+)`", README))
    assert named
    missing = sorted(n for n in named if not (REPO / n).exists() and "*" not in n
                     and not n.startswith("plev_cli/data/"))
    assert not missing, missing


def test_the_default_problem_is_named_on_stderr_only_with_v():
    """README (`-v` says so) and docs/plev.md: without --problem the shipped door scenario is used, and
    only -v says so on stderr; by default stderr holds nothing (a command only says what it wrote)."""
    assert "scenario (`-v` says so)" in README
    assert "(with `-v`\nthey say so on stderr)" in (REPO / "docs" / "plev.md").read_text()
    quiet, verbose = (CliRunner().invoke(main, [*flag, "evaluate", "--format", "json"]) for flag in ([], ["-v"]))
    assert quiet.exit_code == verbose.exit_code == 0
    assert quiet.stderr == "" and "using the shipped 'door' scenario" in verbose.stderr
    assert json.loads(quiet.stdout)["problem"] == json.loads(verbose.stdout)["problem"]
