"""The condition hierarchy.  Every error a user can cause carries a location.

The CLI prints ``str(error)`` as one line, ``file:line:col: message``, and exits 2.
"""

from __future__ import annotations

from plev_cli.records import Frozen, setfield


class Loc(Frozen):
    """A position in a source file (1-based line and column), or a whole file (line 0: no position, as
    for a file that does not exist or a world that lacks something)."""

    __slots__ = ("file", "line", "col")
    file: str
    line: int
    col: int

    def __init__(self, file: str, line: int = 0, col: int = 0) -> None:
        setfield(self, "file", file)
        setfield(self, "line", line)
        setfield(self, "col", col)

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}" if self.line > 0 else self.file


class PlevError(Exception):
    """Base class of every error plev reports to a user (exit status 2)."""

    def __init__(self, message: str, loc: Loc | None = None):
        super().__init__(message)
        self.message = message
        self.loc = loc

    def __str__(self) -> str:
        where = str(self.loc) if self.loc else "plev:1:1"
        return f"{where}: {self.message}"


class ReadError(PlevError):
    """The text is not a well-formed S-expression."""


class DomainError(PlevError):
    """A domain or problem form is malformed (unknown keyword, arity mismatch, ...)."""


class PlanningError(PlevError):
    """Planning could not proceed (unknown task, forbidden function, unbound variable, ...)."""


class LimitReached(PlevError):
    """A plan, depth or time limit ended the search."""


class DataError(PlevError):
    """A data file (durations CSV, execution log, resource model, world) is malformed."""
