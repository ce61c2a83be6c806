"""The shipped problems and what each one is, read from the problem file's leading comment
(``;;;; name.lisp -- description …``, as problems/generate.py writes it) — never a table in code."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from plev_cli import paths

_COMMENT = re.compile(r"^;{2,}\s?(.*)$")
_SENTENCE_END = re.compile(r"(?<=[.!?])\s+(?=[A-Z(])")
_STOP = "Domain:"  # the comment's second part: where the domain and the initial state come from


@dataclass(frozen=True, slots=True)
class ShippedProblem:
    name: str
    description: str  # one line: the first sentence of the file's leading comment
    path: Path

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
    joined = " ".join(words).strip()
    prefix = re.match(rf"^{re.escape(name)}(\.lisp)?\s+--\s+", joined)
    if prefix:
        joined = joined[prefix.end():]
    return _SENTENCE_END.split(joined, maxsplit=1)[0] if joined else ""


def shipped_problems() -> list[ShippedProblem]:
    """Every shipped problem, sorted by name, with its one-line description."""
    out = []
    for name in paths.available_problems():
        path = paths.PROBLEMS / f"{name}.lisp"
        out.append(ShippedProblem(name, describe(path.read_text(encoding="utf-8", errors="replace"), name), path))
    return out
