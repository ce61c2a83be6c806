"""Exact switch points: where the best plan changes as one quantity varies (beyond thesis ch. 7).

Every action's duration is an affine function ``a + b·x`` of one variable ``x`` (a shift added to the
actions a pattern matches, a slow − fast difference, or the length of a drive).  Then

- a plan's sequential duration is a sum of affine functions: affine;
- its parallel duration folds sums (sequences) and maxima (parallel blocks, or the critical path of its
  dependency graph): a continuous, convex, piecewise-linear function;
- a metric's choice is the plan on the *lower envelope* of these functions.

All arithmetic is on :class:`fractions.Fraction` (floats convert exactly), so every breakpoint and every
switch point is exact, not sampled or regressed.
"""

from __future__ import annotations

import textwrap
from bisect import bisect_right
from dataclasses import dataclass
from fnmatch import fnmatchcase
from fractions import Fraction
from types import MappingProxyType
from typing import Callable, Mapping, Sequence

from plev_cli.errors import Loc, PlevError
from plev_cli.evaluator.graph import earliest_finishes
from plev_cli.evaluator.schedule import Node, fold

Bound = Fraction | None  # None: unbounded (−∞ below, +∞ above)


@dataclass(frozen=True, slots=True)
class Line:
    """``a + b·x``."""

    a: Fraction
    b: Fraction = Fraction(0)

    def at(self, x: Fraction) -> Fraction:
        return self.a + self.b * x

    def plus(self, other: "Line") -> "Line":
        return Line(self.a + other.a, self.b + other.b)


ZERO = Line(Fraction(0))


def line(a, b=0) -> Line:
    return Line(Fraction(a), Fraction(b))


def crossing(p: Line, q: Line) -> Fraction | None:
    """Where two lines meet (None when parallel)."""
    if p.b == q.b:
        return None
    return (q.a - p.a) / (p.b - q.b)


@dataclass(frozen=True, slots=True)
class Pwl:
    """A continuous piecewise-linear function on the real line.

    ``pieces[k]`` holds on ``(breaks[k-1], breaks[k])``, with ``breaks[-1] = −∞`` and ``breaks[n] = +∞``.
    """

    breaks: tuple[Fraction, ...]
    pieces: tuple[Line, ...]

    def piece(self, x: Fraction) -> Line:
        """The piece on the open interval containing ``x`` (right of ``x`` when ``x`` is a break)."""
        return self.pieces[bisect_right(self.breaks, x)]

    def at(self, x: Fraction) -> Fraction:
        return self.piece(x).at(x)


def affine(ln: Line) -> Pwl:
    return Pwl((), (ln,))


def _intervals(points: Sequence[Fraction]) -> list[tuple[Bound, Bound]]:
    pts = sorted(set(points))
    bounds: list[Bound] = [None, *pts, None]
    return list(zip(bounds[:-1], bounds[1:]))


def sample(lo: Bound, hi: Bound) -> Fraction:
    """A point strictly inside ``(lo, hi)``."""
    if lo is None and hi is None:
        return Fraction(0)
    if lo is None:
        return hi - 1
    if hi is None:
        return lo + 1
    return (lo + hi) / 2


def _inside(x: Fraction, lo: Bound, hi: Bound) -> bool:
    return (lo is None or x > lo) and (hi is None or x < hi)


def crossings(lines: Sequence[Line], lo: Bound, hi: Bound) -> list[Fraction]:
    """Every point strictly inside ``(lo, hi)`` where two of the lines meet."""
    out = set()
    distinct = sorted(set(lines), key=lambda ln: (ln.b, ln.a))
    for i, p in enumerate(distinct):
        for q in distinct[i + 1:]:
            x = crossing(p, q)
            if x is not None and _inside(x, lo, hi):
                out.add(x)
    return sorted(out)


def _simplify(breaks: list[Fraction], pieces: list[Line]) -> Pwl:
    kb, kp = [], [pieces[0]]
    for x, p in zip(breaks, pieces[1:]):
        if p != kp[-1]:
            kb.append(x)
            kp.append(p)
    return Pwl(tuple(kb), tuple(kp))


