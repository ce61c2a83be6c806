"""plev's documentation as data (``plev docs``): the pages of docs/ and the example files, read from the
installed package or the checkout (``paths.DOCS``, ``paths.EXAMPLES``)."""

from __future__ import annotations

import difflib
from pathlib import Path

from plev_cli import paths
from plev_cli.errors import DataError

__all__ = ["doc_text", "doc_topics"]


def _pages() -> dict[str, Path]:
    pages = {p.stem: p for p in sorted(paths.DOCS.glob("*.md"))}
    pages.update((p.name, p) for p in sorted(paths.EXAMPLES.glob("*.py")))
    return pages


def doc_topics() -> list[tuple[str, str]]:
    """(topic, its first line without markup) for every page and example."""
    out = []
    for name, path in _pages().items():
        lines = [line for line in path.read_text(encoding="utf-8").splitlines()
                 if line.strip() and not line.startswith("#!")]
        first = lines[0] if lines else ""
        out.append((name, first.strip().strip('"').lstrip("# ").strip()))
    return out


def doc_text(topic: str) -> str:
    """The page ``topic`` (``executor``, ``executor.md``, ``pretend_robot.py``) as it is shipped."""
    pages = _pages()
    page = pages.get(topic) or pages.get(topic.removesuffix(".md"))
    if page is None:
        close = difflib.get_close_matches(topic, list(pages), n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise DataError(f"no documentation topic {topic!r}{hint}; `plev docs` lists them")
    return page.read_text(encoding="utf-8")
