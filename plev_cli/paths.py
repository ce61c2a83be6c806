"""Where plev finds its shipped data, from any working directory.

The data folders sit beside the package (``shop2_domains/``, ``problems/``, ``durations/``);
``PLEV_HOME`` overrides the root.
"""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(os.environ.get("PLEV_HOME", Path(__file__).resolve().parent.parent))
DOMAINS = ROOT / "shop2_domains"
PROBLEMS = ROOT / "problems"
DURATIONS = ROOT / "durations"

DEFAULT_DOMAIN = DOMAINS / "race_restaurant.lisp"
DEFAULT_DURATIONS = DURATIONS / "thesis.csv"
DEFAULT_RESOURCES = DURATIONS / "resources.json"
DEFAULT_PROBLEM = "door"


def resolve_problem(name_or_path: str) -> Path:
    """``door`` → ``problems/door.lisp``; an existing path is taken as it is."""
    p = Path(name_or_path)
    if p.suffix and p.exists():
        return p
    if p.exists() and p.is_file():
        return p
    candidate = PROBLEMS / f"{name_or_path}.lisp"
    if candidate.exists():
        return candidate
    return p  # the caller reports it as missing, with its name


def available_problems() -> list[str]:
    return sorted(q.stem for q in PROBLEMS.glob("*.lisp"))