def _combine(fs: Sequence[Pwl], pick: Callable[[list[Line], Fraction], Line], split: bool) -> Pwl:
    """Pointwise combination of functions whose result is, between breaks, one of (or a sum of) lines."""
    points = [b for f in fs for b in f.breaks]
    breaks: list[Fraction] = []
    pieces: list[Line] = []
    for lo, hi in _intervals(points):
        lines = [f.piece(sample(lo, hi)) for f in fs]
        inner = crossings(lines, lo, hi) if split else []
        for sub_lo, sub_hi in _intervals_between(lo, hi, inner):
            if pieces:
                breaks.append(sub_lo)
            pieces.append(pick(lines, sample(sub_lo, sub_hi)))
    return _simplify(breaks, pieces)


def _intervals_between(lo: Bound, hi: Bound, inner: list[Fraction]) -> list[tuple[Bound, Bound]]:
    bounds: list[Bound] = [lo, *inner, hi]
    return list(zip(bounds[:-1], bounds[1:]))


def pwl_sum(fs: Sequence[Pwl]) -> Pwl:
    if not fs:
        return affine(ZERO)

    def total(lines, _x):
        out = ZERO
        for ln in lines:
            out = out.plus(ln)
        return out
    return _combine(fs, total, split=False)


def pwl_max(fs: Sequence[Pwl]) -> Pwl:
    if not fs:
        return affine(ZERO)
    return _combine(fs, lambda lines, x: max(lines, key=lambda ln: (ln.at(x), ln.b)), split=True)


# --------------------------------------------------------------------------- plan durations


def sequential_function(lines: Sequence[Line]) -> Pwl:
    out = ZERO
    for ln in lines:
        out = out.plus(ln)
    return affine(out)


def nested_function(node: Node, lines: Sequence[Line]) -> Pwl:
    """The nested schedule's duration: sequences add, parallel blocks take the maximum (eq. 5.2–5.3)."""
    return fold(node, lambda i: affine(lines[i]), pwl_sum, pwl_max)


def earliest_function(preds: Sequence[Sequence[int]], lines: Sequence[Line]) -> Pwl:
    """The critical path of a dependency graph: ``finish_j = max(finish of preds) + d_j``, then the max."""
    finish = earliest_finishes(preds, lambda j: affine(lines[j]), lambda start, d: pwl_sum([start, d]), pwl_max,
                               affine(ZERO))
    return pwl_max(finish)


# --------------------------------------------------------------------------- lower envelope


@dataclass(frozen=True, slots=True)
class Segment:
    """On ``(lo, hi)`` the function ``winner`` is the smallest."""

    lo: Bound
    hi: Bound
    winner: int


def lower_envelope(fs: Sequence[Pwl], keys: Sequence | None = None, lo: Bound = None,
                   hi: Bound = None) -> tuple[Segment, ...]:
    """Which function is smallest where, on ``[lo, hi]``.  Ties go to the smallest ``keys[i]``
    (default: the index).  Adjacent segments with the same winner are merged, so every inner
    boundary of the result is a switch point."""
    if not fs:
        return ()
    keys = list(range(len(fs))) if keys is None else list(keys)
    points = [b for f in fs for b in f.breaks if _inside(b, lo, hi)]
    points += [p for p in (lo, hi) if p is not None]
    out: list[Segment] = []
    for a, b in _intervals(points):
        if (lo is not None and (a is None or a < lo)) or (hi is not None and (b is None or b > hi)):
            continue
        lines = [f.piece(sample(a, b)) for f in fs]
        for sa, sb in _intervals_between(a, b, crossings(lines, a, b)):
            x = sample(sa, sb)
            w = min(range(len(fs)), key=lambda i: (lines[i].at(x), keys[i]))
            if out and out[-1].winner == w:
                out[-1] = Segment(out[-1].lo, sb, w)
            else:
                out.append(Segment(sa, sb, w))
    return tuple(out)


