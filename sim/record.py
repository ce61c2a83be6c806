"""``plev execute --record DIR``: a top-down PNG of the world with the driven paths and a Gantt chart of
the measured schedule (matplotlib, headless Agg backend)."""

from __future__ import annotations

from pathlib import Path

from plev_cli.errors import DataError, Loc

from .executor import ExecutionResult
from .world import World

OUTCOME_COLOURS = {"success": "#4c72b0", "failure": "#dd8452", "collision": "#c44e52", "precondition": "#8172b3"}


def write_record(directory: Path, world: World, result: ExecutionResult, plan) -> list[Path]:
    """Write ``world.png`` and ``gantt.png`` into ``directory``; returns the paths written."""
    import matplotlib  # heavy and needed only with --record: loaded here, not when sim is imported

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after choosing the headless backend (hence not at the top either)

    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise DataError(f"cannot create the record directory: {e.strerror or e}", Loc(str(directory))) from None
    out = [directory / "world.png", directory / "gantt.png"]
    fig = _top_down(plt, world, result)
    fig.savefig(out[0], dpi=120)
    plt.close(fig)
    fig = _gantt(plt, result, plan)
    fig.savefig(out[1], dpi=120, bbox_inches="tight")
    plt.close(fig)
    return out


def _top_down(plt, world: World, result: ExecutionResult):
    from matplotlib.patches import Rectangle  # matplotlib is loaded lazily (see write_record)

    (x0, y0), (x1, y1) = world.bounds()
    fig, ax = plt.subplots(figsize=(10, 10 * (y1 - y0 + 1) / (x1 - x0 + 1)))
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
    for a in world.areas.values():
        ax.plot(a.pose.x, a.pose.y, marker="o", markersize=3, color="#2a9d8f")
    for k, path in enumerate(result.paths):  # what the path planner planned, dashed
        xs, ys = [p[0] for p in path], [p[1] for p in path]
        ax.plot(xs, ys, "--", linewidth=1, color=plt.cm.viridis(k / max(1, len(result.paths) - 1)))
        if len(xs) > 1:
            ax.annotate("", xy=(xs[-1], ys[-1]), xytext=(xs[-2], ys[-2]),
                        arrowprops={"arrowstyle": "->", "color": "black"})
    if result.trace:  # where the base actually went
        ax.plot([q[1] for q in result.trace], [q[2] for q in result.trace], "-", linewidth=2.5, color="#e76f51",
                alpha=0.8, label="driven")
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlim(x0 - 0.5, x1 + 0.5)
    ax.set_ylim(y0 - 0.5, y1 + 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    status = "succeeded" if result.succeeded else f"failed: {result.failure}"
    ax.set_title(f"driven path, {result.total:.1f} s simulated ({status})", fontsize=9)
    fig.tight_layout()
    return fig


def _gantt(plt, result: ExecutionResult, plan):
    records = sorted(result.records, key=lambda r: r.index)
    fig, ax = plt.subplots(figsize=(13, 0.5 * len(records) + 1.5))
    for row, r in enumerate(records):
        ax.barh(row, max(r.duration, 0.05), left=r.start, color=OUTCOME_COLOURS.get(r.outcome, "grey"))
        predicted = plan.actions[r.index].duration if plan is not None and r.index < len(plan.actions) else None
        label = f"{r.duration:.1f} s" + (f" (pred. {predicted:.1f})" if predicted else "")
        ax.text(r.end + 0.3, row, label, va="center", fontsize=7)
    ax.set_yticks(range(len(records)))
    ax.set_yticklabels([" ".join((r.operator,) + r.arguments) for r in records], fontsize=6)
    ax.set_xlim(0, max(result.total, 1.0) * 1.18)
    ax.invert_yaxis()
    ax.set_xlabel("simulated time (s)")
    ax.set_title("measured schedule", fontsize=9)
    fig.tight_layout()
    return fig
