"""HDDL 1.0 (issue 18): the IPC 2020 feature tests and a handful of small IPC 2020 total-order problems
planned, printed in the IPC plan format and checked by the IPC's own verifier (pandaPIparser, in
../shared/tools; the tests that need it or the IPC data skip cleanly without them); the reader's rules
(total order, case, goal, either types, positioned errors) on small domains written here."""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import pytest
from click.testing import CliRunner

from plev_cli.cli import main
from plev_cli.errors import DomainError
from plev_cli.render.ipc import ipc_lines
from plev_cli.shop2 import hddl
from plev_cli.shop2.loader import load
from plev_cli.shop2.search import SearchOptions, SearchStats, find_plans

REPO = Path(__file__).resolve().parent.parent
IPC = REPO.parent / "shared" / "ipc2020"
FEATURES = IPC / "feature-tests"
VERIFIER = REPO.parent / "shared" / "tools" / "pandaPIparser" / "pandaPIparser"

needs_ipc = pytest.mark.skipif(not FEATURES.is_dir(), reason="the IPC 2020 data (../shared/ipc2020) is absent")
needs_verifier = pytest.mark.skipif(not VERIFIER.exists() or not FEATURES.is_dir(),
                                    reason="pandaPIparser or the IPC data (../shared) is absent")

# each feature test's problem and domain (empty-methods2 has no problem of its own: the one of
# empty-methods-empty-plan, whose domain it repeats, is its problem)
FEATURE_TESTS = [(name, name) for name in ("abort-iteration", "arguments", "constants", "empty-methods-empty-plan",
                                           "forall", "forall2", "only-primitive", "sortof", "synonymes")] + \
    [("empty-methods2", "empty-methods-empty-plan")]
# small problems of the total-order set, one per domain
SMALL = [("Transport", "pfile01.hddl"), ("Rover-GTOHP", "p01.hddl"), ("Childsnack", "p01.hddl"),
         ("Barman-BDI", "pfile01.hddl"), ("Towers", "pfile_01.hddl"), ("Blocksworld-GTOHP", "p01.hddl"),
         ("Snake", "pb01.snake.hddl")]


def _plan_text(domain: Path, problem: Path) -> str:
    d, p = load(domain, problem)
    plan = next(find_plans(d, p, SearchOptions(which="first", tree=True)))
    return "\n".join(ipc_lines(plan, hddl.spelling(domain, problem))) + "\n"


def _verified(domain: Path, problem: Path, plan: str, tmp_path: Path) -> bool:
    path = tmp_path / "plan.txt"
    path.write_text(plan)
    out = subprocess.run([str(VERIFIER), "-C", "--verify", str(domain), str(problem), str(path)],
                         capture_output=True, text=True, timeout=120).stdout
    return "Plan verification result: true" in out


def _actions(plan: str) -> list[str]:
    """The action lines of an IPC plan, without their ids, in id order."""
    body = plan[plan.index("==>") + 3:plan.index("root")]
    rows = [line.split(None, 1) for line in body.strip().splitlines()]
    return [row[1] if len(row) > 1 else "" for row in sorted(rows, key=lambda r: int(r[0]))]


@needs_verifier
@pytest.mark.parametrize("domain,problem", FEATURE_TESTS)
def test_each_feature_test_has_a_plan_the_ipc_verifier_accepts(domain, problem, tmp_path):
    d, p = FEATURES / f"{domain}-domain.hddl", FEATURES / f"{problem}.hddl"
    assert _verified(d, p, _plan_text(d, p), tmp_path)


@needs_ipc
@pytest.mark.parametrize("name", ["empty-methods-empty-plan", "forall", "only-primitive", "sortof"])
def test_the_feature_tests_plans_are_their_reference_plans(name):
    reference = FEATURES / "plans" / (name + (".hddl" if name == "sortof" else ".plan"))
    ours = _plan_text(FEATURES / f"{name}-domain.hddl", FEATURES / f"{name}.hddl")
    assert _actions(ours) == _actions(reference.read_text())


@needs_verifier
@pytest.mark.parametrize("folder,problem", SMALL)
def test_small_ipc_problems_have_verified_plans(folder, problem, tmp_path):
    d, p = IPC / "total-order" / folder / "domain.hddl", IPC / "total-order" / folder / problem
    assert _verified(d, p, _plan_text(d, p), tmp_path)


@needs_verifier
def test_find_plans_format_ipc_prints_a_verified_plan(tmp_path):
    d, p = FEATURES / "synonymes-domain.hddl", FEATURES / "synonymes.hddl"
    result = CliRunner().invoke(main, ["find-plans", str(d), str(p), "--format", "ipc"])
    assert result.exit_code == 0, result.output
    # four tasks, each decomposed into noop1 then noop2: eight actions, four method lines
    assert _actions(result.output) == ["noop1", "noop2"] * 4
    assert len(re.findall(r" -> sequence[1-4] ", result.output)) == 4
    assert _verified(d, p, result.output, tmp_path)


