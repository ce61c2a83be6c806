"""JSON documents for scripts (docs/plev.md): evaluations, sensitivity analyses, Gantt charts.

Every plan is named by its number from 1 (``"plan": 8``), the same number the text output prints.
Every plan object says what ``PlanResult`` calls the same things (``plan_fields``): ``steps`` the list of its
actions, each ``[operator, argument, ...]``; ``n_steps`` their count; ``sequential`` (M2); ``parallel`` (M3,
the thesis's nested schedule); ``parallel_earliest`` (the earliest-start schedule).
Numbers are always valid JSON: floats are written with the shortest repr that round-trips (Python's
``repr``; computed values are not rounded, so a script gets exactly what plev compared), and a value
that is not finite — which JSON cannot hold — is written as ``null``.
"""

from __future__ import annotations

import json
import math
from typing import Any

from plev_cli.analysis import gantt as gantt_mod
from plev_cli.analysis import sensitivity as sens
from plev_cli.analysis.views import plan_number
from plev_cli.evaluator.choice.choose import Choice
from plev_cli.evaluator.choice.evaluation import Action, Evaluation, PlanResult, Saving
from plev_cli.evaluator.choice.metrics import METRICS
from plev_cli.evaluator.parallel.schedule import to_json


def number(x: float) -> float | None:
    """A float for JSON: itself (written as its shortest round-trip repr), None when not finite."""
    return x if math.isfinite(x) else None


def clean(value: Any) -> Any:
    """``value`` with every float made JSON-safe (``number``) and tuples as lists."""
    if isinstance(value, bool) or value is None or isinstance(value, (int, str)):
        return value
    if isinstance(value, float):
        return number(value)
    if isinstance(value, dict):
        return {str(k): clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean(v) for v in value]
    return clean(float(value))  # Fraction, numpy scalars


def dumps(doc: Any) -> str:
    """The document as indented JSON text that every JSON reader accepts."""
    return json.dumps(clean(doc), indent=2, allow_nan=False)


def _number_of(ev: Evaluation, index: int | None) -> int | None:
    """The plan number of the plan at position ``index`` of ``ev.plans`` (None stays None)."""
    return None if index is None else plan_number(ev.plans[index])


def action_json(a: Action) -> dict:
    return {"op": a.op, "args": list(a.args), "duration": a.duration, "std": a.std, "known": a.known,
            "source": a.source}


def plan_fields(p: PlanResult) -> dict[str, Any]:
    """The names every JSON plan shares with ``PlanResult``: steps, n_steps, sequential, parallel (nested,
    M3) and parallel_earliest; whichever schedule a document chose by, its ``schedule_mode`` names."""
    return {"steps": [list(s) for s in p.steps], "n_steps": p.n_steps, "sequential": p.sequential,
            "parallel": p.parallel, "parallel_earliest": p.parallel_earliest}


def plan_json(p: PlanResult, rank: int) -> dict:
    return {
        "plan": plan_number(p),
        **plan_fields(p),
        "actions": [action_json(a) for a in p.actions],
        "schedule": to_json(p.schedule),
        "rank": rank,
        "known": p.known,
        "decompositions": p.decompositions,
        "starts": list(p.earliest.starts),
        "critical_path": list(p.earliest.critical_path),
        "edges": [list(e) for e in sorted(p.graph.edges)],
        "deviation": {
            "sequential_alg3": p.deviations.sequential_alg3,
            "sequential_sound": p.deviations.sequential_sound,
            "parallel_alg3": p.deviations.parallel_alg3,
            "parallel_sound": p.deviations.parallel_sound,
            "earliest_sound": p.deviations.earliest_sound,
        },
    }


def _saving_json(s: Saving | None) -> dict | None:
    return None if s is None else {"sequential": s.sequential, "parallel": s.parallel}


