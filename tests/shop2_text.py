"""SHOP2 text in tests, read through a real file (as users give them): the parsed source, or the
compiled domain with a problem."""

from __future__ import annotations

import os
import tempfile

from plev_cli.shop2.compiler import Program, compile_domain
from plev_cli.shop2.model import Problem, SourceFile, load_source


def source_of(text: str) -> SourceFile:
    """The domains and problems of a SHOP2 text."""
    fd, name = tempfile.mkstemp(suffix=".lisp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        return load_source(name)
    finally:
        os.unlink(name)


def program_and_problem(text: str, name: str | None = None) -> tuple[Program, Problem]:
    """The compiled first domain and the problem ``name`` (default: the first) of a SHOP2 text."""
    src = source_of(text)
    problem = src.problems[0] if name is None else next(p for p in src.problems if p.name == name)
    return compile_domain(src.domains[0]), problem
