"""Which domain a problem is for, when no ``--domain`` is given: the domain its ``defproblem`` names,
found by name beside the problem file (``NAME.lisp``, or a ``.lisp`` file there that defines it) and
among the shipped domains; the problem file itself when it defines its domain (``basic.lisp``).  A
domain found nowhere is an error that names it and says to pass ``--domain``; a shipped name mistyped
gets a "did you mean" (``did_you_mean``)."""

from __future__ import annotations

import difflib
import re
from pathlib import Path

from plev_cli import paths
from plev_cli.errors import DataError
from plev_cli.shop2.model import load_source


def domain_for(problem_path: Path) -> Path:
    """The domain file for the problem file ``problem_path`` (see the module's docstring)."""
    src = load_source(problem_path)
    if src.domains:
        return problem_path
    named = [p for p in src.problems if p.domain_name]
    if not named:
        return paths.DEFAULT_DOMAIN
    problem = named[0]
    name = str(problem.domain_name)
    for folder in (problem_path.parent, paths.DOMAINS):
        found = _defining(folder, name)
        if found is not None:
            return found
    raise DataError(f"problem {problem.name} is for domain {name.lower()}, which is neither a shipped domain nor a "
                    f"file beside {problem_path.name} ({name.lower()}.lisp): pass --domain FILE", problem.loc)


def _defining(folder: Path, name: str) -> Path | None:
    """``folder/NAME.lisp`` if it defines the domain, else the first ``.lisp`` file there that does."""
    pattern = re.compile(r"\(\s*defdomain\s+(?:\(\s*)?" + re.escape(name) + r"[\s()]", re.IGNORECASE)
    first = folder / f"{name.lower()}.lisp"
    rest = sorted(p for p in folder.glob("*.lisp") if p != first) if folder.is_dir() else []
    for candidate in ([first] if first.is_file() else []) + rest:
        try:
            text = candidate.read_text(encoding="utf-8", errors="replace")
        except OSError:
            continue
        if pattern.search(text):
            return candidate
    return None


def did_you_mean(name: str, folder: Path) -> str:
    """`` (did you mean door?)`` for a mistyped shipped name of ``folder``; empty when nothing is close."""
    close = difflib.get_close_matches(Path(name).stem, sorted(p.stem for p in folder.glob("*.lisp")), n=1)
    return f" (did you mean {close[0]}?)" if close else ""
