"""A mission as one self-contained HTML page (``--record DIR`` → ``report.html``): no network, inline SVG
and a few lines of our own script.

- the schedule: each plan as planned (outlined where a replan replaced it) and every attempt as executed, one lane per resource (the
  resource model's lanes) on one time axis, faults (red ticks) and replans (dashed lines) marked;
- each plan chosen, why (its critical path: the chain of actions that sets its duration), and the plans
  considered at each replan with their predicted values;
- every action's measured duration against its prediction (mean ± σ).
"""

from __future__ import annotations

import html
import json
from collections.abc import Sequence

from plev_cli.evaluator.parallel.resources import ResourceModel
from plev_cli.evaluator.replan import Executed, Mission, Segment

WIDTH, LANE, LEFT = 960, 26, 150
COLOURS = {"succeeded": "#2a9d8f", "failed": "#e63946", "cancelled": "#f4a261", "planned": "#a8dadc"}


def _esc(x: object) -> str:
    return html.escape(str(x), quote=True)


def _lanes(model: ResourceModel, action: str) -> list[str]:
    return sorted(model.holds(tuple(action.split()))) or ["other"]


def _planned(segment: Segment) -> list[tuple[str, float, float]]:
    """(action, start, end) of a segment's plan on its earliest-start schedule, from the segment's start."""
    plan = segment.plan
    starts = plan.earliest.starts
    return [(" ".join((a.op,) + a.args), segment.start + starts[i], segment.start + starts[i] + a.duration)
            for i, a in enumerate(plan.actions)]


def schedule_svg(mission: Mission, model: ResourceModel, faults: Sequence[tuple[float, str]]) -> str:
    rows: list[tuple[str, str, float, float, str, str]] = []  # lane, kind, start, end, label, colour
    for k, segment in enumerate(mission.segments):
        until = mission.segments[k + 1].start if k + 1 < len(mission.segments) else float("inf")
        for action, s, e in _planned(segment):
            kind = "planned" if s < until else "planned abandoned"  # never started: a replan came first
            for lane in _lanes(model, action):
                rows.append((lane, kind, s, e, f"plan {k + 1}: {action}", COLOURS["planned"]))
    for ran in mission.executed:
        for lane in _lanes(model, ran.action):
            rows.append((lane, "executed", ran.start, ran.end, f"{ran.action} ({ran.outcome})",
                         COLOURS.get(ran.outcome, "#888")))
    rows.sort(key=lambda r: ("abandoned" in r[1], r[5] in (COLOURS["failed"], COLOURS["cancelled"])))  # on top
    lanes = sorted({r[0] for r in rows})
    horizon = max([r[3] for r in rows] + [mission.end, 1.0])
    scale = (WIDTH - LEFT - 20) / horizon
    height = 40 + len(lanes) * 2 * LANE + 30
    parts = [f'<svg id="schedule" xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" '
             f'role="img" aria-label="planned and executed schedule">']
    for k, lane in enumerate(lanes):
        y = 30 + k * 2 * LANE
        parts.append(f'<text x="4" y="{y + 16}" font-size="12">{_esc(lane)} plan</text>'
                     f'<text x="4" y="{y + LANE + 16}" font-size="12">{_esc(lane)} run</text>')
        for lane2, kind, s, e, label, colour in rows:
            if lane2 != lane:
                continue
            yy = y + (0 if kind.startswith("planned") else LANE)
            paint = ('fill="none" stroke="#457b9d" stroke-dasharray="3 2"' if "abandoned" in kind
                     else f'fill="{colour}" stroke="#ffffff" stroke-width="1"')
            least = 4.0 if colour in (COLOURS["failed"], COLOURS["cancelled"]) else 1.0  # a failure at once shows
            parts.append(f'<rect class="bar {kind}" x="{LEFT + s * scale:.1f}" y="{yy + 3}" '
                         f'width="{max(least, (e - s) * scale):.1f}" height="{LANE - 6}" {paint}>'
                         f'<title>{_esc(label)}: {s:.1f}–{e:.1f} s</title></rect>')
    bottom = 30 + len(lanes) * 2 * LANE
    for seg in mission.segments[1:]:
        x = LEFT + seg.start * scale
        parts.append(f'<line class="replan" x1="{x:.1f}" y1="20" x2="{x:.1f}" y2="{bottom}" stroke="#1d3557" '
                     f'stroke-dasharray="4 3"><title>replan at {seg.start:.1f} s</title></line>')
    for t, what in faults:
        x = LEFT + t * scale
        parts.append(f'<path class="fault" d="M{x:.1f} 12 l-5 -8 h10 z" fill="#e63946"><title>{_esc(what)} '
                     f'at {t:.1f} s</title></path>')
    for k in range(6):
        t = horizon * k / 5
        parts.append(f'<text x="{LEFT + t * scale:.1f}" y="{bottom + 18}" font-size="11" text-anchor="middle">'
                     f'{t:.0f} s</text>')
    parts.append("</svg>")
    return "".join(parts)