# ---------------------------------------------------------------------------------------
# the reader's rules on domains written here

DOMAIN = """(define (domain Shop)
  (:requirements :typing :hierarchy)
  (:types Robot - Agent Place Tool - object)
  (:predicates (At ?a - Agent ?p - Place) (Link ?p ?q - Place))
  (:task Go :parameters (?a - agent ?to - place))
  (:method M-There :parameters (?a - agent ?to - place)
    :task (go ?a ?to) :precondition (at ?a ?to) :ordered-subtasks (and))
  (:method M-Step :parameters (?a - agent ?from ?via ?to - place)
    :task (GO ?a ?to)
    :precondition (and (at ?a ?from) (not (= ?via ?from)))
    :subtasks (and (t2 (go ?a ?to)) (t1 (move ?a ?from ?via)))
    :ordering (and (< t1 t2)))
  (:action Move :parameters (?a - (either robot agent) ?p ?q - place)
    :precondition (and (at ?a ?p) (link ?p ?q))
    :effect (and (not (at ?a ?p)) (at ?a ?q))))
"""

PROBLEM = """(define (problem P) (:domain shop)
  (:objects r1 - robot a b c - Place)
  (:htn :parameters () :ordered-subtasks (and (go r1 c)))
  (:init (at r1 a) (link a b) (link b c) (link b a))
  {goal})
"""


def _files(tmp_path: Path, domain: str = DOMAIN, problem: str = PROBLEM.format(goal="")) -> tuple[Path, Path]:
    d, p = tmp_path / "d.hddl", tmp_path / "p.hddl"
    d.write_text(domain)
    p.write_text(problem)
    return d, p


def _steps(d: Path, p: Path) -> tuple[tuple[object, ...], ...] | None:
    domain, problem = load(d, p)
    plan = next(find_plans(domain, problem, SearchOptions(which="first")), None)
    return None if plan is None else plan.steps


def test_names_are_case_insensitive_and_either_types_and_subtypes_are_facts(tmp_path):
    d, p = _files(tmp_path)
    domain, problem = load(d, p)
    facts = {tuple(f) for f in problem.state}
    # r1 is a robot, so an agent, an (either agent robot) and an object
    assert {("ROBOT", "R1"), ("AGENT", "R1"), ("(EITHER AGENT ROBOT)", "R1"), ("OBJECT", "R1")} <= facts
    # a -> b (the unbound ?via bound by the place facts, b the first that is not a), then b -> c
    assert _steps(d, p) == (("!MOVE", "R1", "A", "B"), ("!MOVE", "R1", "B", "C"))


def test_the_goal_is_checked_on_the_final_state(tmp_path):
    assert _steps(*_files(tmp_path, problem=PROBLEM.format(goal="(:goal (at r1 c))"))) is not None
    assert _steps(*_files(tmp_path, problem=PROBLEM.format(goal="(:goal (and (at r1 c) (at r1 a)))"))) is None


@needs_ipc
def test_recursion_that_meets_its_task_in_the_same_state_is_cut():
    # abort-iteration: task1's first method is task1 again, then noop (left recursion: the task
    # network grows, so no search node repeats); task1 met again in the same state below itself is
    # a dead end, once, and the second method's plan is the only one
    domain, problem = load(FEATURES / "abort-iteration-domain.hddl", FEATURES / "abort-iteration.hddl")
    stats = SearchStats()
    plans = list(find_plans(domain, problem, SearchOptions(which="all", stats=stats)))
    assert [plan.steps for plan in plans] == [(("!NOOP", "A"),)]
    assert stats.loop_cutoffs == 1 and stats.depth_cutoffs == 0


def _error(tmp_path: Path, domain: str, problem: str = PROBLEM.format(goal="")) -> str:
    d, p = _files(tmp_path, domain, problem)
    with pytest.raises(DomainError) as e:
        load(d, p)
    return str(e.value)


def _line_col(text: str, needle: str) -> str:
    before = text[:text.index(needle)]
    return f"{before.count(chr(10)) + 1}:{len(before) - before.rfind(chr(10))}"


def test_a_partial_order_is_a_positioned_error(tmp_path):
    text = DOMAIN.replace("(< t1 t2)", "")
    message = _error(tmp_path, text)
    assert "not totally ordered" in message and "no order between t2 and t1" in message
    assert f"d.hddl:{_line_col(text, '(and ))')}:" in message


def test_unknown_subtasks_and_types_are_positioned_errors(tmp_path):
    text = DOMAIN.replace("(t1 (move ?a ?from ?via))", "(t1 (fly ?a ?from ?via))")
    message = _error(tmp_path, text)
    assert "fly is neither a task nor an action" in message and f"d.hddl:{_line_col(text, '(fly')}:" in message
    message = _error(tmp_path, DOMAIN, PROBLEM.format(goal="").replace("a b c - Place", "a b c - room"))
    assert "undefined PDDL type ROOM" in message and "p.hddl:" in message


