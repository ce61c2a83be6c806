"""Gantt charts of plans (thesis fig. 6.1): one lane per robot resource, a bar per action.

An action is drawn in every lane of a resource it holds (a base motion holds them all).  Bars carry the
action's label and its predicted duration; given an execution log, a thinner bar below shows the measured
duration (placed at the logged start when the log has times, else at the predicted start).

Output: rich text for the terminal, PNG or SVG through matplotlib (Agg backend, no display needed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from rich.text import Text

from plev_cli.errors import DataError, Loc

NO_LANE = "none"  # lane of an action that holds no resource
FIG_WIDTH_IN = 10.0
LANE_HEIGHT_IN = 0.55
EXTRA_HEIGHT_IN = 1.3
DPI = 100
FORMATS = ("png", "svg")


@dataclass(frozen=True, slots=True)
class Bar:
    lane: str
    action: int  # index in the plan
    label: str
    start: float
    duration: float
    measured: bool = False

    @property
    def end(self) -> float:
        return self.start + self.duration


@dataclass(frozen=True, slots=True)
class Chart:
    title: str
    lanes: tuple[str, ...]
    bars: tuple[Bar, ...]
    makespan: float  # predicted

    @property
    def horizon(self) -> float:
        return max([self.makespan, *(b.end for b in self.bars)], default=0.0)


def short_label(op: str, args: Sequence[str]) -> str:
    """``!MOVE_BASE_PARAM PREMANIPULATIONAREASOUTHTABLE4 FAST …`` → ``MOVE_BASE_PARAM TABLE4 FAST``:
    the operator without ``!`` and the arguments with their common area prefixes dropped."""
    words = []
    for a in args:
        for prefix in ("PREMANIPULATIONAREA", "MANIPULATIONAREA", "NEARAREA"):
            if a.startswith(prefix) and len(a) > len(prefix):
                a = a[len(prefix):]
                break
        words.append(a)
    return " ".join([op.lstrip("!"), *words])


def lanes_of(holds: frozenset[str], resources: Sequence[str]) -> list[str]:
    got = [r for r in resources if r in holds]
    return got or [NO_LANE]


def build_chart(title: str, actions: Sequence[tuple[str, tuple[str, ...], float]], starts: Sequence[float],
                holds: Callable[[tuple], frozenset[str]], resources: Sequence[str],
                measured: Sequence[tuple[float, float] | None] | None = None,
                notes: Sequence[str] | None = None) -> Chart:
    """``actions``: (op, args, predicted duration); ``starts``: predicted starts; ``holds(step)``: the
    resources a step holds; ``measured``: per action (start, duration) or None; ``notes``: per action a
    flag appended to its label (e.g. "estimated", "unknown"), or ""."""
    bars: list[Bar] = []
    used: set[str] = set()
    for i, (op, args, dur) in enumerate(actions):
        label = short_label(op, args) + (f" ({notes[i]})" if notes and notes[i] else "")
        for lane in lanes_of(holds((op, *args)), resources):
            used.add(lane)
            bars.append(Bar(lane, i, label, float(starts[i]), float(dur)))
            if measured and measured[i] is not None:
                m_start, m_dur = measured[i]
                bars.append(Bar(lane, i, label, float(m_start), float(m_dur), measured=True))
    lanes = tuple(r for r in (*resources, NO_LANE) if r in used)
    makespan = max((s + a[2] for s, a in zip(starts, actions)), default=0.0)
    return Chart(title, lanes, tuple(bars), makespan)


# --------------------------------------------------------------------------- measured durations


def measured_from_log(rows: Sequence, actions: Sequence[tuple[str, tuple[str, ...], float]],
                      starts: Sequence[float]) -> list[tuple[float, float] | None]:
    """Match successful log rows to the plan's actions in order (the k-th occurrence of an action takes
    the k-th logged execution of it).  Logged starts are shifted so the first matched one is 0."""
    pool: dict[tuple, list] = {}
    for r in rows:
        if r.outcome == "success" and r.seconds is not None:
            pool.setdefault((r.operator, tuple(r.arguments)), []).append(r)
    picked = []
    for op, args, _ in actions:
        queue = pool.get((op, tuple(args)), [])
        picked.append(queue.pop(0) if queue else None)
    timed = [r.start for r in picked if r is not None and r.start is not None]
    t0 = min(timed) if timed else 0.0
    out: list[tuple[float, float] | None] = []
    for i, r in enumerate(picked):
        if r is None:
            out.append(None)
        else:
            start = r.start - t0 if r.start is not None else starts[i]
            out.append((start, r.seconds))
    return out


# --------------------------------------------------------------------------- terminal


LANE_WIDTH = 12
COLOURS = ("cyan", "green", "yellow", "magenta", "blue", "red")


def _bar_text(bar: Bar, width: int) -> str:
    if width <= 1:
        return str(bar.action + 1)[-1]
    body = f"{bar.action + 1} {bar.label}"[: width - 2]
    return "[" + body.ljust(width - 2, "=" if not bar.measured else "-") + "]"


def _row(bars: Sequence[Bar], scale: float, width: int) -> Text:
    cells = [" "] * (width + 1)
    styles: list[str | None] = [None] * (width + 1)
    for bar in sorted(bars, key=lambda b: b.start):
        a = int(round(bar.start * scale))
        b = max(a + 1, int(round(bar.end * scale)))
        for k, ch in enumerate(_bar_text(bar, b - a)):
            if a + k <= width:
                cells[a + k] = ch
                styles[a + k] = COLOURS[bar.action % len(COLOURS)]
    text = Text()
    for ch, st in zip(cells, styles):
        text.append(ch, style=st)
    return text


def _axis(horizon: float, scale: float, width: int) -> Text:
    step = _tick_step(horizon)
    line = [" "] * (width + 8)
    t = 0.0
    while t <= horizon + 1e-9:
        label = f"{t:g}"
        pos = int(round(t * scale))
        for k, ch in enumerate("|" + label):
            if pos + k < len(line):
                line[pos + k] = ch
        t += step
    return Text("".join(line).rstrip())


def _tick_step(horizon: float) -> float:
    raw = max(horizon, 1.0) / 8
    mag = 10 ** math.floor(math.log10(raw))
    return next(m * mag for m in (1, 2, 5, 10) if m * mag >= raw)


def render_text(chart: Chart, width: int = 80) -> list[Text]:
    """The chart as lines of rich Text: a title, one row per lane (and one for measured bars), an axis."""
    horizon = chart.horizon or 1.0
    scale = width / horizon
    out = [Text(f"{chart.title}  (predicted {chart.makespan:.1f} s)", style="bold")]
    for lane in chart.lanes:
        pred = [b for b in chart.bars if b.lane == lane and not b.measured]
        meas = [b for b in chart.bars if b.lane == lane and b.measured]
        out.append(Text(lane.ljust(LANE_WIDTH)) + _row(pred, scale, width))
        if meas:
            out.append(Text("  measured".ljust(LANE_WIDTH)) + _row(meas, scale, width))
    out.append(Text(" " * LANE_WIDTH) + _axis(horizon, scale, width))
    return out


def legend_rows(chart: Chart) -> list[tuple[str, str, str, str, str]]:
    """(number, action, start, predicted, measured) per action, in plan order."""
    seen: dict[int, list[Bar]] = {}
    for b in chart.bars:
        seen.setdefault(b.action, []).append(b)
    rows = []
    for i in sorted(seen):
        pred = next(b for b in seen[i] if not b.measured)
        meas = next((b for b in seen[i] if b.measured), None)
        rows.append((str(i + 1), pred.label, f"{pred.start:.1f}", f"{pred.duration:.1f}",
                     f"{meas.duration:.1f}" if meas else ""))
    return rows


# --------------------------------------------------------------------------- PNG / SVG


def figure_size(charts: Sequence[Chart]) -> tuple[float, float]:
    lanes = sum(len(c.lanes) for c in charts)
    return FIG_WIDTH_IN, EXTRA_HEIGHT_IN * len(charts) + LANE_HEIGHT_IN * lanes


def output_format(path, where: str = "--out") -> str:
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise DataError(f"cannot write {suffix or 'a file without suffix'}: use .png or .svg", Loc(where, 1, 1))
    return suffix


def save(charts: Sequence[Chart], path) -> Path:
    """Draw the charts, one panel each, to ``path`` (.png or .svg).  Written to a temporary file first,
    so a failure leaves nothing half-written."""
    fmt = output_format(path)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    w, h = figure_size(charts)
    heights = [EXTRA_HEIGHT_IN + LANE_HEIGHT_IN * len(c.lanes) for c in charts]
    fig, axes = plt.subplots(len(charts), 1, figsize=(w, h), dpi=DPI, squeeze=False,
                             gridspec_kw={"height_ratios": heights})
    try:
        for ax, chart in zip(axes[:, 0], charts):
            _draw(ax, chart)
        fig.tight_layout()
        return write_figure(fig, path, fmt)
    finally:
        plt.close(fig)


def write_figure(fig, path, fmt: str) -> Path:
    import matplotlib
    target = Path(path)
    tmp = target.with_name(f".{target.name}.tmp")
    try:
        with matplotlib.rc_context({"svg.hashsalt": "plev"}):  # stable SVG ids
            fig.savefig(tmp, format=fmt, dpi=DPI, metadata=_metadata(fmt))
        tmp.replace(target)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise DataError(f"cannot write: {e.strerror}", Loc(str(path), 1, 1)) from None
    return target


def _metadata(fmt: str) -> dict:
    """No creation date or tool version in the file: the same chart gives the same bytes."""
    return {"Date": None, "Creator": None} if fmt == "svg" else {"Software": None}


def _draw(ax, chart: Chart) -> None:
    import matplotlib.pyplot as plt
    cmap = plt.get_cmap("tab10")
    n = len(chart.lanes)
    for row, lane in enumerate(chart.lanes):
        y = n - 1 - row
        for bar in (b for b in chart.bars if b.lane == lane):
            colour = cmap(bar.action % 10)
            if bar.measured:
                ax.broken_barh([(bar.start, bar.duration)], (y - 0.42, 0.2), facecolors="none",
                               edgecolors=colour, hatch="///", linewidth=0.8)
                continue
            ax.broken_barh([(bar.start, bar.duration)], (y - 0.2, 0.55), facecolors=colour, alpha=0.85,
                           edgecolors="black", linewidth=0.5)
            ax.text(bar.start + bar.duration / 2, y + 0.075, f"{bar.action + 1}", ha="center", va="center",
                    fontsize=8, color="white", fontweight="bold")
    ax.set_yticks(range(n))
    ax.set_yticklabels(list(reversed(chart.lanes)))
    ax.set_xlim(0, chart.horizon * 1.02 or 1)
    ax.set_ylim(-0.6, n - 0.4)
    ax.set_xlabel("time (s)")
    ax.set_title(chart.title, fontsize=10)
    ax.grid(axis="x", linestyle=":", linewidth=0.5)
    _legend(ax, chart, cmap)


def _legend(ax, chart: Chart, cmap) -> None:
    from matplotlib.patches import Patch
    handles = []
    for number, label, start, dur, meas in legend_rows(chart):
        text = f"{number} {label}  {dur} s" + (f" (measured {meas} s)" if meas else "")
        handles.append(Patch(facecolor=cmap((int(number) - 1) % 10), label=text))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
