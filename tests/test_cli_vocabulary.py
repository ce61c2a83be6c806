"""One vocabulary across the commands (issue 10.4, 10.5, 11 D12): the same --metric values everywhere,
--deadline as an alias, one error style, quiet by default, tables that fit, plev problems."""

from __future__ import annotations

import json
import math
import re
import shlex

import click
import pytest
from click.testing import CliRunner

from plev_cli import paths
from plev_cli.analysis.catalogue import describe, shipped_problems
from plev_cli.cli import main
from plev_cli.commands import COMMANDS
from plev_cli.commands.common import escape
from plev_cli.evaluator.choice.metrics import Deadline, MetricError, Quantile, ThesisMetric, parse_metric, with_deadline
from plev_cli.render.json import dumps

# every command that chooses a plan, with the arguments that make it run on the door scenario
CHOOSERS = {
    "evaluate": ["evaluate", "--problem", "door"],
    "gantt": ["gantt", "--problem", "door"],
    "execute": ["execute", "--problem", "door", "--no-noise"],
    "learn": ["learn", "--problem", "door", "--runs", "1"],
}


def run(*args: str, **env: str):
    return CliRunner(env=env or None).invoke(main, list(args))


# --------------------------------------------------------------------------- the metric vocabulary


@pytest.mark.parametrize("text, deterministic", [("steps", "steps"), ("M1", "steps"), ("m2", "sequential"),
                                                 ("Sequential", "sequential"), ("M3", "parallel"),
                                                 ("parallel", "parallel")])
def test_deterministic_names_and_their_aliases(text, deterministic):
    assert parse_metric(text) is ThesisMetric(deterministic)


def test_deviation_aware_metrics_parse_to_their_kind_and_value():
    assert parse_metric("quantile:0.95") == Quantile(0.95)
    assert parse_metric("deadline:50") == Deadline(50.0)
    assert str(parse_metric("quantile:0.95")) == "quantile:0.95" and str(parse_metric("M3")) == "parallel"
    with pytest.raises(MetricError):
        parse_metric("quantile:1.5")  # a level must lie strictly between 0 and 1


def test_deadline_is_an_alias_and_a_different_metric_with_it_is_an_error():
    alias = with_deadline(None, 50.0)
    assert alias == parse_metric("deadline:50")
    assert with_deadline(parse_metric("deadline:50"), 50.0) == alias  # the same thing said twice
    with pytest.raises(MetricError, match="conflicts"):
        with_deadline(parse_metric("M1"), 50.0)


@pytest.mark.parametrize("command", sorted(CHOOSERS))
def test_every_choosing_command_rejects_a_bad_metric_in_one_line(command):
    r = run(*CHOOSERS[command], "--metric", "fastest")
    assert r.exit_code == 2
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("plev: error: --metric: 'fastest' is not one of "
                                                   "steps|sequential|parallel|M1|M2|M3|quantile:Q|deadline:D")
    assert r.stdout == ""


@pytest.mark.parametrize("command", ["evaluate", "gantt"])
def test_metric_aliases_choose_the_same_plan(command):
    by_alias = run(*CHOOSERS[command], "--metric", "M2", "--format", "json")
    by_name = run(*CHOOSERS[command], "--metric", "sequential", "--format", "json")
    assert by_alias.exit_code == 0, by_alias.output
    assert json.loads(by_alias.stdout) == json.loads(by_name.stdout)


@pytest.mark.parametrize("command", ["evaluate", "gantt"])
def test_deadline_conflicting_with_metric_is_an_option_error(command):
    r = run(*CHOOSERS[command], "--metric", "M1", "--deadline", "50")
    assert r.exit_code == 2 and r.stderr.startswith("plev: error: --deadline: ") and "conflicts" in r.stderr
    assert len(r.stderr.splitlines()) == 1


# --------------------------------------------------------------------------- one error style


