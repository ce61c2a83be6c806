"""``plev txx show``'s table: per action n kept, mean, std, filtered out, window, stored, failed."""

from __future__ import annotations

from collections.abc import Sequence

from plev_cli.evaluator.durations.store import ActionStats
from plev_cli.evaluator.files import format_number
from plev_cli.render.fitted import FittedTable

# the columns after "action"; short headers so that 80 columns hold them all
STATS_COLUMNS: tuple[str, ...] = ("n", "mean", "std", "out", "window", "stored", "failed")


def stats_table(stats: Sequence[ActionStats]) -> FittedTable:
    """The store's statistics, one row per action (``txx show``); the caption says what the columns are.
    An action wraps between its operator and arguments, never inside a name (:class:`FittedTable`)."""
    rows = [(" ".join((s.operator,) + s.arguments), str(s.kept), _seconds(s.mean), _seconds(s.std),
             str(s.filtered), str(s.window), str(s.stored), str(sum(n for _, n in s.unsuccessful))) for s in stats]
    caption = "n: kept of the window (newest 50), out: filtered out; seconds" if stats else "no durations stored yet"
    return FittedTable(None, ("action", *STATS_COLUMNS), rows, wrapped=("action",), right=STATS_COLUMNS,
                       caption=caption)


def _seconds(x: float | None) -> str:
    """Seconds to 4 decimals (the full value: --format json or txx export)."""
    return "-" if x is None else format_number(round(x, 4))
