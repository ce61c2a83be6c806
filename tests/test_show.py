"""``plev show`` (plev_cli/analysis/decomposition.py, render/inside_out.py): a plan's decomposition tree, listing,
schedule and duration sources, for the plan numbers plev plan prints (distinct plans, planner order, from 1)."""

import json
import re

import pytest
from click.testing import CliRunner

from plev_cli.analysis import decomposition as dec
from plev_cli.cli import main
from plev_cli.evaluator.pipeline import Sources, evaluate_problem, plan_problem
from plev_cli.render.listing import header


@pytest.fixture(scope="module")
def door():
    planned = plan_problem(Sources("door"))
    return planned, evaluate_problem(Sources("door"), planned=planned)


def tasks_of(nodes) -> list[str]:
    out = []
    for n in nodes:
        out.append(n.task)
        out += tasks_of(n.children)
    return out


def test_tree_leaves_are_the_plans_steps_in_order(door):
    planned, ev = door
    # the thesis's door scenario has 27 distinct plans (thesis-results.md §4); check the first, the M3 choice
    # and the last: the visible primitive tasks of the tree are the plan's actions, numbered 1..n in order
    assert len(ev.plans) == 27
    m3 = ev.choices["parallel"] + 1
    for number in (1, m3, 27):
        roots = dec.first_decomposition(planned.loaded, number)
        plan = ev.plans[number - 1]
        steps = [n for n in dec.leaves(roots) if not n.internal]
        assert [n.step for n in steps] == list(range(plan.n_steps))
        assert [n.task for n in steps] == ["(" + " ".join((a.op, *a.args)) + ")" for a in plan.actions]
    assert dec.first_decomposition(planned.loaded, 28) is None


def test_the_m3_door_plan_goes_through_the_narrow_door_torso_lowered_first(door):
    # thesis 6.2, Listing 6.3: M3's door plan is category 1.1 — narrow door, torso lowered at the start
    planned, ev = door
    roots = dec.first_decomposition(planned.loaded, ev.choices["parallel"] + 1)
    tasks = tasks_of(roots)
    assert tasks[0] == "(DRIVE_TO PREMANIPULATIONAREASOUTHTABLE4)"
    traverse = [t for t in tasks if t.startswith("(TRAVERSE_DOOR")]
    assert len(traverse) == 1 and "NARROW" in traverse[0]
    first_drive = next(i for i, t in enumerate(tasks) if t.startswith("(!MOVE_BASE_PARAM"))
    assert tasks.index("(!MOVE_TORSO TORSODOWNPOSTURE)") < first_drive
    reduced = [n for n in _walk(roots) if n.method is not None]
    # every reduction names its method (from 1), the branch taken and where the method is written
    assert all(n.method >= 1 and n.branch and re.fullmatch(r".*race_restaurant\.lisp:\d+", n.where) for n in reduced)


def _walk(nodes):
    for n in nodes:
        yield n
        yield from _walk(n.children)


def test_show_prints_tree_listing_schedule_and_sources(door):
    _, ev = door
    number = ev.choices["parallel"] + 1
    r = CliRunner().invoke(main, ["show", "--problem", "door", "--plan", str(number)])
    assert r.exit_code == 0, r.output
    out = r.output
    assert out.startswith(f"door: plan #{number}\n")
    assert header(ev.plans[number - 1]) in out  # "Plan with 63.8 (74.5) cost and 6 steps:"
    assert "Plan with 63.8 (74.5) cost and 6 steps:" in out
    assert "method #1, branch" in out and "Schedule (nested): 63.8 s parallel, 74.5 s sequential" in out
    assert re.search(r"^Durations: 6 from the durations CSV .*thesis\.csv \[csv\]$", out, re.M)
    # the tuck starts with the torso, after the blind move (10.9211875 s)
    assert "10.92 │ 21.67" in out


def test_show_json_agrees_with_evaluate_for_every_plan():
    ev = json.loads(CliRunner().invoke(main, ["evaluate", "--problem", "attend_table4", "--format", "json"]).output)
    for number, plan in enumerate(ev["plans"], start=1):
        r = CliRunner().invoke(main, ["show", "--problem", "attend_table4", "--plan", str(number),
                                      "--format", "json"])
        assert r.exit_code == 0, r.output
        doc = json.loads(r.output)
        assert doc["plan"] == number and doc["parallel"] == plan["parallel"]
        assert [(a["op"], a["args"], a["source"]) for a in doc["actions"]] == \
            [(a["op"], a["args"], a["source"]) for a in plan["actions"]]
        leaves = [n["step"] for n in _json_leaves(doc["tree"]) if not n["internal"]]
        assert leaves == list(range(1, len(plan["actions"]) + 1))


def _json_leaves(nodes):
    for n in nodes:
        if "children" in n:
            yield from _json_leaves(n["children"])
        else:
            yield n


def test_a_plan_number_out_of_range_is_one_line():
    r = CliRunner().invoke(main, ["show", "--problem", "attend_table4", "--plan", "9"])
    # attend table 4 has three distinct plans A, B, C (thesis §4)
    assert r.exit_code == 2 and r.output.strip() == \
        "plev: error: --plan: attend_table4 has 3 distinct plans; there is no plan #9"


def _printed(renderable, width: int) -> list[str]:
    from rich.console import Console

    console = Console(width=width, color_system=None)
    with console.capture() as cap:
        console.print(renderable)
    return [line.rstrip() for line in cap.get().splitlines()]


def test_fitted_table_wraps_between_tokens_never_inside_one():
    from plev_cli.render.fitted import FittedTable

    table = FittedTable("T", ("#", "action"), [("1", "AAAA BBBB CCCC")], wrapped=("action",), right=("#",))
    # boxed: 3 * 2 + 1 = 7 columns of rules and padding, "#" 1 wide, action at least 6 ("action") -> 14;
    # at 17 the action column gets 17 - 7 - 1 = 9: "AAAA BBBB" then "CCCC"
    boxed = _printed(table, 17)
    assert "┃ # ┃ action    ┃" in boxed and "│ 1 │ AAAA BBBB │" in boxed and "│   │ CCCC      │" in boxed
    # at 12 the boxed layout (14) does not fit; borderless takes 2 between the two columns: 12 - 2 - 1 = 9
    assert _printed(table, 12) == ["T", "#  action", "1  AAAA BBBB", "   CCCC"]
    # at 8 not even the borderless one (1 + 2 + 6 = 9) fits: one line per row, wrapped at tokens
    # ("1. action" is 9 wide and "AAAA BBBB" too, so each word goes on a line of its own)
    assert _printed(table, 8) == ["T", "1.", "action", "AAAA", "BBBB", "CCCC"]


def test_show_at_80_columns_splits_no_name(door):
    _, ev = door
    number = ev.choices["parallel"] + 1
    r = CliRunner().invoke(main, ["show", "--problem", "door", "--plan", str(number)], env={"COLUMNS": "80"})
    assert r.exit_code == 0, r.output
    table = r.output[r.output.index("Schedule ("):r.output.index("\nDurations:")].splitlines()
    assert all(len(line.rstrip()) <= 80 for line in table)
    words = {w for line in table for w in line.split()}
    for action in ev.plans[number - 1].actions:
        for token in (action.op, *action.args):
            assert str(token) in words, token  # every symbol whole, on one line