def switch_points(segments: Sequence[Segment]) -> tuple[Fraction, ...]:
    return tuple(s.lo for s in segments[1:])


def winner_at(segments: Sequence[Segment], x: Fraction) -> int | None:
    """The winner on the segment containing ``x`` (right of ``x`` at a switch point)."""
    for s in segments:
        if (s.lo is None or x >= s.lo) and (s.hi is None or x < s.hi):
            return s.winner
    if segments and segments[-1].hi is not None and x == segments[-1].hi:
        return segments[-1].winner
    return None


# --------------------------------------------------------------------------- what varies

VARY_KINDS = ("shift", "diff", "length")


class VaryError(PlevError):
    """A --vary / --range value the user gave cannot be used."""


@dataclass(frozen=True, slots=True)
class Pattern:
    """An operator pattern and argument patterns (shell wildcards ``*``, ``?``, ``[..]``, upper case).

    Fewer argument patterns than arguments match a prefix: ``!MOVE_BASE_PARAM * SLOW`` matches every
    SLOW drive whatever its origin."""

    tokens: tuple[str, ...]

    def matches(self, op: str, args: Sequence[str]) -> bool:
        if len(self.tokens) - 1 > len(args):
            return False
        return fnmatchcase(op.upper(), self.tokens[0]) and all(
            fnmatchcase(str(a).upper(), p) for a, p in zip(args, self.tokens[1:]))

    def __str__(self) -> str:
        return " ".join(self.tokens)


def _is_literal(token: str) -> bool:
    return not any(c in token for c in "*?[")


def parse_pattern(text: str, where: str = "--vary", col: int = 1) -> Pattern:
    tokens = text.upper().split()
    if not tokens:
        raise VaryError("empty action pattern; expected an operator and argument patterns, "
                        "e.g. '!MOVE_BASE_PARAM * SLOW'", Loc(where, 1, col))
    op = tokens[0]
    if not op.startswith(("!", "*", "?", "[")):
        op = "!" + op
    return Pattern((op, *tokens[1:]))


@dataclass(frozen=True, slots=True)
class VarySpec:
    """What ``x`` is.

    - ``shift``: ``x`` seconds are added to every matched action;
    - ``diff``: every action matched by ``pattern`` lasts as long as its twin under ``reference`` plus ``x``
      (the twin: the same action with ``reference``'s literal tokens where the two patterns differ), so ``x``
      is e.g. the slow − fast driving time difference;
    - ``length``: every matched drive is ``x`` metres long and lasts ``a + b·x`` by the per-speed driving model.
    """

    kind: str
    pattern: Pattern
    reference: Pattern | None = None

    @property
    def unit(self) -> str:
        return "m" if self.kind == "length" else "s"

    @property
    def label(self) -> str:
        if self.kind == "shift":
            return f"shift added to {self.pattern} (s)"
        if self.kind == "diff":
            return f"{self.pattern} − {self.reference} (s)"
        return f"length of {self.pattern} (m)"


def parse_vary(text: str, where: str = "--vary") -> VarySpec:
    """``[shift:]PATTERN``, ``[diff:]PATTERN - PATTERN`` or ``length:PATTERN``."""
    kind, body, col = "shift", text, 1
    head, sep, rest = text.partition(":")
    if sep and head.strip().lower() in VARY_KINDS:
        kind, body, col = head.strip().lower(), rest, len(head) + 2
    elif sep and _is_literal(head) and " " not in head.strip():
        raise VaryError(f"unknown kind {head.strip()!r}; expected one of {', '.join(VARY_KINDS)}",
                        Loc(where, 1, 1))
    if " - " in body:
        if kind == "length":
            raise VaryError("length: takes one pattern, not a difference", Loc(where, 1, col + body.index(" - ")))
        left, _, right = body.partition(" - ")
        spec = VarySpec("diff", parse_pattern(left, where, col),
                        parse_pattern(right, where, col + len(left) + 3))
        _check_twins(spec, where, col)
        return spec
    if kind == "diff":
        raise VaryError("diff: needs two patterns, 'PATTERN - REFERENCE'", Loc(where, 1, col))
    return VarySpec(kind, parse_pattern(body, where, col))


