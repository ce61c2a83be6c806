"""The public Python API (plev_cli.api) without click: one test (at least) per function."""

from __future__ import annotations

import ast
import importlib
import os
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from plev_cli import api
from plev_cli.errors import PlanningError
from plev_cli.evaluator.durations.sources import TxxStore

DT = 0.1  # a coarse physics step keeps the suite fast

# Two methods for one task: SHOP2 tries a task's methods in the order the domain defines them (SHOP3
# manual, "Methods"), so --which all gives the walk first, then the two legs; each operator costs 1.
TINY = """
(defdomain tiny (
  (:operator (!go ?from ?to) ((at ?from)) ((at ?from)) ((at ?to)))
  (:method (travel ?from ?to) walk () ((!go ?from ?to)))
  (:method (travel ?from ?to) two-legs () ((!go ?from middle) (!go middle ?to)))))
(defproblem trip tiny ((at home)) ((travel home work)))
"""


def _rows(store) -> list[tuple]:
    with sqlite3.connect(store) as con:
        return con.execute('SELECT operator, arguments, outcome, start, "end", duration, run FROM experience '
                           "ORDER BY id").fetchall()


def test_find_plans_gives_every_method_in_definition_order(tmp_path):
    domain = tmp_path / "tiny.lisp"
    domain.write_text(TINY)
    plans = api.find_plans(domain, domain, which="all")
    assert [p.steps for p in plans] == [(("!GO", "HOME", "WORK"),),
                                        (("!GO", "HOME", "MIDDLE"), ("!GO", "MIDDLE", "WORK"))]
    assert [float(p.total_cost) for p in plans] == [1.0, 2.0]
    assert [p.steps for p in api.find_plans(domain, domain)] == [plans[0].steps]  # which="first"


def test_find_plans_takes_the_shipped_names_as_the_cli_does():
    """``plev find-plans race_restaurant door`` and the API agree on what the names mean."""
    root = Path(__file__).resolve().parent.parent
    by_name = api.find_plans("race_restaurant", "door", which="all")
    by_path = api.find_plans(root / "shop2_domains/race_restaurant.lisp", root / "problems/door.lisp", which="all")
    assert by_name and [p.steps for p in by_name] == [p.steps for p in by_path]


def test_every_public_name_comes_from_the_module_its_table_names():
    """api/__init__.py's _MODULES, __all__ and its TYPE_CHECKING imports list the same names, each the one
    its module exports (so a type checker and a user see the same API)."""
    listed = {name for names in api._MODULES.values() for name in names}
    assert listed == set(api.__all__) and len(api.__all__) == len(listed)
    for module, names in api._MODULES.items():
        assert set(names) == set(importlib.import_module(f"plev_cli.api.{module}").__all__), module
        for name in names:
            assert getattr(api, name) is getattr(importlib.import_module(f"plev_cli.api.{module}"), name)
    tree = ast.parse(Path(api.__file__).read_text())
    guarded = next(n for n in tree.body if isinstance(n, ast.If) and getattr(n.test, "id", "") == "TYPE_CHECKING")
    imported = {(n.module, a.name) for n in guarded.body if isinstance(n, ast.ImportFrom) for a in n.names}
    assert imported == {(f"plev_cli.api.{m}", name) for m, names in api._MODULES.items() for name in names}
    with pytest.raises(AttributeError, match="no attribute 'evaluate_problem'"):
        api.evaluate_problem  # noqa: B018 (what lies behind the API is not part of it)


def test_the_api_and_the_commands_type_check_strictly():
    """mypy --strict over plev_cli/api, the CLI and its commands: no error (the simulator is plev_sim, the
    repository's sim/, given to mypy under that name).  mypy's cache stays in the checkout between runs,
    as ``make lint``'s does (mypy re-checks whatever changed; a cold run costs tens of seconds), and so
    does the link that names sim/ plev_sim (a path that moved would make every cached module stale)."""
    root = Path(__file__).resolve().parent.parent
    cache = root / ".mypy_cache" / "api-strict"
    stubs = cache / "path"
    stubs.mkdir(parents=True, exist_ok=True)
    if not (stubs / "plev_sim").is_symlink():
        (stubs / "plev_sim").symlink_to(root / "sim", target_is_directory=True)
    env = dict(os.environ, MYPYPATH=str(stubs))
    done = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--follow-imports=silent", f"--cache-dir={cache}",
                           "plev_cli/api", "plev_cli/cli.py", "plev_cli/commands"],
                          cwd=root, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr


