"""Issue 19's acceptance: a robotics engineer's path with a robot and a domain of their own, from the
installed wheel, in an empty directory, with a temporary HOME (so the default store is a new user's):
init → fill the templates → check → evaluate (parallel blocks) → execute through the executor protocol
with the shipped pretend robot (its durations land in a store the output names) → evaluate again (the
store's values are used, and named) — and the errors of the issue's points 3-5, one line, exit 2 each.
Then every ``--help`` example runs there too.  Builds and installs the wheel (test_wheel.py's helpers)."""

from __future__ import annotations

import csv
import json
import shlex
import sys
from pathlib import Path

import pytest
from wheel_venv import clean_env, run

pytestmark = pytest.mark.xdist_group("wheel")  # with test_wheel.py: one build, one install

COFFEE = """\
;;; a two-armed robot makes coffee: the kettle boils while one arm grinds and the other fetches the cup
(defdomain coffee
  ((:operator (!boil-water) () () ((hot-water)))
   (:operator (!grind-beans ?arm) ((arm ?arm)) () ((ground-coffee)))
   (:operator (!fetch-cup ?arm) ((arm ?arm)) () ((cup)))
   (:operator (!brew) ((hot-water) (ground-coffee) (cup)) () ((coffee)))
   (:method (make-coffee) ((arm ?a) (arm ?b) (different ?a ?b))
     ((!boil-water) (!grind-beans ?a) (!fetch-cup ?b) (!brew)))
   (:- (same ?x ?x) nil)
   (:- (different ?x ?y) ((not (same ?x ?y))))))
"""
MORNING = "(defproblem morning coffee ((arm left) (arm right)) ((make-coffee)))\n"
# what the user writes into the templates: seconds per action (the prior), and the robot's resources
PRIOR = {"!BOIL-WATER": 120.0, "!GRIND-BEANS": 30.0, "!FETCH-CUP": 20.0, "!BREW": 40.0}
# what the (pretend) robot really takes: the store learns these
REAL = {"!BOIL-WATER": 100.0, "!GRIND-BEANS": 30.0, "!FETCH-CUP": 20.0, "!BREW": 50.0}
MODEL = {"resources": ["left_arm", "right_arm", "kettle"], "default": "all",
         "operators": {"!BOIL-WATER": {"uses": ["kettle"]},
                       "!GRIND-BEANS": {"uses": [], "arg": 1, "by_arg": {"LEFT": ["left_arm"], "RIGHT": ["right_arm"]}},
                       "!FETCH-CUP": {"uses": [], "arg": 1, "by_arg": {"LEFT": ["left_arm"], "RIGHT": ["right_arm"]}},
                       "!BREW": {"uses": "all"}}}


@pytest.fixture
def installed(venv) -> Path:
    """The wheel installed with its extras: conftest.py's session venv, shared with test_wheel.py."""
    return venv


class User:
    """A new user: an empty working directory, a temporary HOME, the installed plev on PATH."""

    def __init__(self, venv: Path, root: Path):
        self.cwd, self.home = root / "work", root / "home"
        self.cwd.mkdir()
        self.home.mkdir()
        env = {k: v for k, v in clean_env().items() if not k.startswith("XDG_")}
        self.env = env | {"HOME": str(self.home), "PATH": f"{venv / 'bin'}:{env.get('PATH', '')}"}
        self.plev = str(venv / "bin" / "plev")
        self.store = self.home / ".local" / "share" / "plev" / "experience.sqlite"

    def __call__(self, *args: str, status: int = 0):
        done = run([self.plev, *args], self.cwd, self.env)
        assert done.returncode == status, (args, done.returncode, done.stdout[-3000:], done.stderr[-3000:])
        return done

    def one_error_line(self, *args: str) -> str:
        done = self(*args, status=2)
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in done.stderr, (args, done.stderr)
        return lines[0]


def _fill_durations(path: Path, seconds: dict[str, float]) -> None:
    rows = list(csv.DictReader(path.open()))
    assert rows and all(not r["mean"] for r in rows)  # the template leaves the means to the user
    with path.open("w", newline="") as stream:
        writer = csv.DictWriter(stream, ["operator", "arguments", "mean", "std", "n"])
        writer.writeheader()
        for row in rows:
            writer.writerow(row | {"mean": seconds[row["operator"]]})