def _check_twins(spec: VarySpec, where: str, col: int) -> None:
    p, r = spec.pattern.tokens, spec.reference.tokens
    if len(p) != len(r):
        raise VaryError(f"the two patterns of a difference need as many tokens ({len(p)} vs {len(r)})",
                        Loc(where, 1, col))
    for a, b in zip(p, r):
        if a != b and not (_is_literal(a) and _is_literal(b)):
            raise VaryError(f"{a} vs {b}: where the patterns differ both tokens must be literal",
                            Loc(where, 1, col))
    if p == r:
        raise VaryError("the two patterns of a difference are the same", Loc(where, 1, col))


def twin(spec: VarySpec, op: str, args: Sequence[str]) -> tuple[str, tuple[str, ...]]:
    """The reference action an action matched by ``spec.pattern`` is measured against."""
    items = [op, *args]
    for k, (a, b) in enumerate(zip(spec.pattern.tokens, spec.reference.tokens)):
        if a != b:
            items[k] = b
    return items[0], tuple(items[1:])


def parse_range(text: str, where: str = "--range") -> tuple[Bound, Bound]:
    """``LO:HI`` with either side empty for unbounded."""
    lo_text, sep, hi_text = text.partition(":")
    if not sep:
        raise VaryError(f"range {text!r} is not LO:HI (either side may be empty)", Loc(where, 1, 1))

    def num(s: str, col: int) -> Bound:
        if not s.strip():
            return None
        try:
            return Fraction(s.strip())
        except (ValueError, ZeroDivisionError):
            raise VaryError(f"{s.strip()!r} is not a number", Loc(where, 1, col)) from None
    lo, hi = num(lo_text, 1), num(hi_text, len(lo_text) + 2)
    if lo is not None and hi is not None and lo >= hi:
        raise VaryError(f"empty range: {lo_text} is not below {hi_text}", Loc(where, 1, 1))
    return lo, hi


# --------------------------------------------------------------------------- durations as lines


@dataclass(frozen=True, slots=True)
class ActionCost:
    """What the analysis needs of one plan step."""

    op: str
    args: tuple[str, ...]
    mean: float
    known: bool


@dataclass(frozen=True, slots=True)
class DriveLine:
    """A drive's duration as a function of its length (from :mod:`plev_cli.estimate`)."""

    line: Line
    length: Fraction  # the drive's length in the world


def action_line(spec: VarySpec, action: ActionCost, lookup, drives) -> tuple[Line, Fraction | None]:
    """The action's duration as ``a + b·x`` and, when it varies, the ``x`` of its present duration.

    ``lookup(op, args)`` → an Estimate (``.mean``, ``.known``) for twins; ``drives(op, args)`` →
    a :class:`DriveLine` or None (length mode)."""
    if not spec.pattern.matches(action.op, action.args):
        return line(action.mean), None
    if spec.kind == "shift":
        return line(action.mean, 1), Fraction(0)
    if spec.kind == "diff":
        top, targs = twin(spec, action.op, action.args)
        est = lookup(top, targs)
        if not est.known:
            raise VaryError(f"{' '.join((action.op, *action.args))}: its reference {' '.join((top, *targs))} "
                            "has no duration", Loc("--vary", 1, 1))
        return line(est.mean, 1), Fraction(action.mean) - Fraction(est.mean)
    drive = drives(action.op, action.args)
    if drive is None:
        raise VaryError(f"{' '.join((action.op, *action.args))} is not a drive between two areas of the world, "
                        "or no driving model covers its speed", Loc("--vary", 1, 1))
    return drive.line, drive.length


