"""SHOP3's other find-plans modes (shallowest, all-shallowest, id-first, id-all), its branch and bound
(``:optimize-cost``) and its plan trees (``:plan-tree``), against SHOP3 4.3.1's recorded answers
(tests/data/shop3/modes/, README there): the same plans, in the same order, with the same costs and
the same trees, under both state encodings."""

from __future__ import annotations

import gzip
import json
import math
from functools import cache
from pathlib import Path

import pytest
from conftest import REPO, SHARED

from plev_cli.shop2.compiler import Program, compile_domain
from plev_cli.shop2.loader import load
from plev_cli.shop2.model import Problem
from plev_cli.shop2.modes import ModeOptions, find_plans
from plev_cli.shop2.search import cost_json, step_json

DATA = Path(__file__).resolve().parent / "data" / "shop3" / "modes"
BASES = {"here": DATA, "shared": SHARED, "repo": REPO}

# Recorded runs plev does not match, and why (README.md there says more).
# A key names a case, mode, optimize, tree, retract, or a beginning of that (every run it begins).
KNOWN = {
    ("f16-alternative-method", "id-all"):
        "SHOP3 signals 'Adding a protection ... that is violated in state' on its second depth",
    ("routes-two-trips", "id-all", True, False, True):
        "SHOP3 ends iterative deepening when both its expansions and its inferences repeat; plev counts "
        "no inferences, and here only the inferences differ, so SHOP3 searches one depth more",
}


def _recordings() -> dict[str, Path]:
    """Each case's recording by name: CASE.json, or CASE.json.gz for the large ones (record.py)."""
    found = {p.name.removesuffix(".gz").removesuffix(".json"): p for p in DATA.glob("*.json*")}
    return dict(sorted(found.items()))


def _read(path: Path) -> dict:
    data = gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_bytes()
    return json.loads(data)


def _runs() -> list:
    out = []
    for stem, recording in _recordings().items():
        case = _read(recording)
        for n, run in enumerate(case["runs"]):
            exp = _expected(case, run)
            key = (stem, exp["which"], exp.get("optimize_cost"), exp.get("tree"), exp.get("retract"))
            known = [why for k, why in KNOWN.items() if key[:len(k)] == k]
            marks = [pytest.mark.skip(reason=known[0])] if known else []
            if case["base"] == "shared" and not SHARED.is_dir():
                marks = [pytest.mark.skip(reason="no ../shared/conformance")]
            label = f"{stem}/{run['which']}-opt={run.get('optimize_cost')}-tree={run.get('tree')}" \
                    f"-retract={run.get('retract')}"
            out.append(pytest.param(stem, n, marks=marks, id=label))
    return out


@cache
def _case(name: str) -> dict:
    return _read(_recordings()[name])


@cache
def _loaded(name: str) -> tuple[Program, Problem]:
    case = _case(name)
    base = BASES[case["base"]]
    domain, problem = load(base / case["domain_file"], base / case["problem_file"], case["problem"])
    return compile_domain(domain), problem


def _same(got: object, want: object) -> bool:
    """Equal, floats at SHOP3's single precision; ints stay ints."""
    if isinstance(want, float) or isinstance(got, float):
        return type(got) is type(want) and math.isclose(got, want, rel_tol=1e-6)   # type: ignore[arg-type]
    if isinstance(want, list):
        return isinstance(got, list) and len(got) == len(want) and all(_same(g, w) for g, w in zip(got, want))
    if isinstance(want, dict):
        return isinstance(got, dict) and got.keys() == want.keys() and all(_same(got[k], want[k]) for k in want)
    return got == want and type(got) is type(want)


def _expected(case: dict, run: dict) -> dict:
    """SHOP3's answer plev must give: for iterative deepening without ``retract``, the answer SHOP3
    gives when it undoes every state change on backtracking, where that differs (its deepening then
    starts each depth from the state the previous one ended in: plans from another state)."""
    if run["which"].startswith("id") and not run["retract"]:
        for other in case["runs"]:
            if other.get("retract") and (other["which"], other["optimize_cost"], other["tree"]) == \
                    (run["which"], run["optimize_cost"], run["tree"]):
                return other
    return run


@pytest.mark.parametrize("encoding", ["indexed", "plain"])
@pytest.mark.parametrize("name, index", _runs())
def test_mode_matches_shop3(name: str, index: int, encoding: str) -> None:
    case = _case(name)
    run = _expected(case, case["runs"][index])
    assert run["status"] == "complete", run.get("error")
    program, problem = _loaded(name)
    found = find_plans(program, problem, ModeOptions(which=run["which"], optimize=run["optimize_cost"],
                                                     tree=run["tree"], encoding=encoding))
    assert [[step_json(s) for s in p.steps] for p in found.plans] == [p["steps"] for p in run["plans"]]
    for got, want in zip(found.plans, run["plans"]):
        assert _same([cost_json(c) for c in got.costs], want["costs"])
        assert _same(cost_json(got.total_cost), want["total_cost"])
    if run["tree"]:
        assert found.trees is not None
        assert _same(list(found.trees), run["trees"])


def test_the_recordings_cover_what_the_modes_differ_on() -> None:
    """At least 12 cases; in some the modes give other plans than :all (shallowest plans, branch and
    bound pruning, iterative deepening on a domain depth-first search never leaves)."""
    names = list(_recordings())
    assert len(names) >= 12
    differ = 0
    for name in names:
        runs = {(r["which"], r.get("optimize_cost"), r.get("tree"), r.get("retract")): r for r in _case(name)["runs"]}
        every = runs.get(("all", False, False, False))
        if every is None:
            continue
        differ += any(r["plans"] != every["plans"] for r in runs.values() if r["status"] == "complete")
    assert differ >= 10


