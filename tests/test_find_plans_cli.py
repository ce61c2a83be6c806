"""``plev find-plans`` through click's CliRunner: output shapes and one-line errors."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from plev_cli.cli import main
from plev_cli.paths import DOMAINS

BASIC = str(DOMAINS / "basic.lisp")


def run(*args):
    return CliRunner().invoke(main, list(args))


def test_json_has_the_conformance_shape():
    r = run("find-plans", BASIC, BASIC, "--which", "all", "--format", "json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert set(d) >= {"plans", "plan_count", "timing_s"}
    assert d["plan_count"] == len(d["plans"]) >= 1
    assert set(d["timing_s"]) == {"all"}
    for p in d["plans"]:
        assert set(p) >= {"steps", "costs", "total_cost"}
        assert all(s[0].startswith("!") and s[0] == s[0].upper() for s in p["steps"])
        assert p["total_cost"] == pytest.approx(sum(p["costs"]))


def test_tree_names_task_method_and_branch():
    r = run("find-plans", BASIC, BASIC, "--format", "json", "--tree")
    tree = json.loads(r.output)["plans"][0]["tree"]
    assert tree and {"task", "method", "children"} == set(tree[0])
    assert {"label", "method_index", "branch_index"} == set(tree[0]["method"])


def test_text_output_lists_plans():
    r = run("find-plans", BASIC, BASIC)
    assert r.exit_code == 0
    assert "Totals: Plans" in r.output and "(!MOVE HALLWAY KITCHEN) 1.0" in r.output


@pytest.mark.parametrize("content, message", [
    ("(defdomain x ((:operator (!a) () () ()))", "this ( is never closed"),
    ("(defdomain x ((:oprator (!a) () () ())))\n(defproblem p x () ((!a)))", "unknown domain item keyword"),
    ("(defdomain x ((:operator (!a ?x) () () ())))\n(defproblem p x () ((!a)))", "argument"),
    ("(defdomain x ((:operator (!a) () () ())))\n(defproblem p x () ((b)))", "has no method or operator"),
    ("(defdomain x ((:method (m) ((call system \"ls\")) ())))\n(defproblem p x () ((m)))", "not allowed"),
])
def test_user_errors_are_one_line_with_location_and_exit_2(tmp_path, content, message):
    f = tmp_path / "bad.lisp"
    f.write_text(content)
    r = run("find-plans", str(f), str(f))
    assert r.exit_code == 2
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert len(lines) == 1, r.output
    assert lines[0].startswith(str(f) + ":") and message in lines[0]
    assert "Traceback" not in r.output


def test_missing_file(tmp_path):
    r = run("find-plans", str(tmp_path / "nope.lisp"), str(tmp_path / "nope.lisp"))
    assert r.exit_code == 2 and "no such file" in r.output


def test_recursion_forever_ends_at_depth_limit(tmp_path):
    f = tmp_path / "loop.lisp"
    f.write_text("(defdomain r ((:method (loop) () ((loop)))))\n(defproblem p r () ((loop)))")
    r = run("find-plans", str(f), str(f), "--depth-limit", "300")
    # (loop) → ((loop)) repeats the root's state and network: the loop check cuts it
    assert r.exit_code == 2 and "repeat an earlier state and task network" in r.output
    f.write_text("(defdomain r ((:operator (!a) () () ()) (:method (loop) () ((loop) (!a)))))\n"
                 "(defproblem p r () ((loop)))")
    r = run("find-plans", str(f), str(f), "--depth-limit", "300")   # left recursion: the network grows
    assert r.exit_code == 2 and "depth limit of 300" in r.output


def test_problem_set_runs_each_member_and_ignored_forms_are_noted_only_with_v(tmp_path):
    f = tmp_path / "set.lisp"
    f.write_text("(in-package :shop-user)\n(defdomain s ((:operator (!a ?x) () () ())))\n"
                 "(defproblem p1 s () ((!a 1)))\n(defproblem p2 s () ((!a 2)))\n(def-problem-set both (p1 p2))\n")
    r = CliRunner().invoke(main, ["find-plans", str(f), str(f), "--problem", "both",
                                 "--format", "json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["problem_set"] == "BOTH"
    assert [x["plans"][0]["steps"] for x in d["results"]] == [[["!A", 1]], [["!A", 2]]]
    assert "(in-package ...) not run" not in r.stderr   # quiet by default
    r = CliRunner().invoke(main, ["-v", "find-plans", str(f), str(f), "--problem", "both", "--format", "json"])
    assert "(in-package ...) not run" in r.stderr