def domain_of(lines: Sequence[Line]) -> tuple[Bound, Bound]:
    """Where every varying duration stays non-negative."""
    lo: Bound = None
    hi: Bound = None
    for ln in lines:
        if ln.b > 0:
            z = -ln.a / ln.b
            lo = z if lo is None else max(lo, z)
        elif ln.b < 0:
            z = -ln.a / ln.b
            hi = z if hi is None else min(hi, z)
    return lo, hi


def intersect(a: tuple[Bound, Bound], b: tuple[Bound, Bound]) -> tuple[Bound, Bound]:
    lo = a[0] if b[0] is None else b[0] if a[0] is None else max(a[0], b[0])
    hi = a[1] if b[1] is None else b[1] if a[1] is None else min(a[1], b[1])
    return lo, hi


# --------------------------------------------------------------------------- the analysis

METRICS = ("steps", "sequential", "parallel")


@dataclass(frozen=True, slots=True)
class PlanShape:
    """One distinct plan: its steps with durations, its nested schedule, its dependency graph."""

    index: int
    actions: tuple[ActionCost, ...]
    schedule: Node
    preds: tuple[tuple[int, ...], ...] | None = None  # needed for schedule mode "earliest"

    @property
    def known(self) -> bool:
        return all(a.known for a in self.actions)


@dataclass(frozen=True, slots=True)
class Analysis:
    spec: VarySpec
    lo: Bound
    hi: Bound
    current: tuple[Fraction, ...]  # x at which the matched actions have their present durations
    plans: tuple[int, ...]  # the plans compared (plan indices)
    functions: Mapping[str, tuple[Pwl, ...]]  # metric → one function per compared plan
    envelopes: Mapping[str, tuple[Segment, ...]]  # metric → segments, winners are plan indices

    def function(self, metric: str, plan: int) -> Pwl:
        return self.functions[metric][self.plans.index(plan)]

    def relevant(self) -> tuple[int, ...]:
        """Plans chosen somewhere by some metric."""
        return tuple(sorted({s.winner for segs in self.envelopes.values() for s in segs}))


def plan_function(plan: PlanShape, lines: Sequence[Line], metric: str, mode: str) -> Pwl:
    if metric == "steps":
        return affine(line(len(plan.actions)))
    if metric == "sequential":
        return sequential_function(lines)
    if mode == "earliest":
        if plan.preds is None:
            raise ValueError("schedule mode 'earliest' needs the plan's dependency graph")
        return earliest_function(plan.preds, lines)
    return nested_function(plan.schedule, lines)


def analyse(plans: Sequence[PlanShape], spec: VarySpec, lookup=None, drives=None,
            metrics: Sequence[str] = METRICS, mode: str = "nested", bounds: tuple[Bound, Bound] = (None, None),
            unknown: str = "zero") -> Analysis:
    """Every metric's choice as a function of ``x``, exactly.

    ``unknown="skip"`` leaves out plans with an action that has no duration (as the evaluator does);
    ties go to the earlier plan in planner order."""
    pool = [p for p in plans if p.known or unknown == "zero"]
    all_lines: list[tuple[Line, ...]] = []
    varying: list[Line] = []
    current: set[Fraction] = set()
    for p in pool:
        pairs = [action_line(spec, a, lookup, drives) for a in p.actions]
        all_lines.append(tuple(ln for ln, _ in pairs))
        varying += [ln for ln, x0 in pairs if x0 is not None]
        current |= {x0 for _, x0 in pairs if x0 is not None}
    if not varying:
        raise VaryError(f"{spec.pattern} matches no action of the plans compared", Loc("--vary", 1, 1))
    natural = domain_of(varying)
    if spec.kind == "length":  # a length is never negative
        natural = intersect(natural, (Fraction(0), None))
    lo, hi = intersect(natural, bounds)
    if lo is not None and hi is not None and lo >= hi:
        raise VaryError("no value of the varied quantity keeps every duration non-negative inside --range",
                        Loc("--range", 1, 1))
    functions, envelopes = {}, {}
    for m in metrics:
        fs = tuple(plan_function(p, ls, m, mode) for p, ls in zip(pool, all_lines))
        segs = lower_envelope(fs, [p.index for p in pool], lo, hi)
        functions[m] = fs
        envelopes[m] = tuple(Segment(s.lo, s.hi, pool[s.winner].index) for s in segs)
    return Analysis(spec, lo, hi, tuple(sorted(current)), tuple(p.index for p in pool),
                    MappingProxyType(functions), MappingProxyType(envelopes))