def evaluation_json(ev: Evaluation, choice: Choice | None = None, chose: bool = True) -> dict:
    """The documented evaluation document (docs/plev.md): ``plans`` in planner order, ``best`` names each
    metric's plan by number.  A deviation-aware ``choice`` adds ``best[<metric>]`` and ``stochastic``;
    ``chose``: the command chose by ``choice`` (``"metric"`` names it; ``plev plan`` only scores)."""
    mode = ev.settings.schedule
    ranks = {p.index: r for r, p in enumerate(ev.ranking(), start=1)}
    doc = {
        "problem": ev.problem,
        "domain": ev.domain,
        "plans": [plan_json(p, ranks[p.index]) for p in ev.plans],
        "best": {m: _number_of(ev, ev.choices[m]) for m in METRICS},
        "decompositions": ev.decompositions,
        "unknown": ev.settings.unknown,
        "schedule_mode": mode,
        "savings": {m: _saving_json(ev.saving(m)) for m in METRICS},
        "estimated": [" ".join((op, *args)) for op, args in ev.estimated],
        "search": None if ev.search is None else ev.search.to_json(),
    }
    if choice is not None:
        if chose:
            doc["metric"] = str(choice.metric)
        if choice.scores is not None:
            _add_stochastic(doc, ev, choice)
    return doc


def _add_stochastic(doc: dict, ev: Evaluation, choice: Choice) -> None:
    scored = choice.scores
    if scored is None:  # not a deviation-aware metric
        return
    name = str(choice.metric)
    doc["best"][name] = _number_of(ev, scored.index)
    mine = None if scored.index is None else ev.plans[scored.index]
    doc["savings"][name] = _saving_json(ev.saving_of(mine))
    doc["stochastic"] = {"metric": name, "kind": scored.metric.kind, "value": scored.metric.value,
                         "chosen": _number_of(ev, scored.index),
                         "scores": [{"plan": _number_of(ev, i), **sc.to_json()} for i, sc in scored.scores]}


def analysis_json(a: sens.Analysis, ev: Evaluation) -> dict:
    """``plev sensitivity``'s document: each metric's switch points and winning plan per interval."""
    def bound(x):
        return None if x is None else float(x)
    metrics = {}
    for m, segs in a.envelopes.items():
        metrics[m] = {"switch_points": [float(x) for x in sens.switch_points(segs)],
                      "segments": [{"from": bound(s.lo), "to": bound(s.hi), "plan": _number_of(ev, s.winner)}
                                   for s in segs]}
    return {"problem": ev.problem, "vary": str(a.spec.pattern), "kind": a.spec.kind,
            "reference": str(a.spec.reference) if a.spec.reference else None, "unit": a.spec.unit,
            "label": a.spec.label, "domain": [bound(a.lo), bound(a.hi)], "current": [float(x) for x in a.current],
            "metrics": metrics, "estimated": [" ".join((op, *args)) for op, args in ev.estimated],
            "plans": {str(_number_of(ev, i)): {"steps": [list(s) for s in ev.plans[i].steps],
                                               "n_steps": ev.plans[i].n_steps} for i in a.relevant()}}


def chart_json(chart: gantt_mod.Chart, ev: Evaluation, index: int, choice: Choice | None) -> dict:
    """One Gantt chart: its lanes and bars, and the plan's score under a deviation-aware metric."""
    doc: dict[str, object] = {"plan": _number_of(ev, index), "title": chart.title, "lanes": list(chart.lanes),
           "makespan": chart.makespan,
           "bars": [{"lane": b.lane, "action": b.action, "label": b.label, "start": b.start,
                     "duration": b.duration, "measured": b.measured} for b in chart.bars]}
    scored = None if choice is None else choice.scores
    score = None if scored is None else scored.score_of(index)
    if scored is not None and score is not None:
        doc["score"] = {"metric": str(scored.metric), **score.to_json()}
    return doc


def gantt_json(ev: Evaluation, charts: list[tuple[int, gantt_mod.Chart]], chosen: int | None,
               choice: Choice | None) -> dict:
    """``plev gantt``'s document: the charts of the given plans (position in ``ev.plans``, chart)."""
    return {"problem": ev.problem, "chosen": _number_of(ev, chosen),
            "charts": [chart_json(c, ev, i, choice) for i, c in charts],
            "estimated": [" ".join((op, *args)) for op, args in ev.estimated]}
