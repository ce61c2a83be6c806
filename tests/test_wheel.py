"""The packaged product (issues 10.1, 16): the wheel and the sdist carry the shipped data; the wheel
asks for version ranges, with pybullet and matplotlib behind the extras ``sim`` and ``plots``; installed
into a fresh venv of this Python outside the checkout, it gives a ``plev`` that works from an empty
directory with no environment variable, and without the extras a command that needs one says which in
one line.  Builds and installs for real, two venvs (about 30 s; the versions of constraints.txt, from
pip's usual index or cache)."""

from __future__ import annotations

import json
import re
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest
from wheel_venv import clean_env, run

# one xdist worker runs this module and test_new_user.py (pytest --dist loadgroup): the wheel is built and
# installed once, by conftest.py's session fixtures (``source``, ``wheel``, ``venv``, ``bare_venv``)
pytestmark = pytest.mark.xdist_group("wheel")

REPO = Path(__file__).resolve().parent.parent
SHIPPED = ("shop2_domains/race_restaurant.lisp", "shop2_domains/basic.lisp", "problems/door.lisp",
           "problems/restaurant.facts", "durations/thesis.csv", "durations/resources.json")


def test_the_wheel_carries_the_data_and_no_generic_top_level_name(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    for rel in SHIPPED:
        assert f"plev_cli/data/{rel}" in names
    assert "plev_sim/world.json" in names
    tops = {n.split("/")[0] for n in names if not n.startswith("plev-")}
    assert tops == {"plev_cli", "plev_sim"}


def test_the_wheel_asks_for_ranges_and_keeps_the_heavy_dependencies_in_extras(wheel):
    with zipfile.ZipFile(wheel) as z:
        (name,) = [n for n in z.namelist() if n.endswith(".dist-info/METADATA")]
        metadata = z.read(name).decode()
    requires = re.findall(r"^Requires-Dist: (.*)$", metadata, re.M)
    assert requires and not [r for r in requires if "==" in r.split(";")[0]]  # no pins: plev shares environments
    assert "Requires-Python: >=3.10" in metadata  # Ubuntu 22.04 (ROS 2 Humble) ships Python 3.10
    by_extra = {}
    for r in requires:
        spec, _, marker = r.partition(";")
        extra = re.search(r'extra == "(\w+)"', marker)
        by_extra.setdefault(extra.group(1) if extra else "", []).append(re.split(r"[<>=!~ \[]", spec)[0].lower())
    assert "pybullet" in by_extra["sim"] and "matplotlib" in by_extra["plots"]
    assert not {"pybullet", "matplotlib"} & set(by_extra[""])


def test_the_sdist_carries_the_repository_layout(source, tmp_path):
    built = run([sys.executable, "-c", f"from setuptools import build_meta; build_meta.build_sdist({str(tmp_path)!r})"],
                 source)
    assert built.returncode == 0, built.stderr
    (sdist,) = tmp_path.glob("plev-*.tar.gz")
    with tarfile.open(sdist) as t:
        names = {n.split("/", 1)[1] for n in t.getnames() if "/" in n}
    assert set(SHIPPED) | {"sim/world.json", "pyproject.toml", "README.md"} <= names


def test_installed_plev_works_from_an_empty_directory(venv, tmp_path, tmp_path_factory):
    plev = str(venv / "bin" / "plev")
    data = tmp_path_factory.mktemp("user-data")   # the new user's data directory (platformdirs reads XDG)
    env = clean_env() | {"XDG_DATA_HOME": str(data)}
    where = run([str(venv / "bin" / "python"), "-c", "import plev_cli, plev_sim; print(plev_cli.__file__)"],
                 tmp_path, env)
    assert where.returncode == 0 and where.stdout.startswith(str(venv)), where.stdout + where.stderr

    evaluated = run([plev, "evaluate"], tmp_path, env)
    assert evaluated.returncode == 0, evaluated.stderr
    # the door scenario's M3 choice, Listing 6.3: 63.8 s parallel, 74.5 s sequential, 6 steps
    assert " with 63.8 (74.5) cost and 6 steps:" in evaluated.stdout

    planned = run([plev, "plan", "--problem", "attend_table4", "--format", "json"], tmp_path, env)
    assert planned.returncode == 0, planned.stderr
    # attend table 4 has three distinct plans (thesis Appendix B.4), numbered from 1
    assert [p["plan"] for p in json.loads(planned.stdout)["plans"]] == [1, 2, 3]

    executed = run([plev, "execute", "--sim", "--problem", "door", "--format", "json"], tmp_path, env)
    assert executed.returncode == 0, executed.stderr
    doc = json.loads(executed.stdout)
    assert doc["problem"] == "door"

    # the closed loop by default: learn writes the user's store, a plain evaluate then reads it
    learned = run([plev, "learn", "--problem", "door", "--runs", "5", "--format", "json"], tmp_path, env)
    assert learned.returncode == 0, learned.stderr
    assert (data / "plev" / "experience.sqlite").is_file()
    again = json.loads(run([plev, "evaluate", "--problem", "door", "--format", "json"], tmp_path, env).stdout)
    chosen = next(p for p in again["plans"] if p["plan"] == again["best"]["parallel"])
    assert {a["source"] for a in chosen["actions"]} == {"store"}  # every action of the chosen plan was executed

    listed = run([plev, "problems", "--format", "json"], tmp_path, env)
    assert listed.returncode == 0, listed.stderr
    names = [p["name"] for p in json.loads(listed.stdout)["problems"]]
    assert "door" in names and "attend_table4" in names
    assert list(tmp_path.iterdir()) == []  # nothing written into the working directory


def test_without_the_extras_plev_plans_and_names_the_missing_extra(bare_venv, tmp_path):
    plev = str(bare_venv / "bin" / "plev")
    env = clean_env() | {"XDG_DATA_HOME": str(tmp_path / "data")}
    work = tmp_path / "cwd"
    work.mkdir()
    evaluated = run([plev, "evaluate"], work, env)
    assert evaluated.returncode == 0, evaluated.stderr
    assert " with 63.8 (74.5) cost and 6 steps:" in evaluated.stdout  # Listing 6.3, as above

    executed = run([plev, "execute", "--sim", "--problem", "door"], work, env)
    assert executed.returncode == 2
    assert executed.stderr == "plev: error: plev execute needs pybullet: pip install 'plev[sim]'\n"

    drawn = run([plev, "gantt", "--problem", "door", "--out", "door.svg"], work, env)
    assert drawn.returncode == 2
    assert drawn.stderr == "plev: error: plev gantt needs matplotlib: pip install 'plev[plots]'\n"
    assert list(work.iterdir()) == []
