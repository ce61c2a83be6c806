"""The shipped problems and what each one is, read from the problem file's leading comment
(``;;;; name.lisp -- description …``, as problems/generate.py writes it) — never a table in code."""

from __future__ import annotations

import re
from pathlib import Path

from plev_cli import paths
from plev_cli.records import Frozen, setfield

_COMMENT = re.compile(r"^;{2,}\s?(.*)$")
_SENTENCE_END = re.compile(r"(?<=[.!?])\s+(?=[A-Z(])")
_STOP = "Domain:"  # the comment's second part: where the domain and the initial state come from


class ShippedProblem(Frozen):
    __slots__ = ("name", "description", "path")
    name: str
    description: str  # one line: the first sentence of the file's leading comment
    path: Path

    def __init__(self, name: str, description: str, path: Path) -> None:
        setfield(self, "name", name)
        setfield(self, "description", description)
        setfield(self, "path", path)

    def to_json(self) -> dict:
        return {"name": self.name, "description": self.description, "path": str(self.path)}


def describe(text: str, name: str) -> str:
    """The first sentence of the leading comment, without the ``name.lisp --`` prefix ('' if none)."""
    words: list[str] = []
    for line in text.splitlines():
        match = _COMMENT.match(line.strip())
        if match is None:
            break
        body = match.group(1).strip()
        if body.startswith(_STOP):
            break
        words.append(body)
    joined = _without_prefix(" ".join(words).strip(), name)
    return _SENTENCE_END.split(joined, maxsplit=1)[0] if joined else ""


def _without_prefix(text: str, name: str) -> str:
    """``text`` without a leading ``name -- `` or ``name.lisp -- `` (spaces around ``--`` required)."""
    rest = text[len(name):] if text.startswith(name) else None
    if rest is None:
        return text
    if rest.startswith(".lisp") and rest[5:6].isspace():
        rest = rest[5:]
    after = rest.lstrip()
    if after == rest or not after.startswith("--") or not after[2:3].isspace():
        return text
    return after[2:].lstrip()


def shipped_problems() -> list[ShippedProblem]:
    """Every shipped problem, sorted by name, with its one-line description."""
    out = []
    for name in paths.available_problems():
        path = paths.PROBLEMS / f"{name}.lisp"
        out.append(ShippedProblem(name, describe(path.read_text(encoding="utf-8", errors="replace"), name), path))
    return out