# --------------------------------------------------------------------------- figures 7.1, 7.2, 7.4

PLOT_SIZE_IN = (8.0, 5.0)
PLOT_DPI = 100
PLOT_METRICS = ("sequential", "parallel")


def plot_range(a: Analysis) -> tuple[Fraction, Fraction]:
    """What to draw: the switch points and present values with some room, inside the domain."""
    pts = [p for m in PLOT_METRICS if m in a.envelopes for p in switch_points(a.envelopes[m])]
    pts += list(a.current)
    pts = pts or [b for b in (a.lo, a.hi) if b is not None] or [Fraction(0)]
    lo_pt, hi_pt = min(pts), max(pts)
    pad = max((hi_pt - lo_pt) * Fraction(3, 10), Fraction(1))
    lo = lo_pt - pad if a.lo is None else max(a.lo, lo_pt - pad)
    hi = hi_pt + pad if a.hi is None else min(a.hi, hi_pt + pad)
    return lo, hi


def polyline(f: Pwl, lo: Fraction, hi: Fraction) -> tuple[list[float], list[float]]:
    xs = [lo, *(b for b in f.breaks if lo < b < hi), hi]
    return [float(x) for x in xs], [float(f.at(x)) for x in xs]


def plot(a: Analysis, path, names: Mapping[int, str], title: str = "") -> None:
    """Duration against the varied quantity: per relevant plan a solid line (parallel) and a dashed
    one (sequential); switch points marked and labelled; the present value(s) as a grey line."""
    from plev_cli.analysis.gantt import output_format, write_figure
    fmt = output_format(path, "--plot")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lo, hi = plot_range(a)
    fig, ax = plt.subplots(figsize=PLOT_SIZE_IN, dpi=PLOT_DPI)
    try:
        cmap = plt.get_cmap("tab10")
        for k, plan in enumerate(a.relevant()):
            for metric, style in (("parallel", "-"), ("sequential", "--")):
                if metric in a.functions:
                    xs, ys = polyline(a.function(metric, plan), lo, hi)
                    ax.plot(xs, ys, style, color=cmap(k % 10), label=f"{names.get(plan, plan)} {metric}")
        _mark_switches(ax, a)
        for k, x in enumerate(a.current):
            ax.axvline(float(x), color="grey", linewidth=0.8, alpha=0.6, label=None if k else "present value")
        ax.set_xlim(float(lo), float(hi))
        ax.set_xlabel("\n".join(textwrap.wrap(a.spec.label, 90)), fontsize=9)
        ax.set_ylabel("plan duration (s)")
        ax.set_title(title, fontsize=10)
        ax.grid(linestyle=":", linewidth=0.5)
        ax.legend(fontsize=7)
        fig.tight_layout()
        write_figure(fig, path, fmt)
    finally:
        plt.close(fig)


def _mark_switches(ax, a: Analysis) -> None:
    for metric, marker in (("parallel", "o"), ("sequential", "s")):
        for seg_before, seg_after in zip(a.envelopes.get(metric, ()), a.envelopes.get(metric, ())[1:]):
            x = seg_after.lo
            y = a.function(metric, seg_after.winner).at(x)
            ax.plot([float(x)], [float(y)], marker, color="black", markersize=5)
            ax.annotate(f"{float(x):.2f} {a.spec.unit}", (float(x), float(y)), textcoords="offset points",
                        xytext=(5, -12 if metric == "parallel" else 6), fontsize=8)
