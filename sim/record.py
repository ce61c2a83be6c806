"""``plev execute --record DIR``: a top-down PNG of the world with the driven paths, and a Gantt chart of the
measured schedule (matplotlib, headless Agg backend).

The world picture marks where the base started and where it ended its last drive, and has a legend for
every kind of mark (the area dots included); its title names the problem and the plan.  The Gantt chart is
drawn by the caller's ``gantt`` function (``plev_cli.analysis.gantt.record_drawer``), so it has exactly the
per-resource lanes of ``plev gantt`` — the simulator itself never imports the analyses.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.files import write_atomically
from plev_cli.optional import need

from .executor import ExecutionResult
from .world import World

AREA_COLOUR = "#2a9d8f"
DRIVEN_COLOUR = "#e76f51"
START_COLOUR = "#2a6f2a"
GOAL_COLOUR = "#b8860b"


def write_record(directory: Path, world: World, result: ExecutionResult, plan: Any, title: str = "",
                 gantt: Callable[[Path], Path] | None = None) -> list[Path]:
    """Write ``world.png`` (and ``gantt.png`` when a ``gantt`` drawer is given) into ``directory``;
    ``title`` names the problem and plan (e.g. ``door plan #8``).  Returns the paths written."""
    need("matplotlib").use("Agg")  # the plots extra: MissingExtra without it
    import matplotlib.pyplot as plt  # after use("Agg"): no display is ever needed

    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise DataError(f"cannot create the record directory: {e.strerror or e}", Loc(str(directory))) from None
    out = [directory / "world.png"]
    fig = _top_down(plt, world, result, title)
    try:
        write_atomically(out[0], lambda stream: fig.savefig(stream, format="png", dpi=120,
                                                           metadata={"Software": None}), binary=True)
    finally:
        plt.close(fig)
    if gantt is not None:
        out.append(gantt(directory / "gantt.png"))
    return out


def _nearest_area(world: World, x: float, y: float) -> str:
    """The name of the area whose pose is closest to (x, y), lower case."""
    best = min(world.areas.values(), key=lambda a: math.hypot(a.pose.x - x, a.pose.y - y), default=None)
    return "" if best is None else best.name.lower()


def _ends(result: ExecutionResult) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """Where the base started and where it stopped: the driven trace, else the planned paths."""
    if result.trace:
        return (result.trace[0][1], result.trace[0][2]), (result.trace[-1][1], result.trace[-1][2])
    points = [p for path in result.paths for p in path]
    return (points[0], points[-1]) if points else None


def _draw_world(ax: Any, world: World) -> None:
    from matplotlib.patches import Rectangle  # matplotlib is optional: loaded only when a record is written

    for b in world.static_boxes():
        lintel = b.name.startswith("LINTEL")
        colour = "#d9d0c1" if lintel else ("#555555" if b.name.startswith("WALL") else "#a0522d")
        ax.add_patch(Rectangle((b.lo[0], b.lo[1]), b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], color=colour,
                               alpha=0.5 if lintel else 0.9))
        if not b.name.startswith(("WALL", "LINTEL")):
            ax.text((b.lo[0] + b.hi[0]) / 2, (b.lo[1] + b.hi[1]) / 2, b.name.lower(), ha="center", va="center",
                    fontsize=7, color="white")
    for name, room in world.rooms.items():
        ax.text(room[0][0] + 0.2, room[1][1] - 0.4, name.lower(), fontsize=10, color="#333333")
    for d in world.doors.values():
        ax.text(d.center[0], d.center[1] - 0.45, f"{d.name.lower()} ({d.property.lower()})", ha="center", fontsize=7)
    xs = [a.pose.x for a in world.areas.values()]
    ys = [a.pose.y for a in world.areas.values()]
    ax.plot(xs, ys, "o", markersize=3, color=AREA_COLOUR, linestyle="none",
            label="area (a pose a drive can target)")


def _draw_run(ax: Any, plt: Any, world: World, result: ExecutionResult) -> None:
    for k, path in enumerate(result.paths):  # what the path planner planned, dashed
        xs, ys = [p[0] for p in path], [p[1] for p in path]
        ax.plot(xs, ys, "--", linewidth=1, color=plt.cm.viridis(k / max(1, len(result.paths) - 1)),
                label="planned path (one colour per drive)" if k == 0 else None)
        if len(xs) > 1:
            ax.annotate("", xy=(xs[-1], ys[-1]), xytext=(xs[-2], ys[-2]),
                        arrowprops={"arrowstyle": "->", "color": "black"})
    if result.trace:  # where the base actually went
        ax.plot([q[1] for q in result.trace], [q[2] for q in result.trace], "-", linewidth=2.5, color=DRIVEN_COLOUR,
                alpha=0.8, label="driven")
    ends = _ends(result)
    if ends is not None:
        (sx, sy), (gx, gy) = ends
        ax.plot(sx, sy, "s", markersize=10, color=START_COLOUR, label=f"start ({_nearest_area(world, sx, sy)})")
        ax.plot(gx, gy, "*", markersize=16, color=GOAL_COLOUR, markeredgecolor="black",
                label=f"{'goal' if result.succeeded else 'stopped'} ({_nearest_area(world, gx, gy)})")


def _top_down(plt: Any, world: World, result: ExecutionResult, title: str) -> Any:
    (x0, y0), (x1, y1) = world.bounds()
    fig, ax = plt.subplots(figsize=(10, 10 * (y1 - y0 + 1) / (x1 - x0 + 1)))
    _draw_world(ax, world)
    _draw_run(ax, plt, world, result)
    ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    ax.set_xlim(x0 - 0.5, x1 + 0.5)
    ax.set_ylim(y0 - 0.5, y1 + 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    status = "succeeded" if result.succeeded else f"failed: {result.failure}"
    head = f"{title}: " if title else ""
    ax.set_title(f"{head}driven path, {result.total:.1f} s simulated ({status})", fontsize=10)
    fig.tight_layout()
    return fig
