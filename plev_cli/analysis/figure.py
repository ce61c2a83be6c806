"""Writing matplotlib figures: the format from the file's suffix, written by the one output writer (nothing
half-written on failure, a device or FIFO never replaced), and no date or tool version inside (the same figure gives the same bytes)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.files import write_atomically
from plev_cli.optional import need

DPI = 100
FORMATS = ("png", "svg")


def output_format(path: str | Path, where: str = "--out") -> str:
    """``png`` or ``svg`` from the suffix of ``path``; anything else is the user's mistake at ``where``."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise DataError(f"cannot write {suffix or 'a file without suffix'}: use .png or .svg", Loc(where, 1, 1))
    return suffix


def pyplot() -> Any:
    """matplotlib.pyplot on the headless Agg backend (the plots extra: MissingExtra without it)."""
    need("matplotlib").use("Agg")
    import matplotlib.pyplot as plt  # after use("Agg"): no display is ever needed
    return plt


def write_figure(fig: Any, path: str | Path, fmt: str, dpi: int = DPI) -> Path:
    """Save ``fig`` to ``path`` by the output rules of ``files.write_atomically`` (a regular file
    replaced whole, a device or FIFO written in place, a symlink's target written)."""
    import matplotlib  # heavy optional dependency: loaded only when a picture is written

    def save(stream: Any) -> None:
        with matplotlib.rc_context({"svg.hashsalt": "plev"}):  # stable SVG ids
            fig.savefig(stream, format=fmt, dpi=dpi, metadata=_metadata(fmt))

    write_atomically(path, save, binary=True)
    return Path(path)


def _metadata(fmt: str) -> dict[str, None]:
    """No creation date or tool version in the file: the same chart gives the same bytes."""
    return {"Date": None, "Creator": None} if fmt == "svg" else {"Software": None}