def test_the_new_user_path(installed, tmp_path):
    user = User(installed, tmp_path)
    (user.cwd / "coffee.lisp").write_text(COFFEE)
    (user.cwd / "morning.lisp").write_text(MORNING)

    # init: templates with every operator, the problem's ground actions as rows of their own
    made = user("init", "--domain", "coffee.lisp", "--problem", "morning.lisp", "--resources", "robot.json",
                "--durations", "robot.csv")
    assert made.stderr.splitlines() == ["plev: wrote robot.json (resource model, 4 operators)",
                                        "plev: wrote robot.csv (durations template, 4 operators, 6 ground actions)"]
    template = {(r["operator"], r["arguments"]) for r in csv.DictReader((user.cwd / "robot.csv").open())}
    # two plans: the left arm grinds and the right one fetches, or the other way round
    assert template == {("!BOIL-WATER", ""), ("!BREW", ""), ("!FETCH-CUP", "RIGHT"), ("!GRIND-BEANS", "LEFT"),
                        ("!FETCH-CUP", "LEFT"), ("!GRIND-BEANS", "RIGHT")}
    assert set(json.loads((user.cwd / "robot.json").read_text())["operators"]) == set(PRIOR)

    # check before filling in: every duration missing, exit 2
    line = user.one_error_line("check", "--domain", "coffee.lisp", "--durations", "robot.csv", "--resources",
                               "robot.json")
    assert line.startswith("plev: error: 4 operator(s) incomplete")

    # fill the templates, check again: complete
    _fill_durations(user.cwd / "robot.csv", PRIOR)
    (user.cwd / "robot.json").write_text(json.dumps(MODEL))
    checked = user("check", "--domain", "coffee.lisp", "--problem", "morning.lisp", "--durations", "robot.csv",
                   "--resources", "robot.json")
    assert "ok: every operator has a duration and resources" in checked.stdout

    # without the model every operator holds everything: a warning names them, and nothing runs in parallel
    alone = user("evaluate", "--problem", "morning.lisp", "--durations", "robot.csv", "--format", "json")
    assert "!BOIL-WATER, !BREW, !FETCH-CUP, !GRIND-BEANS" in alone.stderr and "hold every resource" in alone.stderr
    plans = json.loads(alone.stdout)["plans"]
    assert len(plans) == 2 and all(p["sequential"] == p["parallel"] == 210.0 for p in plans)  # 120 + 30 + 20 + 40
    # with it: boiling, grinding and fetching side by side, then brewing: 120 + 40
    declared = user("evaluate", "--problem", "morning.lisp", "--durations", "robot.csv", "--resources", "robot.json")
    assert "[" in declared.stdout and "hold every resource" not in declared.stderr  # a parallel block
    assert "with 160.0 (210.0) cost" in declared.stdout
    assert "Durations: prior robot.csv (6 actions), store experience.sqlite (not there yet: nothing learned)" \
        in declared.stdout

    # execute on the pretend robot the wheel ships: its durations land in the user's store, which is named
    robot = user("docs", "pretend_robot.py").stdout
    (user.cwd / "pretend_robot.py").write_text(robot)
    (user.cwd / "real.csv").write_text("operator,arguments,mean,std,n\n"
                                       + "".join(f"{op},{' '.join('*' for _ in range(n))},{s},,\n"
                                                 for (op, s), n in zip(REAL.items(), (0, 1, 1, 0))))
    command = f"{shlex.quote(sys.executable)} pretend_robot.py real.csv --noise 0 --scale 100"
    executed = user("execute", "--problem", "morning.lisp", "--durations", "robot.csv", "--resources", "robot.json",
                    "--executor", command, "--log", "run.csv", "--format", "json")
    doc = json.loads(executed.stdout)
    assert doc["succeeded"] and doc["recorded"] == {"store": str(user.store), "rows": 4, "log": "run.csv"}
    assert f"plev: wrote {user.store} (experience store, 4 measured rows)" in executed.stderr.splitlines()
    assert "plev: wrote run.csv (execution log, 4 rows)" in executed.stderr.splitlines()
    assert sorted(a["measured"] for a in doc["actions"]) == pytest.approx(sorted(REAL.values()), abs=2e-3)

    # evaluate again: the store's values (one measurement each) are used and named: 100 + 50
    again = user("evaluate", "--problem", "morning.lisp", "--durations", "robot.csv", "--resources", "robot.json",
                 "--format", "json")
    doc = json.loads(again.stdout)
    assert doc["durations"] == {"prior": "robot.csv", "store": str(user.store), "store_exists": True,
                                "actions": {"store": 4, "csv": 2, "estimate": 0, "unknown": 0}}
    best = next(p for p in doc["plans"] if p["plan"] == doc["best"]["parallel"])
    assert best["parallel"] == pytest.approx(150.0, abs=2e-3)  # the executed plan, as learned; the other: 160
    text = user("evaluate", "--problem", "morning.lisp", "--durations", "robot.csv", "--resources", "robot.json")
    assert "Durations: prior robot.csv (2 actions), store experience.sqlite (4 actions)" in text.stdout
    # --store none: the thesis's prior alone, said so
    assert "store none" in user("evaluate", "--problem", "morning.lisp", "--durations", "robot.csv",
                                "--store", "none").stdout

    # the errors of points 3-5: one line each, exit 2, positions only where there is one
    assert user.one_error_line("evaluate", "--problem", "dor") == (
        "plev: error: --problem: no such problem or file dor (did you mean door?) (plev problems lists the shipped ones)")
    (user.cwd / "lonely.lisp").write_text("(defproblem lonely tea ((cup)) ((make-tea)))\n")
    assert user.one_error_line("evaluate", "--problem", "lonely.lisp") == (
        "lonely.lisp:1:1: problem LONELY is for domain tea, which is neither a shipped domain nor a file beside "
        "lonely.lisp (tea.lisp): pass --domain FILE")
    assert "without --problem" in user.one_error_line("evaluate", "--domain", "coffee.lisp")
    assert user.one_error_line("evaluate", "--domain", "nosuch") == "plev: error: --domain: no such domain file nosuch"
    assert "--no-sim" in user.one_error_line("execute", "--no-sim")
    assert user.one_error_line("docs", "exector").startswith("plev: error: no documentation topic 'exector' "
                                                             "(did you mean executor?)")
    # shipped names work from the wheel, -v after the subcommand, the docs the help cites are there
    assert "Plans" in user("find-plans", "basic", "basic").stdout
    assert "plev: Durations:" in user("evaluate", "--problem", "door", "-v").stderr
    assert user("docs", "executor").stdout.startswith("# The executor protocol (version 1)")
    exported = user("txx", "export", "--out", "learned.csv")
    assert exported.stderr == "plev: wrote learned.csv (durations CSV, 4 actions)\n"