@pytest.mark.parametrize("args, start", [
    (["evaluate", "--frobnicate"], "plev: error: No such option '--frobnicate'"),
    (["sensitivity", "--problem", "door"], "plev: error: Missing option '--vary'"),
    (["evaluate", "--samples", "3"], "plev: error: --samples: 3 is not in the range"),
    (["evaluate", "--unknown", "maybe"], "plev: error: --unknown: "),
    (["no-such-command"], "plev: error: No such command 'no-such-command'"),
    (["-v", "-q", "problems"], "plev: error: -v and -q exclude each other"),
])
def test_click_usage_errors_are_one_line_exit_2(args, start):
    r = run(*args)
    assert r.exit_code == 2, r.output
    assert r.stderr.startswith(start) and len(r.stderr.splitlines()) == 1, r.stderr
    assert "Usage:" not in r.output and "Traceback" not in r.output


def test_a_mistake_inside_a_file_is_located_and_printed_verbatim(tmp_path):
    # issue 11 D12: rich turned ':100:' into an emoji; the line must come out as written
    bad = tmp_path / "bad.lisp"
    bad.write_text("\n" * 99 + "(defproblem x race_restaurant ((foo)) ((bar))))\n")
    r = run("evaluate", "--problem", str(bad))
    assert r.exit_code == 2
    # line 100, column 47: the closing parenthesis after the balanced form (46 characters)
    assert r.stderr == f"{bad}:100:47: unbalanced ')'\n"


def test_control_characters_in_an_error_are_escaped():
    r = run("evaluate", "--problem", "bad\x1b[31mname\u2028x")
    assert r.exit_code == 2
    line = r.stderr.rstrip("\n")
    assert "\x1b" not in line and "\u2028" not in line and "\n" not in line
    assert line.startswith("plev: error: --problem: no such problem or file bad\\x1b[31mname\\u2028x")
    assert escape("a\tb\x00c") == "a\\tb\\x00c"


# --------------------------------------------------------------------------- quiet by default


def test_quiet_by_default_notes_with_v_nothing_with_q(tmp_path):
    out = tmp_path / "door.svg"
    plain = run("gantt", "--problem", "door", "--out", str(out))
    assert plain.exit_code == 0, plain.output
    assert plain.stderr == f"plev: wrote {out} (Gantt chart)\n"  # what it did, nothing more
    quiet = run("-q", "gantt", "--problem", "door", "--out", str(out))
    assert quiet.exit_code == 0 and quiet.stderr == ""
    verbose = run("-v", "gantt", "--out", str(out))
    assert "no --problem given; using the shipped 'door' scenario" in verbose.stderr
    assert "no --problem" not in run("gantt", "--out", str(out)).stderr


def test_tables_fit_80_columns_without_losing_a_column():
    r = run("evaluate", "--problem", "door", "--metric", "quantile:0.9", COLUMNS="80")
    assert r.exit_code == 0, r.output
    table_lines = r.stdout.splitlines()[r.stdout.splitlines().index(""):]
    assert max(len(line) for line in table_lines) <= 80
    for header in ("metric", "plan", "steps", "seq", "par", "quantile:0.9", "known", "value", "method"):
        assert header in r.stdout


# --------------------------------------------------------------------------- JSON numbers


def test_json_numbers_are_always_valid_json():
    def strict(text):
        return json.loads(text, parse_constant=lambda c: pytest.fail(f"not JSON: {c}"))
    doc = strict(dumps({"a": math.inf, "b": -math.inf, "c": math.nan, "d": 0.1 + 0.2, "e": (1, 2.5)}))
    assert doc == {"a": None, "b": None, "c": None, "d": 0.30000000000000004, "e": [1, 2.5]}
    assert dumps(24.28) == "24.28"  # the shortest repr that round-trips


# --------------------------------------------------------------------------- plev problems


def test_description_is_the_first_sentence_of_the_leading_comment():
    text = (";;;; door.lisp -- door (chapter 3.2, Appendix B.5): from counter 2 to table 4. More here,\n"
            ";;;; on the next line.\n;;;; Domain: shop2_domains/race_restaurant.lisp.\n(defproblem door d)\n")
    assert describe(text, "door") == "door (chapter 3.2, Appendix B.5): from counter 2 to table 4."
    two_lines = ";;;; x.lisp -- a tour that goes on,\n;;;; and ends here. Second.\n(defproblem x d)\n"
    assert describe(two_lines, "x") == "a tour that goes on, and ends here."
    assert describe("(defproblem y d)\n", "y") == ""