# -- the command line and the API ----------------------------------------------------------


def _cli(*args: str):
    from click.testing import CliRunner

    from plev_cli.cli import main
    return CliRunner().invoke(main, list(args))


def _recorded(name: str, which: str, optimize: object, tree: bool) -> dict:
    return next(r for r in _case(name)["runs"] if (r["which"], r["optimize_cost"], r["tree"], r["retract"]) ==
                (which, optimize, tree, which.startswith("id")))


@pytest.mark.parametrize("which, optimize, args", [
    ("shallowest", False, []), ("all-shallowest", False, []), ("id-first", False, []), ("id-all", False, []),
    ("first", True, ["--optimize-cost"]), ("all", 13, ["--optimize-cost", "13"]),
    ("all-shallowest", True, ["--optimize-cost", "t"]), ("id-first", 13, ["--optimize-cost", "13"]),
])
def test_find_plans_command_gives_shop3s_answer(which: str, optimize: object, args: list[str]) -> None:
    path = str(DATA / "routes.lisp")
    result = _cli("find-plans", path, path, "--problem", "RING", "--which", which, *args, "--format", "json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    want = _recorded("routes-ring", which, optimize, False)
    assert [p["steps"] for p in doc["plans"]] == [p["steps"] for p in want["plans"]]
    assert [p["costs"] for p in doc["plans"]] == [p["costs"] for p in want["plans"]]
    assert doc.get("optimize_cost", False) == optimize


def test_find_plans_tree_is_shop3s_in_json_and_text() -> None:
    path = str(DATA / "routes.lisp")
    result = _cli("find-plans", path, path, "--problem", "RING", "--which", "all", "--optimize-cost", "--tree",
                  "--format", "json")
    assert result.exit_code == 0, result.output
    want = _recorded("routes-ring", "all", True, True)
    assert [p["tree"] for p in json.loads(result.stdout)["plans"]] == want["trees"]
    text = _cli("find-plans", path, path, "--problem", "RING", "--tree").stdout.splitlines()
    # the first plan's tree below it: the trip, reduced by its branch ONWARD, the first step at position 0
    assert text[5].strip() == "(TRIP D)  method 0 branch 1 ONWARD"
    assert text[6].strip() == "(!DRIVE A B) 4 #0"


@pytest.mark.parametrize("value", ["x", "inf", "nan", "1/0"])
def test_a_bound_that_is_not_a_number_is_one_error_line(value: str) -> None:
    result = _cli("find-plans", "race_restaurant", "door", "--optimize-cost", value)
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert result.exit_code == 2 and len(lines) == 1 and "--optimize-cost" in lines[0], result.output


def test_api_takes_the_same_options() -> None:
    from typing import get_args

    from plev_cli import api
    from plev_cli.shop2 import modes
    assert get_args(api.Which) == modes.WHICH
    path = DATA / "shopping.lisp"
    plans = api.find_plans(path, path, "GROCERIES", which="all", optimize=9)
    want = _recorded("shopping-groceries", "all", 9, False)
    assert [[step_json(s) for s in p.steps] for p in plans] == [p["steps"] for p in want["plans"]]
    files = api.read_problems(path, path, "GROCERIES")
    found = api.search(api.compile_domain(files.domain), files.problems[0], which="all", optimize=9, tree=True)
    assert found.trees is not None and list(found.trees) == _recorded("shopping-groceries", "all", 9, True)["trees"]


# -- -q: what domain files print --------------------------------------------------------------

TALKING = """(defun chatty (x) (format t "checking ~a~%" x) t)
(defdomain talk
  ((:operator (!move_base ?a ?b) ((at ?a)) ((at ?a)) ((at ?b)))
   (:method (go ?b) ((at ?a) (eval (chatty '?a))) ((!move_base ?a ?b)))))
(defproblem talk1 talk ((at here)) ((go there)))
"""


@pytest.mark.parametrize("command", [["find-plans", "{p}", "{p}"], ["plan", "--domain", "{p}", "--problem", "{p}"],
                                     ["evaluate", "--domain", "{p}", "--problem", "{p}"]])
def test_what_domains_print_goes_to_stderr_and_q_silences_it(tmp_path: Path, command: list[str]) -> None:
    path = tmp_path / "talk.lisp"
    path.write_text(TALKING)
    args = [a.format(p=path) for a in command]
    loud, quiet = _cli(*args), _cli("-q", *args)
    assert loud.exit_code == quiet.exit_code == 0, loud.output
    assert "checking HERE" in loud.stderr and "checking" not in loud.stdout
    assert "checking" not in quiet.stderr and "checking" not in quiet.stdout
    assert _cli(*args).stderr == loud.stderr   # -q silenced that run only


def test_iterative_deepening_keeps_one_time_limit_over_all_its_depths() -> None:
    """id-all on a space without end stops at the time limit (one limit for the whole deepening, not one
    per depth), with the plans of the depths it finished, shallowest first."""
    from plev_cli.shop2.search import SearchStats
    program, problem = _loaded("growing-from-zero")
    stats = SearchStats()
    found = find_plans(program, problem, ModeOptions(which="id-all", time_limit=0.5, stats=stats))
    assert stats.stopped == "time-limit"
    first = _recorded("growing-from-zero", "id-first", False, False)
    assert [[step_json(s) for s in p.steps] for p in found.plans[:2]] == [p["steps"] for p in first["plans"]]
    assert stats.elapsed < 5