def test_find_plans_recognises_hddl_by_content(tmp_path):
    d, p = _files(tmp_path)
    result = CliRunner().invoke(main, ["find-plans", str(d), str(p), "--format", "ipc"])
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert lines[:3] == ["==>", "0 move r1 a b", "1 move r1 b c"]   # as the files first spell them
    assert lines[3] == "root 2" and lines[-1] == "<=="
    assert lines[4].startswith("2 Go r1 c -> M-Step ")


def test_a_shop2_plan_prints_in_the_ipc_format_too():
    result = CliRunner().invoke(main, ["find-plans", str(REPO / "shop2_domains" / "basic.lisp"),
                                       str(REPO / "shop2_domains" / "basic.lisp"), "--format", "ipc"])
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert lines[0] == "==>" and lines[-1] == "<=="
    actions = [line for line in lines if re.match(r"\d+ ", line) and " -> " not in line]
    methods = [line for line in lines if " -> " in line]
    # basic.lisp's first plan (its header says so): move, pick, move, place with the right gripper;
    # fetch by the in-gripper branch, each move a go task of its own
    assert actions == ["0 move hallway kitchen", "1 pick cup right-gripper kitchen", "2 move kitchen dining-room",
                       "3 place cup right-gripper dining-room"]
    assert lines[5] == "root 4" and methods[0] == "4 fetch cup dining-room -> in-gripper 5 1 6 3"
    # every id a method line names is an action or a task of another method line
    ids = {line.split()[0] for line in actions + methods}
    for line in methods:
        assert set(line.split(" -> ")[1].split()[1:]) <= ids


# ---------------------------------------------------------------------------------------
# PlEv on an HDDL problem: the thesis's choice among the decompositions

DATA = Path(__file__).resolve().parent / "data" / "hddl"
TRANSPORT = IPC / "total-order" / "Transport" / "domain.hddl"


@pytest.mark.skipif(not TRANSPORT.exists(), reason="the IPC 2020 Transport domain (../shared/ipc2020) is absent")
def test_evaluate_an_hddl_problem_m3_uses_both_trucks_where_m1_uses_one():
    # transport-two-trucks: a package in city_loc_0 and one in city_loc_2, both for city_loc_1 where
    # both trucks wait; every drive 10 s, every pick_up and drop 2 s (transport-durations.csv), a truck
    # the one resource its actions hold (transport-resources.json).  Fetching one package is 10+2+10+2
    # = 24 s; every plan has 8 steps and 48 s in sequence; with one truck the fetches run one after the
    # other (48 s), with two at once (24 s).
    args = ["evaluate", "--domain", str(TRANSPORT), "--problem", str(DATA / "transport-two-trucks.hddl"),
            "--durations", str(DATA / "transport-durations.csv"), "--resources",
            str(DATA / "transport-resources.json"), "--schedule", "earliest"]
    result = CliRunner().invoke(main, [*args, "--format", "json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.output)
    plans = {p["plan"]: p for p in doc["plans"]}
    m1, m3 = plans[doc["best"]["steps"]], plans[doc["best"]["parallel"]]

    def trucks(plan):
        return {a["args"][0] for a in plan["actions"] if a["op"] != "!NOOP"}

    assert m1["n_steps"] == m3["n_steps"] == 8 and m1["sequential"] == m3["sequential"] == 48.0
    # --schedule earliest chose by parallel_earliest ("parallel" is the nested schedule's, whatever --schedule says)
    assert len(trucks(m1)) == 1 and m1["parallel_earliest"] == 48.0
    assert trucks(m3) == {"TRUCK_A", "TRUCK_B"} and m3["parallel_earliest"] == 24.0
    text = CliRunner().invoke(main, args)
    assert text.exit_code == 0, text.output
    assert re.search(rf"M1 steps\s+#{m1['plan']}\s", text.output)
    assert re.search(rf"M3 parallel\s+#{m3['plan']}\s", text.output)


def test_a_methods_first_action_has_its_precondition_pulled_up(tmp_path):
    # M-Step's subtasks sorted: (move ?a ?from ?via) first, so move's precondition (at ?a ?p)
    # (link ?p ?q) in M-Step's variables, and its parameter types, join M-Step's own precondition
    domain, _ = load(*_files(tmp_path))
    step = next(m for m in domain.methods["GO"] if m.branches[0].label == "M-STEP")
    pre = [list(c) if isinstance(c, list) else c for c in step.branches[0].pre]
    assert ["AT", "?A", "?FROM"] in pre and ["LINK", "?FROM", "?VIA"] in pre
    assert ["(EITHER AGENT ROBOT)", "?A"] in pre
    # the method's own conditions come first
    assert pre.index(["LINK", "?FROM", "?VIA"]) > pre.index(["NOT", ["=", "?VIA", "?FROM"]])