def test_problems_lists_every_shipped_problem_once_with_a_description():
    r = run("problems")
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    assert [line.split()[0] for line in lines] == paths.available_problems()
    doc = json.loads(run("problems", "--format", "json").stdout)
    assert [p["name"] for p in doc["problems"]] == paths.available_problems()
    assert all(p["description"] for p in doc["problems"])
    door = next(p for p in shipped_problems() if p.name == "door")
    assert door.description.startswith("door (chapter 3.2, Appendix B.5)")


# --------------------------------------------------------------------------- --help examples


def _examples(command) -> list[list[str]]:
    """The command lines under 'Examples:' in a command's help text, joined across '\\' continuations."""
    lines = (command.help or "").split("Examples:", 1)[-1].splitlines() if "Examples:" in (command.help or "") else []
    joined, out = "", []
    for line in lines:
        text = line.strip()
        if not text or text == "\b":
            continue
        joined = f"{joined} {text.rstrip(chr(92)).strip()}" if joined else text.rstrip(chr(92)).strip()
        if not text.endswith("\\"):
            out.append(shlex.split(joined))
            joined = ""
    return out


def _all_commands():
    for name, command in sorted(main.commands.items()):
        if isinstance(command, click.Group):
            yield from ((f"{name} {sub}", c) for sub, c in sorted(command.commands.items()))
        else:
            yield name, command


@pytest.mark.parametrize("name, command", list(_all_commands()), ids=[n for n, _ in _all_commands()])
def test_every_help_example_parses_with_the_current_options(name, command):
    """Each example in --help names options the command has and values they accept."""
    examples = _examples(command)
    for argv in examples:
        assert argv[0] == "plev", argv
        words = argv[1:]
        path = name.split()
        assert words[:len(path)] == path, f"{argv}: not an example of plev {name}"
        with command.make_context(f"plev {name}", words[len(path):], resilient_parsing=False) as ctx:
            assert ctx.params is not None


def test_the_group_help_examples_name_existing_commands():
    for argv in _examples(main):
        assert argv[0] == "plev" and argv[1] in main.commands, argv


def test_a_bare_group_shows_its_help_not_an_error_line():
    r = run()
    assert r.exit_code == 2 and r.stderr.startswith("Usage: plev [OPTIONS] COMMAND") and "problems" in r.stderr
    assert not r.stderr.startswith("plev: error")


def test_the_registry_says_of_each_command_what_its_own_help_says():
    """``plev --help`` lists the commands from the registry without importing them: each summary must be
    the first paragraph of the command's docstring, and nothing but the registry's commands exist."""
    for name, entry in COMMANDS.items():
        command = main.commands[name]
        assert command.name == name
        assert " ".join(entry.summary.split()) == " ".join((command.help or "").partition("\n\n")[0].split()), name


def test_the_group_help_lists_every_command_as_click_would():
    """The lazy listing gives the same lines as click's own listing of the loaded commands."""
    lazy = CliRunner().invoke(main, ["--help"], terminal_width=80).output
    group = click.Group("plev", commands={name: main.commands[name] for name in main.commands})
    with click.Context(group, info_name="plev", terminal_width=80) as ctx:
        formatter = ctx.make_formatter()
        group.format_commands(ctx, formatter)
    listed = formatter.getvalue()
    assert listed.strip() and listed in lazy


# --------------------------------------------------------------------------- one vocabulary for plans (issue 19.6)

