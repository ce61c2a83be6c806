"""Every case of SHOP3's recorded outputs (../shared/conformance): same plans, same order,
same costs.  The expected files are SHOP3 4.3.1's output, so a mismatch is a bug in plev."""

from __future__ import annotations

import json
import math
from functools import cache

import pytest
from conftest import CONFORMANCE, conformance_dir

from plev_cli.shop2.compiler import compile_domain
from plev_cli.shop2.loader import load_domain
from plev_cli.shop2.model import load_source
from plev_cli.shop2.search import SearchOptions, cost_json, find_plans, step_json


def _cases():
    if not CONFORMANCE.is_dir():
        return [pytest.param(None, marks=pytest.mark.skip(reason="no ../shared/conformance"))]
    return [pytest.param(p, id=f"{p.parent.parent.name}/{p.stem}")
            for p in sorted(CONFORMANCE.glob("*/expected/*.json"))]


@cache
def _program(path: str):
    domain, _ = load_domain(path)
    return compile_domain(domain)


@cache
def _problems(path: str):
    return {p.name: p for p in load_source(path).problems}


def same_value(got, exp) -> bool:
    """Equal, with floats compared at SHOP3's single precision; ints must stay ints."""
    if isinstance(exp, float) or isinstance(got, float):
        return isinstance(got, (int, float)) and isinstance(exp, (int, float)) and type(got) is type(exp) \
            and math.isclose(got, exp, rel_tol=1e-6, abs_tol=1e-6)
    if isinstance(exp, list):
        return isinstance(got, list) and len(got) == len(exp) and all(same_value(g, e) for g, e in zip(got, exp))
    return got == exp and type(got) is type(exp)


# SHOP3's own tests run every problem under two state representations and demand the same plans; we
# do the same, on every problem: the indexed encoding looks a goal's candidates up in argument indexes,
# the plain one scans its predicate's facts (plev_cli/shop2/state.py).


@pytest.mark.parametrize("encoding", ["indexed", "plain"])
@pytest.mark.parametrize("expected_file", _cases())
def test_matches_shop3(expected_file, encoding):
    root = conformance_dir()
    exp = json.loads(expected_file.read_text())
    suite = expected_file.parent.parent
    program = _program(str(suite / exp["domain_file"]))
    problem = _problems(str(suite / exp["problem_file"]))[exp["problem"]]
    plans = list(find_plans(program, problem, SearchOptions(which=exp["which"], encoding=encoding)))
    assert len(plans) == exp["plan_count"], f"{exp['problem']}: {len(plans)} plans, SHOP3 found {exp['plan_count']}"
    for n, (got, want) in enumerate(zip(plans, exp["plans"])):
        steps = [step_json(s) for s in got.steps]
        assert steps == want["steps"], f"plan {n}: steps differ from SHOP3's"
        assert same_value([cost_json(c) for c in got.costs], want["costs"]), f"plan {n}: costs differ"
        assert same_value(cost_json(got.total_cost), want["total_cost"]), f"plan {n}: total cost differs"
    assert root.is_dir()
