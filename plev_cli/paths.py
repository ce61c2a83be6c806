"""Where plev finds its shipped data, from any working directory, with no environment variable.

Installed from a wheel, the data is package data beside the code, found from ``__file__`` (which costs
nothing at start, unlike ``importlib.resources``): ``plev_cli/data/shop2_domains``,
``plev_cli/data/problems``, ``plev_cli/data/durations`` and the simulator's ``plev_sim/world.json``.  In a checkout (or an editable install) the same folders sit at
the top of the repository (``shop2_domains/``, ``problems/``, ``durations/``, ``sim/world.json``);
pyproject.toml maps them into the package when a wheel is built.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent
_CHECKOUT = _PACKAGE.parent


def _data_folder(folder: str) -> Path:
    """A shipped data folder: the installed package's copy if there is one, else the checkout's."""
    installed = _PACKAGE / "data" / folder
    return installed if installed.is_dir() else _CHECKOUT / folder


def _world_file() -> Path:
    """The simulator's world description: ``plev_sim``'s package data (``sim/world.json`` in a checkout),
    found without importing the simulator (``plev --version`` must not load it)."""
    spec = importlib.util.find_spec("plev_sim")
    for folder in (spec.submodule_search_locations or []) if spec is not None else []:
        shipped = Path(folder) / "world.json"
        if shipped.is_file():
            return shipped
    return _CHECKOUT / "sim" / "world.json"


DOMAINS = _data_folder("shop2_domains")
PROBLEMS = _data_folder("problems")
DURATIONS = _data_folder("durations")
DOCS = _data_folder("docs")  # the *.md pages `plev docs` prints
EXAMPLES = _data_folder("examples")  # examples/pretend_robot.py, printed by `plev docs pretend_robot.py`
WORLD = _world_file()

DEFAULT_DOMAIN = DOMAINS / "race_restaurant.lisp"
DEFAULT_DURATIONS = DURATIONS / "thesis.csv"
DEFAULT_RESOURCES = DURATIONS / "resources.json"
DEFAULT_WORLD = WORLD
DEFAULT_PROBLEM = "door"


def shipped(name_or_path: str | Path, folder: Path) -> Path:
    """An existing file as it is; else a shipped name (``door``) → ``folder/door.lisp`` if it exists;
    else the name unchanged (the caller reports it as missing, with its name)."""
    given = Path(name_or_path)
    if given.is_file():
        return given
    candidate = folder / f"{name_or_path}.lisp"
    return candidate if candidate.exists() else given


def resolve_problem(name_or_path: str) -> Path:
    """``door`` → the shipped ``problems/door.lisp``; ``basic`` → the shipped domain file that carries its
    own problem (``shop2_domains/basic.lisp``); an existing file is taken as it is."""
    found = shipped(name_or_path, PROBLEMS)
    return found if found.is_file() else shipped(name_or_path, DOMAINS)


def resolve_domain(name_or_path: str) -> Path:
    """``race_restaurant`` → the shipped ``shop2_domains/race_restaurant.lisp``; an existing file as it is."""
    return shipped(name_or_path, DOMAINS)


def available_problems() -> list[str]:
    """The shipped problems' names, sorted."""
    return sorted(q.stem for q in PROBLEMS.glob("*.lisp"))