# every command whose --format json holds plans, with the arguments that make it run (door: thesis ch. 3.2;
# basic: the shipped new-user domain); and how many plan objects the document must hold at least
PLAN_DOCUMENTS = {
    "evaluate": (["evaluate", "--problem", "door", "--explain"], 27 + 1),  # 27 distinct plans + the explanation
    "plan": (["plan", "--problem", "door"], 27),
    "show": (["show", "--problem", "door", "--plan", "8"], 1),
    "find-plans": (["find-plans", "basic", "basic", "--which", "all"], 1),
    "execute": (["execute", "--problem", "door", "--no-noise", "--dt", "0.1", "--store", "none"], 1),
    "sensitivity": (["sensitivity", "--problem", "door", "--vary", "!MOVE_TORSO TORSODOWNPOSTURE"], 1),
}


def _plan_objects(doc) -> list[dict]:
    """Every JSON object in ``doc`` that lists a plan's steps or counts them."""
    found = []
    if isinstance(doc, dict):
        if "n_steps" in doc or isinstance(doc.get("steps"), list):
            found.append(doc)
        values = list(doc.values())
    else:
        values = list(doc) if isinstance(doc, list) else []
    for v in values:
        found += _plan_objects(v)
    return found


@pytest.mark.parametrize("command", sorted(PLAN_DOCUMENTS))
def test_every_json_plan_lists_its_steps_and_counts_them(command):
    """``steps`` is always the list of actions ([operator, argument, ...] each), ``n_steps`` its length; where a
    plan has durations, ``sequential``, ``parallel`` (nested, M3) and ``parallel_earliest`` are numbers."""
    args, least = PLAN_DOCUMENTS[command]
    r = run(*args, "--format", "json")
    assert r.exit_code == 0, r.output
    plans = _plan_objects(json.loads(r.stdout))
    assert len(plans) >= least
    for p in plans:
        assert isinstance(p["steps"], list) and isinstance(p["n_steps"], int) and len(p["steps"]) == p["n_steps"]
        assert all(isinstance(s, list) and isinstance(s[0], str) and s[0].startswith("!") for s in p["steps"])
        if "parallel" in p:
            assert all(isinstance(p[k], float) for k in ("sequential", "parallel", "parallel_earliest"))
            assert p["parallel_earliest"] <= p["parallel"] + 1e-9 <= p["sequential"] + 2e-9  # thesis eq. 5.1-5.4


def test_the_api_plan_has_the_json_names_and_types():
    """``PlanResult``: steps a tuple of (OP, arg, ...) tuples, n_steps an int, sequential and parallel floats
    (parallel the nested schedule, M3), parallel_in(mode) the schedule mode's; the JSON says the same values."""
    from plev_cli import api
    ev = api.evaluate("door")
    m3 = ev.chosen("parallel")
    assert isinstance(m3.steps, tuple) and all(isinstance(s, tuple) for s in m3.steps)
    assert isinstance(m3.n_steps, int) and m3.n_steps == len(m3.steps) == 6  # plan A, Listing 6.3: six actions
    assert isinstance(m3.sequential, float) and isinstance(m3.parallel, float)
    assert round(m3.parallel, 1) == 63.8 and round(m3.sequential, 1) == 74.5  # thesis Listing 6.3
    assert m3.parallel_in("nested") == m3.parallel and m3.parallel_in("earliest") == m3.parallel_earliest
    doc = json.loads(run("evaluate", "--problem", "door", "--format", "json").stdout)
    mine = next(p for p in doc["plans"] if p["plan"] == m3.number)
    assert mine["steps"] == [list(s) for s in m3.steps] and mine["n_steps"] == m3.n_steps
    assert (mine["sequential"], mine["parallel"], mine["parallel_earliest"]) == (
        m3.sequential, m3.parallel, m3.parallel_earliest)
    found = api.find_plans("basic", "basic")
    assert all(p.n_steps == len(p.steps) for p in found)


def test_text_tables_head_the_step_count_n_steps():
    plan = run("plan", "--problem", "door").stdout
    assert re.search(r"rank\s+plan\s+n_steps\s+par\s+seq\s+earliest", plan), plan
    evaluate = run("evaluate", "--problem", "door").stdout
    assert re.search(r"metric\s+plan\s+n_steps\s+seq\s+par", evaluate), evaluate