def _help_examples(user: User) -> list[str]:
    """Every example line of every command's --help, as the installed plev prints them."""
    commands = [""] + _listed(user("--help").stdout) + [f"txx {sub}" for sub in _listed(user("txx", "--help").stdout)]
    examples: list[str] = []
    for name in commands:
        text = user(*name.split(), "--help").stdout
        if "Example" not in text:
            continue
        joined = ""
        for line in text.split("Example", 1)[1].splitlines()[1:]:
            stripped = line.strip()
            if not stripped:
                continue
            if not stripped.startswith("plev") and not joined:
                break
            joined = f"{joined} {stripped.rstrip(chr(92)).strip()}".strip()
            if not stripped.endswith("\\"):
                if joined not in examples:
                    examples.append(joined)
                joined = ""
    return examples


def _listed(help_text: str) -> list[str]:
    """The command names of a group's help (lines indented by two spaces; wrapped help is indented more)."""
    lines = help_text.split("Commands:", 1)[1].splitlines()
    return [line.split()[0] for line in lines if line.startswith("  ") and not line.startswith("   ")]


# the order a new user's files come into being: the docs and templates, then runs that write logs and stores,
# then what reads them; check last (it exits 2 while the templates are not filled in)
ORDER = ("plev docs", "plev init", "plev problems", "plev find-plans", "plev scenario", "plev plan", "plev evaluate",
         "plev show", "plev sensitivity", "plev gantt", "plev execute", "plev learn", "plev txx import",
         "plev txx show", "plev txx export", "plev txx remove", "plev check")


def _rank(example: str) -> int:
    best = max((k for k, prefix in enumerate(ORDER) if example.startswith(prefix + " ") or example == prefix),
               key=lambda k: len(ORDER[k]), default=len(ORDER))
    # the txx group's own examples read learned.csv after exporting it: keep the evaluate that reads it last
    return best + (len(ORDER) if "--durations learned.csv" in example else 0)


def test_every_help_example_runs_from_an_empty_directory(installed, tmp_path):
    user = User(installed, tmp_path)
    (user.cwd / "pretend_robot.py").write_text(user("docs", "pretend_robot.py").stdout)
    examples = sorted(_help_examples(user), key=_rank)
    assert len(examples) > 30 and any("--executor" in e for e in examples)
    for example in examples:
        argv = shlex.split(example)
        assert argv[0] == "plev"
        done = run([user.plev, *argv[1:]], user.cwd, user.env)
        if argv[1] == "check":  # the templates are not filled in: check says what is missing, exit 2
            assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1, (example, done.stderr)
            continue
        assert done.returncode == 0, (example, done.stdout[-2000:], done.stderr[-2000:])
