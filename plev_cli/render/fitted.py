"""A rich table whose wrapped columns break only between tokens (``plev show``'s schedule, ``plev txx show``):
an operator's name and its arguments are never cut inside a name, at any width."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

from rich.console import Console, ConsoleOptions, RenderResult
from rich.table import Table
from rich.text import Text

_GLUE = "\u00a0"  # a space textwrap does not break at (it breaks at ASCII whitespace only)


def _longest_token(cells: Sequence[str]) -> int:
    return max((len(word) for cell in cells for word in cell.split()), default=1)


def _wrap(text: str, width: int) -> str:
    """``text`` wrapped at spaces only (a token wider than ``width`` stays whole)."""
    return "\n".join(textwrap.wrap(text, width, break_long_words=False, break_on_hyphens=False)) or text


class FittedTable:
    """A table whose ``wrapped`` columns break only between tokens.  At the width it is printed at it
    takes the boxed layout if that fits with every token whole, else the borderless one (12 columns fewer
    for seven columns), else each row as one paragraph, wrapped at tokens (a token wider than the terminal
    is all that can be cut, by the terminal).  ``right``: the columns justified right; ``caption``: a line
    below the table (wrapped at words too)."""

    def __init__(self, title: str | None, columns: Sequence[str], rows: Sequence[Sequence[str]], *,
                 wrapped: Sequence[str], right: Sequence[str] = (), caption: str | None = None):
        self.title, self.columns, self.rows = title, tuple(columns), [tuple(r) for r in rows]
        self.wrapped, self.right, self.caption = frozenset(wrapped), frozenset(right), caption

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        width = options.max_width
        for boxed in (True, False):
            widths = self._widths(width - self._overhead(boxed))
            if widths is not None:
                yield self._table(widths, boxed)
                return
        if self.title is not None:
            yield Text(self.title)
        for row in self.rows:
            yield self._paragraph(row, width)
        if self.caption is not None:
            yield Text(_wrap(self.caption, width), no_wrap=True, overflow="ignore")

    def _paragraph(self, row: tuple[str, ...], width: int) -> Text:
        """One row as ``N. name cell  name cell ...`` (a ``#`` first column), else ``cell  name cell ...``;
        a cell of a column that is not wrapped stays on one line with its name (``mean 10.75``)."""
        head = f"{row[0]}." if self.columns[0] == "#" else row[0]
        items = [f"{name} {cell}" if name in self.wrapped else f"{name} {cell}".replace(" ", _GLUE)
                 for name, cell in zip(self.columns[1:], row[1:])]
        return Text(_wrap("  ".join([head, *items]), width).replace(_GLUE, " "), no_wrap=True, overflow="ignore")

    def _overhead(self, boxed: bool) -> int:
        n = len(self.columns)
        return 3 * n + 1 if boxed else 2 * (n - 1)  # rules and padding; borderless: padding between only

    def _widths(self, room: int) -> list[int] | None:
        """Each column's width in ``room`` columns: the others their widest cell, the wrapped ones at
        least their longest token and then as wide as their widest cell allows; None if that is too wide."""
        cells = [[name, *(r[k] for r in self.rows)] for k, name in enumerate(self.columns)]
        full = [max(len(c) for c in col) for col in cells]
        least = [_longest_token(col) if name in self.wrapped else full[k] for k, (name, col) in
                 enumerate(zip(self.columns, cells))]
        spare = room - sum(least)
        if spare < 0:
            return None
        widths = list(least)
        for k in sorted((k for k, name in enumerate(self.columns) if name in self.wrapped), key=lambda k: -full[k]):
            grow = min(spare, full[k] - widths[k])
            widths[k] += grow
            spare -= grow
        return widths

    def _table(self, widths: Sequence[int], boxed: bool) -> Table:
        table = Table(title=self.title, title_justify="left", caption=self.caption, caption_justify="left")
        if not boxed:
            table.box, table.pad_edge = None, False
        for name, w in zip(self.columns, widths):
            table.add_column(name, justify="right" if name in self.right else "left", width=w, no_wrap=True)
        for row in self.rows:
            table.add_row(*(Text(_wrap(cell, w)) if name in self.wrapped else Text(cell)
                            for name, cell, w in zip(self.columns, row, widths)))
        return table