def test_evaluate_the_door_scenario():
    ev = api.evaluate("door")
    assert len(ev.plans) == 27  # thesis ch. 6.2: 27 distinct plans for the door scenario
    assert ev.chosen("steps").n_steps == 5  # M1 (SHOP2's choice): the 5-step plan through the wide door
    assert any("NEARAREADOORWIDEHALLWAY" in step for step in ev.chosen("steps").steps)


def test_execute_stores_exactly_what_it_logs(tmp_path):
    store, log = tmp_path / "exp.sqlite", tmp_path / "run.csv"
    done = api.execute("attend_table1", plan=1, dt=DT, noise=False, store=str(store), log=str(log))
    assert done.executed.succeeded and done.log == log and done.pictures == ()
    records = {r.index: r for r in done.executed.result.records}
    assert sorted(records) == list(range(len(done.plan.actions)))
    for i, before in enumerate(done.executed.episode.predecessors):  # the nested schedule was respected
        assert all(records[j].end <= records[i].start for j in before)
    copy = tmp_path / "copy.sqlite"
    TxxStore(copy).import_log(log)  # the log, imported later, gives the store the same experiences
    assert _rows(copy) == _rows(store) and len(_rows(store)) == len(done.plan.actions)


def test_execute_a_plan_the_problem_does_not_have_is_a_user_error():
    with pytest.raises(PlanningError, match="no plan #99"):
        api.execute("attend_table1", plan=99, dt=DT)


def test_learn_runs_the_closed_loop_without_click(tmp_path):
    """Thesis ch. 6.2 / fig. 5.2: from an empty store the robot explores, then settles on the narrow door."""
    # durations="none": no prior, so every action the store has not seen costs 0 (the thesis's loop)
    learned = api.learn(["door"], runs=8, store=str(tmp_path / "exp.sqlite"), durations="none", dt=DT, seed=5)
    rounds = learned.rounds[0]
    assert rounds[0].predicted == 0.0 and rounds[0].unknown == 6  # nothing known: every action costs 0
    assert all(r.outcome == "success" for r in rounds)
    assert len({r.plan for r in rounds[-3:]}) == 1 and rounds[-1].unknown == 0
    settled = learned.final[0].plans[rounds[-1].plan - 1].steps
    assert any("NEARAREADOORNARROWHALLWAY" in step for step in settled)
    assert len(learned.outcomes) == 8 and len(_rows(learned.store)) == sum(len(o.rows) for o in learned.outcomes)


def test_learn_in_two_processes_gives_the_same_store_and_rounds(tmp_path):
    """Every plan of three problems each round: independent episodes, spread over two simulators (episode k
    of a round on worker k mod 2).  serve_pepper_mill4 starts with a pepper mill on the tray, so the
    workers run door plans after scenes that held an object, in another order than one process does.  One
    round (its every plan is an episode): rounds that follow one another are test_sim_cli's (20 of them)."""
    problems = ["door", "serve_pepper_mill4", "attend_table4"]
    one = api.learn(problems, runs=1, explore="all", store=str(tmp_path / "one.sqlite"), dt=DT, seed=3)
    two = api.learn(problems, runs=1, explore="all", store=str(tmp_path / "two.sqlite"), dt=DT, seed=3, workers=2)
    assert _rows(one.store) == _rows(two.store) and len(_rows(one.store)) > 100
    assert one.rounds == two.rounds
    assert [[o.log for o in one.outcomes]] == [[o.log for o in two.outcomes]]


def test_learn_under_several_seeds_measures_each_choice_once_per_seed(tmp_path):
    one = api.learn(["attend_table1"], runs=3, seeds=3, seed=7, store=str(tmp_path / "one.sqlite"), dt=DT)
    assert [(o.episode.seed, o.episode.run) for o in one.outcomes] == [(s, r) for r in range(3) for s in (7, 8, 9)]
    run_ids = [o.episode.run_id for o in one.outcomes]
    assert len(set(run_ids)) == 9 and all(f"/seed{o.episode.seed}/run{o.episode.run}/" in o.episode.run_id
                                         for o in one.outcomes)
    assert {row[-1] for row in _rows(one.store)} == set(run_ids)  # every execution's rows were stored
    two = api.learn(["attend_table1"], runs=3, seeds=3, seed=7, store=str(tmp_path / "two.sqlite"), dt=DT, workers=2)
    assert _rows(one.store) == _rows(two.store) and one.rounds == two.rounds
