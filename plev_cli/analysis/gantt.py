"""Gantt charts of plans (thesis fig. 6.1): one lane per robot resource, a bar per action.

An action is drawn in every lane of a resource it holds (a base motion holds them all).  Bars carry the
action's step number; a legend gives its label and predicted duration.  Given an execution log (or the
simulator's records), a thinner hatched bar below shows the measured duration, at the logged start.

Colours follow the action (the operator with all its arguments), not its step number: the same action has
the same colour in every panel of a figure.  Several panels share one time axis.

Output: rich text for the terminal, PNG or SVG through matplotlib (Agg backend, no display needed).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from plev_cli.analysis.figure import DPI, FORMATS, output_format, pyplot, write_figure
from plev_cli.analysis.views import action_text, plan_label, plan_starts
from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.durations.table import ESTIMATE

__all__ = ["DPI", "FORMATS", "output_format", "write_figure", "Bar", "Chart", "short_label", "build_chart",
           "plan_chart", "measured_from_log", "measured_from_records", "palette", "legend_rows",
           "save", "record_drawer"]

NO_LANE = "none"  # lane of an action that holds no resource
FIG_WIDTH_IN = 10.0
LANE_HEIGHT_IN = 0.55
EXTRA_HEIGHT_IN = 1.3
LEGEND_ROW_IN = 0.2
LEGEND_GAP_IN = 0.5  # from the axes' bottom to the legend: room for the tick labels and "time (s)"
# area names shortened in labels; each prefix gets its own lower-case tag, so no two areas look alike
AREA_PREFIXES = (("PREMANIPULATIONAREA", "pre:"), ("MANIPULATIONAREA", "manip:"), ("NEARAREA", "near:"))
Action = tuple[str, tuple[str, ...], float]  # (operator, arguments, predicted duration)
Measured = tuple[float, float] | None  # (start, duration) of an action as executed, or None


@dataclass(frozen=True, slots=True)
class Bar:
    lane: str
    action: int  # index in the plan (shown as step number action + 1)
    label: str
    start: float
    duration: float
    measured: bool = False
    key: str = ""  # the full action (operator and arguments): what its colour follows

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

    @property
    def has_measured(self) -> bool:
        return any(b.measured for b in self.bars)


def short_label(op: str, args: Sequence[str]) -> str:
    """``!MOVE_BASE_PARAM PREMANIPULATIONAREASOUTHTABLE4 FAST …`` → ``MOVE_BASE_PARAM pre:SOUTHTABLE4 FAST …``:
    the operator without ``!``, area prefixes shortened to a tag that still tells them apart."""
    words = []
    for a in args:
        for prefix, tag in AREA_PREFIXES:
            if a.startswith(prefix) and len(a) > len(prefix):
                a = tag + a[len(prefix):]
                break
        words.append(a)
    return " ".join([op.lstrip("!"), *words])


def _labels(actions: Sequence[Action]) -> list[str]:
    """Short labels, except where two different actions would share one: those keep their full text."""
    short = [short_label(op, args) for op, args, _ in actions]
    keys_of: dict[str, set[str]] = {}
    for label, (op, args, _) in zip(short, actions):
        keys_of.setdefault(label, set()).add(action_text(op, args))
    return [label if len(keys_of[label]) == 1 else action_text(op, args)
            for label, (op, args, _) in zip(short, actions)]


def lanes_of(holds: frozenset[str], resources: Sequence[str]) -> list[str]:
    got = [r for r in resources if r in holds]
    return got or [NO_LANE]


def build_chart(title: str, actions: Sequence[Action], starts: Sequence[float],
                holds: Callable[[tuple], frozenset[str]], resources: Sequence[str],
                measured: Sequence[Measured] | None = None, notes: Sequence[str] | None = None) -> Chart:
    """``actions``: (op, args, predicted duration); ``starts``: predicted starts; ``holds(step)``: the
    resources a step holds; ``measured``: per action (start, duration) or None; ``notes``: per action a
    flag appended to its label (e.g. "estimated", "unknown"), or ""."""
    bars: list[Bar] = []
    used: set[str] = set()
    for i, ((op, args, dur), label) in enumerate(zip(actions, _labels(actions))):
        label += f" ({notes[i]})" if notes and notes[i] else ""
        key = action_text(op, args)
        for lane in lanes_of(holds((op, *args)), resources):
            used.add(lane)
            bars.append(Bar(lane, i, label, float(starts[i]), float(dur), key=key))
            m = measured[i] if measured else None
            if m is not None:
                m_start, m_dur = m
                bars.append(Bar(lane, i, label, float(m_start), float(m_dur), measured=True, key=key))
    lanes = tuple(r for r in (*resources, NO_LANE) if r in used)
    makespan = max((s + a[2] for s, a in zip(starts, actions)), default=0.0)
    return Chart(title, lanes, tuple(bars), makespan)


def plan_chart(problem: str, plan: Any, mode: str, holds: Callable[[tuple], frozenset[str]],
               resources: Sequence[str], measured: Sequence[Measured] | None = None,
               outcomes: Sequence[str] | None = None) -> Chart:
    """The chart of an evaluated plan (``evaluate.PlanResult``) under schedule ``mode``; unknown and
    estimated durations are flagged in the labels, and so is every ``outcomes[i]`` but "success"."""
    acts = [(a.op, a.args, a.duration) for a in plan.actions]
    title = (f"{problem} plan {plan_label(plan)}: {len(acts)} steps, {plan.parallel_in(mode):.1f} s parallel "
             f"({plan.sequential:.1f} s sequential)")
    notes = []
    for i, a in enumerate(plan.actions):
        flags = ["unknown, costed 0" if not a.known else "estimated" if a.source == ESTIMATE else ""]
        flags.append(outcomes[i] if outcomes and outcomes[i] not in ("", "success") else "")
        notes.append(", ".join(f for f in flags if f))
    return build_chart(title, acts, plan_starts(plan, mode), holds, resources, measured, notes)


# --------------------------------------------------------------------------- measured durations


def _unpack(row: Any) -> tuple[Any, str | None]:
    """A log row, or a (row, "file:line") pair as ``durations.read_log`` returns them."""
    return (row[0], row[1]) if isinstance(row, tuple) else (row, None)


def _mismatch(where: str | None, index: int, text: str, plan: str, count: int, runs: int) -> DataError:
    if count == 0:
        what = f"{text} is not a step of {plan}"
    else:
        what = f"{text} is logged more often than {plan} has it ({count}×)"
    hint = f" (the log holds {runs} runs: overlay one at a time)" if runs > 1 else ""
    path, _, line = (where or "").rpartition(":")
    loc = Loc(path, int(line), 1) if line.isdigit() else Loc("--log", 1, 1)
    row = "" if where else f"log row {index + 1}: "
    return DataError(f"{row}{what}: the log does not belong to the plan{hint}", loc)


def measured_from_log(rows: Sequence[Any], actions: Sequence[Action], starts: Sequence[float],
                      plan: str = "the plan") -> list[Measured]:
    """Match the log's rows to the plan's actions in order (the k-th logged execution of an action is its
    k-th occurrence in the plan).  A row whose action the plan does not have (or has fewer times) means
    the log belongs to another plan: a DataError naming the first such row.  Only successful rows are
    measured; logged starts are shifted so the first matched one is 0."""
    occurrences: dict[tuple, list[int]] = {}
    for i, (op, args, _) in enumerate(actions):
        occurrences.setdefault((op, tuple(args)), []).append(i)
    taken: dict[tuple, int] = {}
    picked: list[Any] = [None] * len(actions)
    for k, item in enumerate(rows):
        row, where = _unpack(item)
        key = (row.operator, tuple(row.arguments))
        if str(row.operator).startswith("!!"):
            continue  # planner bookkeeping, never a robot action
        slots = occurrences.get(key, [])
        n = taken.get(key, 0)
        if n >= len(slots):
            runs = len({_unpack(r)[0].run for r in rows})
            raise _mismatch(where, k, action_text(*key), plan, len(slots), runs)
        taken[key] = n + 1
        if row.outcome == "success" and row.seconds is not None:
            picked[slots[n]] = row
    timed = [r.start for r in picked if r is not None and r.start is not None]
    t0 = min(timed) if timed else 0.0
    return [None if r is None else (r.start - t0 if r.start is not None else starts[i], r.seconds)
            for i, r in enumerate(picked)]


def measured_from_records(records: Sequence[Any], n: int) -> list[Measured]:
    """The simulator's records (``.index``, ``.start``, ``.end``) per plan action; attempts that did not
    succeed are measured too (up to where they stopped)."""
    out: list[Measured] = [None] * n
    for r in records:
        if 0 <= r.index < n:
            out[r.index] = (float(r.start), float(r.end) - float(r.start))
    return out


def palette(charts: Sequence[Chart]) -> dict[str, int]:
    """A colour number per distinct action, in order of first appearance over the charts."""
    order: dict[str, int] = {}
    for chart in charts:
        for bar in sorted(chart.bars, key=lambda b: b.action):
            order.setdefault(bar.key or bar.label, len(order))
    return order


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


MEASURED_ENTRY = "measured (thin hatched bar below the predicted one)"


def legend_texts(chart: Chart) -> list[str]:
    """A panel's legend: per action its number, label and durations; then the measured bars' entry."""
    texts = [f"{number} {label}  {dur} s" + (f" (measured {meas} s)" if meas else "")
             for number, label, _start, dur, meas in legend_rows(chart)]
    return texts + ([MEASURED_ENTRY] if chart.has_measured else [])


def panel_height(chart: Chart) -> float:
    """Inches: title and axis, the lanes, and the legend below them (one line per entry)."""
    return EXTRA_HEIGHT_IN + LANE_HEIGHT_IN * len(chart.lanes) + LEGEND_ROW_IN * len(legend_texts(chart))


def figure_size(charts: Sequence[Chart]) -> tuple[float, float]:
    """Inches; the height a whole number of pixels at DPI, a hair above it: matplotlib before 3.11
    truncates height·dpi (4.85 in · 100 = 484.99999999999994 → 484 px), later ones round it."""
    return FIG_WIDTH_IN, (round(sum(panel_height(c) for c in charts) * DPI) + 1e-9) / DPI


def colour(cmap: Any, k: int) -> Any:
    """The k-th colour of tab20: its ten strong colours first, then their light twins."""
    return cmap((2 * k) % 20 + (k // 10) % 2)


def save(charts: Sequence[Chart], path: str | Path) -> Path:
    """Draw the charts, one panel each on one shared time axis, to ``path`` (.png or .svg).  Written to
    a temporary file first, so a failure leaves nothing half-written."""
    fmt = output_format(path)
    plt = pyplot()
    w, h = figure_size(charts)
    heights = [panel_height(c) for c in charts]
    fig, axes = plt.subplots(len(charts), 1, figsize=(w, h), dpi=DPI, squeeze=False, sharex=True,
                             gridspec_kw={"height_ratios": heights})
    try:
        colours = palette(charts)
        horizon = max((c.horizon for c in charts), default=0.0) or 1.0
        for ax, chart in zip(axes[:, 0], charts):
            _draw(ax, chart, plt.get_cmap("tab20"), colours)
            ax.set_xlim(0, horizon * 1.02)
            ax.tick_params(labelbottom=True)  # every panel keeps its time labels
        fig.tight_layout()
        return write_figure(fig, path, fmt)
    finally:
        plt.close(fig)


def _draw(ax: Any, chart: Chart, cmap: Any, colours: dict[str, int]) -> None:
    n = len(chart.lanes)
    for row, lane in enumerate(chart.lanes):
        y = n - 1 - row
        for bar in (b for b in chart.bars if b.lane == lane):
            fill = colour(cmap, colours[bar.key or bar.label])
            if bar.measured:
                ax.broken_barh([(bar.start, bar.duration)], (y - 0.42, 0.2), facecolors="none",
                               edgecolors=fill, hatch="///", linewidth=0.8)
                continue
            ax.broken_barh([(bar.start, bar.duration)], (y - 0.2, 0.55), facecolors=fill, alpha=0.9,
                           edgecolors="black", linewidth=0.5)
            ax.text(bar.start + bar.duration / 2, y + 0.075, f"{bar.action + 1}", ha="center", va="center",
                    fontsize=8, color="black", fontweight="bold")
    ax.set_yticks(range(n))
    ax.set_yticklabels(list(reversed(chart.lanes)))
    ax.set_ylim(-0.6, n - 0.4)
    ax.set_xlabel("time (s)")
    ax.set_title(chart.title, fontsize=10)
    ax.grid(axis="x", linestyle=":", linewidth=0.5)
    _legend(ax, chart, cmap, colours)


def _legend(ax: Any, chart: Chart, cmap: Any, colours: dict[str, int]) -> None:
    from matplotlib.patches import Patch  # matplotlib is optional: loaded only when a picture is drawn
    from matplotlib.transforms import offset_copy  # (the same)
    keys = [key for _, key in sorted({b.action: b.key or b.label for b in chart.bars}.items())]
    texts = legend_texts(chart)
    handles = [Patch(facecolor=colour(cmap, colours[key]), edgecolor="black", linewidth=0.5, label=text)
               for key, text in zip(keys, texts)]
    if chart.has_measured:
        handles.append(Patch(facecolor="none", edgecolor="black", hatch="///", label=MEASURED_ENTRY))
    below = offset_copy(ax.transAxes, fig=ax.figure, y=-LEGEND_GAP_IN, units="inches")
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.0, 0.0), bbox_transform=below,
              fontsize=7, frameon=False, borderaxespad=0.0)


def record_drawer(problem: str, plan: Any, mode: str, holds: Callable[[tuple], frozenset[str]],
                  resources: Sequence[str], records: Sequence[Any]) -> Callable[[Path], Path]:
    """What ``sim.record.write_record`` calls to draw its Gantt: the plan's chart as ``plev gantt`` draws
    it (the same lanes), with the simulator's measured bars below the predicted ones."""
    n = len(plan.actions)
    outcomes = [""] * n
    for r in records:
        if 0 <= r.index < n:
            outcomes[r.index] = r.outcome if r.outcome == "success" else f"measured: {r.outcome}"
    chart = plan_chart(problem, plan, mode, holds, resources, measured_from_records(records, n), outcomes)

    def draw(path: Path) -> Path:
        return save([chart], path)
    return draw