def durations_svg(executed: Sequence[Executed]) -> str:
    """Measured (dot) against predicted (bar: mean, whisker ± σ), one row per attempt."""
    rows = [x for x in executed if x.outcome == "succeeded"]
    top = max([x.end - x.start for x in rows] + [x.predicted + (x.std or 0) for x in rows] + [1.0])
    scale = (WIDTH - 360) / top
    parts = [f'<svg id="durations" xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" '
             f'height="{20 + 18 * len(rows)}" role="img" aria-label="measured against predicted durations">']
    for k, x in enumerate(rows):
        y = 14 + 18 * k
        sd = x.std or 0.0
        parts.append(f'<text x="4" y="{y + 4}" font-size="11">{_esc(x.action[:48])}</text>'
                     f'<rect x="340" y="{y - 5}" width="{x.predicted * scale:.1f}" height="10" fill="#a8dadc"/>'
                     f'<line x1="{340 + (x.predicted - sd) * scale:.1f}" x2="{340 + (x.predicted + sd) * scale:.1f}" '
                     f'y1="{y}" y2="{y}" stroke="#457b9d"/>'
                     f'<circle class="measured" cx="{340 + (x.end - x.start) * scale:.1f}" cy="{y}" r="4" '
                     f'fill="#1d3557"><title>measured {x.end - x.start:.2f} s, predicted {x.predicted:.2f} ± '
                     f'{sd:.2f} s</title></circle>')
    parts.append("</svg>")
    return "".join(parts)


def _segment_html(k: int, seg: Segment, why: str) -> str:
    head = "the first plan" if k == 0 else f"replan {k} at {seg.start:.1f} s"
    trigger = "" if seg.trigger is None else f" after <em>{_esc(seg.trigger.cause)} {_esc(seg.trigger.action)}"\
        f"</em> ({_esc(seg.trigger.reason)})"
    latency = "" if seg.latency is None else f"; detection to new plan {seg.latency * 1000:.0f} ms"
    considered = "".join(f"<tr><td>{'#' + str(n) if n is not None else '?'}</td><td>{v:.1f}</td></tr>"
                         for n, v in sorted(seg.considered, key=lambda p: p[1])[:12])
    steps = "".join(f"<li>{_esc(' '.join(s))}</li>" for s in seg.plan.steps)
    return (f'<section class="segment"><h3>{head}{trigger}{latency}</h3>'
            f"<p>tasks: {_esc('; '.join(' '.join(t) for t in seg.tasks) or 'none')}</p>"
            f"<p>chosen: plan #{seg.plan.number}, {len(seg.plan.steps)} steps.</p>"
            f'<pre class="why">{_esc(why)}</pre><ol>{steps}</ol>'
            f"<details><summary>{len(seg.considered)} plan(s) considered</summary><table><tr><th>plan</th>"
            f"<th>predicted (s)</th></tr>{considered}</table></details></section>")


def render_report(mission: Mission, model: ResourceModel, faults: Sequence[tuple[float, str]],
                  explanations: Sequence[str]) -> str:
    """The page; ``explanations[k]`` says why segment k's plan was chosen (its critical path)."""
    status = "succeeded" if mission.succeeded else f"failed: {mission.reason}"
    segments = "".join(_segment_html(k, s, explanations[k] if k < len(explanations) else "")
                       for k, s in enumerate(mission.segments))
    decisions = "".join(f"<tr><td>{d.time:.1f}</td><td>{_esc(d.cause)}</td><td>{_esc(d.choice)}</td>"
                        f"<td>{_esc(d.action)}</td><td>{_esc(d.reason)}</td></tr>" for d in mission.decisions)
    data = json.dumps({"replans": mission.replans, "succeeded": mission.succeeded,
                       "executed": len(mission.executed)}).replace("</", "<\\/")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>plev run: {_esc(mission.problem)}</title>
<style>body{{font:14px sans-serif;margin:1em 2em;color:#222}} table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:2px 6px}} .segment{{border-left:3px solid #457b9d;padding-left:1em}}</style>
</head><body>
<h1>{_esc(mission.problem)}: mission {_esc(status)}</h1>
<p id="summary">metric {_esc(mission.metric)}; {mission.replans} replan(s); {len(mission.executed)} attempts;
ended at {mission.end:.1f} s.</p>
<h2>Planned and executed schedule</h2>
<p>Upper row of each resource: each plan as planned from the moment it was chosen (dashed outline: the part a
replan replaced); lower row: what ran (green succeeded, red failed, orange cancelled). Red triangles: faults;
dashed lines: replans.</p>
{schedule_svg(mission, model, faults)}
<h2>Plans and why</h2>{segments}
<h2>Decisions</h2><table id="decisions"><tr><th>time (s)</th><th>cause</th><th>decision</th><th>action</th>
<th>why</th></tr>{decisions}</table>
<h2>Durations measured against predicted</h2>{durations_svg(mission.executed)}
<script>
"use strict";
const run = {data};
const bars = document.querySelectorAll("#schedule rect.bar").length;
document.getElementById("summary").dataset.bars = String(bars);
document.title += run.succeeded ? " (succeeded)" : " (failed)";
</script>
</body></html>
"""
