"""The parallelizer (thesis ch. 5, after Einig 2012): a sequential plan → a dependency graph → schedules.

Input: the plan's steps, their :class:`StepEffects`-like records (``reads``, ``absent``, ``adds``, ``dels``,
from ``interpreter.step_effects``) and the robot's resource model (``durations/resources.json``).

The graph is built in one pass over the plan with a *last writer* and a *readers* map per atom
(deordering in the style of unified-planning's partial-order plans):

- causal link: step j reads (or requires absent) an atom whose last writer (adder or deleter) is i → i < j;
- threat: step j adds or deletes an atom that i read (or required absent) since its last write → i < j;
- write–write: j writes an atom whose last writer is i → i < j;
- resource: j uses a resource (base, torso, left arm, right arm, tray) whose last user is i → i < j;
  a base motion holds every resource, so it is ordered against every other action.

Edges always point forward in plan order, so the graph is a DAG; it is transitively reduced.

Two schedules come out of it:

- :func:`nested_structure` — the thesis's nested sequential/parallel lists.  Scanning the plan, a run of
  consecutive, pairwise independent steps becomes a parallel block; where a block begins, the rest of the
  plan from that block on is a nested sequential list (Listing B.56:
  ``( BLIND PICK ( [CARRY TORSO] FAST ( [SIDE TORSO_UP] PLACE TUCK ) ) )``).
- :func:`earliest_schedule` — every action starts as soon as all its predecessors have finished (the
  critical path).  Never longer than the nested structure; :func:`compare` says where they differ.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Iterable, Mapping, Protocol, Sequence

from plev_cli import paths
from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.schedule import Node, Par, Seq, fold, leaves

# --------------------------------------------------------------------------- input protocol


class Effects(Protocol):
    """What the parallelizer needs of one step (``interpreter.StepEffects`` has it)."""

    reads: Iterable[tuple]
    absent: Iterable[tuple]
    adds: Iterable[tuple]
    dels: Iterable[tuple]


# --------------------------------------------------------------------------- resource model


@dataclass(frozen=True, slots=True)
class OperatorResources:
    """Resources one operator holds: ``uses`` always, plus ``by_arg[value]`` of its argument ``arg``."""

    uses: frozenset[str]
    arg: int | None = None  # 1-based argument position whose value selects extra resources
    by_arg: Mapping[str, frozenset[str]] = field(default_factory=dict)
    loc: Loc | None = None


@dataclass(frozen=True, slots=True)
class ResourceModel:
    """The robot's resources and which operator holds which (data, not code)."""

    resources: tuple[str, ...]
    operators: Mapping[str, OperatorResources]
    default: frozenset[str]  # what an operator the model does not list holds
    bookkeeping: frozenset[str] = frozenset()  # predicates that are no dependency (upper case)
    internal_holds: frozenset[str] = frozenset()  # what an internal operator (!!op) holds
    source: str = "resources.json"

    def holds(self, step: tuple) -> frozenset[str]:
        """The resources a plan step (``("!OP", arg, ...)``) holds while it runs."""
        op = str(step[0]).upper()
        entry = self.operators.get(op)
        if entry is None:
            return self.internal_holds if op.startswith("!!") else self.default
        if entry.arg is None:
            return entry.uses
        args = step[1:]
        if entry.arg > len(args):
            raise DataError(f"{op} selects resources by argument {entry.arg}, but the step {_show(step)} "
                            f"has {len(args)} argument(s)", entry.loc)
        value = str(args[entry.arg - 1]).upper()
        if value not in entry.by_arg:
            raise DataError(f"{op}: no resources listed for argument {entry.arg} = {value} "
                            f"(by_arg knows {', '.join(sorted(entry.by_arg)) or 'nothing'})", entry.loc)
        return entry.uses | entry.by_arg[value]


def _show(step: tuple) -> str:
    return "(" + " ".join(str(s) for s in step) + ")"


def load_resources(path=None) -> ResourceModel:
    """Read and validate a resource model; every problem is a DataError at its file:line:col."""
    path = Path(path) if path is not None else paths.DEFAULT_RESOURCES
    name = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DataError("no such resource model file", Loc(name)) from None
    except (OSError, UnicodeDecodeError) as e:
        raise DataError(f"cannot read the resource model: {e}", Loc(name)) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise DataError(f"not valid JSON: {e.msg}", Loc(name, e.lineno, e.colno)) from None
    return parse_resources(data, _Locator(name, text))


@dataclass(frozen=True, slots=True)
class _Locator:
    """Finds where a key appears in the JSON text, so errors can point at it."""

    name: str
    text: str

    def at(self, *keys: str) -> Loc:
        pos = 0
        for key in keys:
            found = self.text.find(json.dumps(key), pos)
            if found < 0:
                break
            pos = found
        line = self.text.count("\n", 0, pos) + 1
        col = pos - (self.text.rfind("\n", 0, pos) + 1) + 1
        return Loc(self.name, line, col)


_TOP_KEYS = {"resources", "operators", "default", "bookkeeping", "internal", "comment"}
_OP_KEYS = {"uses", "arg", "by_arg", "comment"}


def parse_resources(data, where: _Locator) -> ResourceModel:
    if not isinstance(data, dict):
        raise DataError("the resource model must be a JSON object", where.at())
    for key in data:
        if key not in _TOP_KEYS:
            raise DataError(f"unknown key {key!r}; expected one of {', '.join(sorted(_TOP_KEYS))}", where.at(key))
    for key in ("resources", "operators", "default"):
        if key not in data:
            raise DataError(f"missing key {key!r}", where.at())
    resources = data["resources"]
    if (not isinstance(resources, list) or not resources
            or not all(isinstance(r, str) and r for r in resources) or len(set(resources)) != len(resources)):
        raise DataError("'resources' must be a non-empty list of distinct names", where.at("resources"))
    names = tuple(resources)
    default = _resource_set(data["default"], names, where, ("default",))
    internal = _resource_set(data.get("internal", []), names, where, ("internal",))
    bookkeeping = data.get("bookkeeping", [])
    if not isinstance(bookkeeping, list) or not all(isinstance(p, str) and p for p in bookkeeping):
        raise DataError("'bookkeeping' must be a list of predicate names", where.at("bookkeeping"))
    ops = data["operators"]
    if not isinstance(ops, dict):
        raise DataError("'operators' must be an object: operator name → its resources", where.at("operators"))
    operators = {}
    for op, spec in ops.items():
        if not op.startswith("!"):
            raise DataError(f"operator {op!r} must start with '!'", where.at("operators", op))
        operators[op.upper()] = _operator(op, spec, names, where)
    return ResourceModel(names, MappingProxyType(operators), default,
                         frozenset(p.upper() for p in bookkeeping), internal, where.name)


def _operator(op: str, spec, names, where: _Locator) -> OperatorResources:
    loc = where.at("operators", op)
    if not isinstance(spec, dict):
        raise DataError(f"{op}: expected an object with 'uses' (and optionally 'arg', 'by_arg')", loc)
    for key in spec:
        if key not in _OP_KEYS:
            raise DataError(f"{op}: unknown key {key!r}; expected one of {', '.join(sorted(_OP_KEYS))}",
                            where.at("operators", op, key))
    uses = _resource_set(spec.get("uses", []), names, where, ("operators", op, "uses"))
    arg = spec.get("arg")
    by_arg_spec = spec.get("by_arg")
    if (arg is None) != (by_arg_spec is None):
        raise DataError(f"{op}: 'arg' and 'by_arg' go together", loc)
    if arg is None:
        if not uses:
            raise DataError(f"{op}: holds no resource; list at least one in 'uses'", loc)
        return OperatorResources(uses, loc=loc)
    if not isinstance(arg, int) or isinstance(arg, bool) or arg < 1:
        raise DataError(f"{op}: 'arg' must be a 1-based argument position", where.at("operators", op, "arg"))
    if not isinstance(by_arg_spec, dict) or not by_arg_spec:
        raise DataError(f"{op}: 'by_arg' must map argument values to resources",
                        where.at("operators", op, "by_arg"))
    by_arg = {value.upper(): _resource_set(rs, names, where, ("operators", op, "by_arg", value))
              for value, rs in by_arg_spec.items()}
    return OperatorResources(uses, arg, MappingProxyType(by_arg), loc)


def _resource_set(value, names: tuple[str, ...], where: _Locator, keys: tuple[str, ...]) -> frozenset[str]:
    if value == "all":
        return frozenset(names)
    if not isinstance(value, list) or not all(isinstance(r, str) for r in value):
        raise DataError(f"'{keys[-1]}' must be \"all\" or a list of resource names", where.at(*keys))
    for r in value:
        if r not in names:
            raise DataError(f"unknown resource {r!r}; the model declares {', '.join(names)}", where.at(*keys))
    return frozenset(value)


# --------------------------------------------------------------------------- dependency graph


@dataclass(frozen=True, slots=True)
class DependencyGraph:
    """Ordering constraints between a plan's steps (0-based indices), transitively reduced.

    ``reasons[(i, j)]`` says why i must precede j, e.g. ``("causal (HASTORSOPOSTURE TRIXI1 ...)",)``;
    it is kept for every edge found, also for those the reduction removed.
    """

    n: int
    edges: frozenset[tuple[int, int]]
    reasons: Mapping[tuple[int, int], tuple[str, ...]]

    def preds(self, j: int) -> list[int]:
        return sorted(i for i, k in self.edges if k == j)

    def succs(self, i: int) -> list[int]:
        return sorted(k for h, k in self.edges if h == i)

    def reach(self) -> list[int]:
        """``reach()[i]``: bit set of the steps that must wait for step i."""
        return _reach(self.n, self.edges)

    def depends(self, i: int, j: int, reach: list[int] | None = None) -> bool:
        """True when one of the two steps must wait for the other (a path between them)."""
        lo, hi = min(i, j), max(i, j)
        return bool((reach if reach is not None else self.reach())[lo] >> hi & 1)


@dataclass(slots=True)
class _Builder:
    """The one-pass state: per atom its last writer and its readers since; per resource its last user."""

    bookkeeping: frozenset[str]
    reasons: dict = field(default_factory=dict)
    last_writer: dict = field(default_factory=dict)
    writers_by_pred: dict = field(default_factory=dict)   # predicate → {atom: last writer}
    readers: dict = field(default_factory=dict)
    pattern_readers: dict = field(default_factory=dict)   # predicate → [(pattern, reader)]
    last_user: dict = field(default_factory=dict)

    def edge(self, i: int, j: int, why: str) -> None:
        if i != j:
            self.reasons.setdefault((i, j), []).append(why)

    def relevant(self, atom) -> bool:
        return not (atom and isinstance(atom[0], str) and atom[0].upper() in self.bookkeeping)

    def step(self, j: int, eff: Effects, holds: frozenset[str]) -> None:
        reads = [a for a in eff.reads if self.relevant(a)]
        absent = [a for a in eff.absent if self.relevant(a)]
        writes = [a for a in list(eff.adds) + list(eff.dels) if self.relevant(a)]
        for atom in reads + absent:
            self._read(j, atom)
        for atom in writes:
            self._write(j, atom)
        written = set(writes)
        for atom in reads + absent:
            if _has_var(atom):
                self.pattern_readers.setdefault(atom[0], []).append((atom, j))
            elif atom not in written:
                self.readers.setdefault(atom, []).append(j)
        for r in sorted(holds):
            if r in self.last_user:
                self.edge(self.last_user[r], j, f"resource {r}")
            self.last_user[r] = j

    def _read(self, j: int, atom) -> None:
        if _has_var(atom):
            if _is_var(atom[0]):
                candidates = self.last_writer
            else:
                candidates = self.writers_by_pred.get(atom[0], {})
            for written, i in candidates.items():
                if _matches(atom, written):
                    self.edge(i, j, f"causal (not {_atom(atom)})")
        elif atom in self.last_writer:
            self.edge(self.last_writer[atom], j, f"causal {_atom(atom)}")

    def _write(self, j: int, atom) -> None:
        if atom in self.last_writer:
            self.edge(self.last_writer[atom], j, f"write-write {_atom(atom)}")
        for r in self.readers.pop(atom, []):
            self.edge(r, j, f"threat {_atom(atom)}")
        for key in (atom[0], *(k for k in self.pattern_readers if _is_var(k))):
            for pattern, r in self.pattern_readers.get(key, ()):
                if _matches(pattern, atom):
                    self.edge(r, j, f"threat (not {_atom(pattern)})")
        self.last_writer[atom] = j
        self.writers_by_pred.setdefault(atom[0], {})[atom] = j


def _is_var(x) -> bool:
    return isinstance(x, str) and x.startswith("?")


def _has_var(atom) -> bool:
    return any(_has_var(x) if isinstance(x, tuple) else isinstance(x, str) and x.startswith("?") for x in atom)


def _matches(pattern, atom) -> bool:
    """Does a pattern with ``?X`` variables match a ground atom? (a repeated variable must agree)"""
    binding: dict[str, object] = {}

    def match(p, a) -> bool:
        if isinstance(p, str) and p.startswith("?"):
            return binding.setdefault(p, a) == a
        if isinstance(p, tuple):
            return isinstance(a, tuple) and len(p) == len(a) and all(match(x, y) for x, y in zip(p, a))
        return p == a

    return match(pattern, atom)


def _atom(atom) -> str:
    return "(" + " ".join(_atom(x) if isinstance(x, tuple) else str(x) for x in atom) + ")"


def build_graph(steps: Sequence[tuple], effects: Sequence[Effects], model: ResourceModel) -> DependencyGraph:
    """The dependency graph of a sequential plan (one pass), transitively reduced."""
    if len(steps) != len(effects):
        raise ValueError(f"{len(steps)} steps but {len(effects)} effect records")
    b = _Builder(model.bookkeeping)
    for j, (step, eff) in enumerate(zip(steps, effects)):
        b.step(j, eff, model.holds(step))
    reasons = {e: tuple(dict.fromkeys(w)) for e, w in b.reasons.items()}
    edges = frozenset(reasons)
    assert all(i < j for i, j in edges), "edges must point forward in plan order (a DAG)"
    return DependencyGraph(len(steps), transitive_reduction(len(steps), edges), MappingProxyType(reasons))


def _reach(n: int, edges: Iterable[tuple[int, int]]) -> list[int]:
    """reach[i]: bit set of the steps reachable from i by one or more edges (edges go forward)."""
    succ: list[list[int]] = [[] for _ in range(n)]
    for i, j in edges:
        if not 0 <= i < j < n:
            raise ValueError(f"edge {i}->{j} does not point forward within 0..{n - 1}: not a DAG in plan order")
        succ[i].append(j)
    reach = [0] * n
    for i in range(n - 1, -1, -1):
        for j in succ[i]:
            reach[i] |= (1 << j) | reach[j]
    return reach


def transitive_reduction(n: int, edges: Iterable[tuple[int, int]]) -> frozenset[tuple[int, int]]:
    """Drop every edge i→j implied by a longer path i→k→…→j."""
    edges = frozenset(edges)
    reach = _reach(n, edges)
    succ: dict[int, list[int]] = {}
    for i, j in edges:
        succ.setdefault(i, []).append(j)
    kept = set()
    for i, j in edges:
        if not any(k != j and reach[k] >> j & 1 for k in succ[i]):
            kept.add((i, j))
    return frozenset(kept)


def project(graph: DependencyGraph, keep: Sequence[int]) -> DependencyGraph:
    """The ordering the graph implies among the steps ``keep`` (renumbered 0..len(keep)-1).

    Used to drop internal operators (``!!op``) from a plan without losing orderings that ran through them.
    """
    reach = _reach(graph.n, graph.edges)
    index = {old: new for new, old in enumerate(keep)}
    edges = {(index[a], index[b]) for a in keep for b in keep if a < b and reach[a] >> b & 1}
    reasons = {(index[a], index[b]): w for (a, b), w in graph.reasons.items() if a in index and b in index}
    for e in edges:
        reasons.setdefault(e, ("through an internal operator",))
    return DependencyGraph(len(keep), transitive_reduction(len(keep), edges), MappingProxyType(reasons))


# --------------------------------------------------------------------------- schedule (i): nested lists


def nested_structure(graph: DependencyGraph) -> Node:
    """The thesis's nested sequential/parallel lists (see the module docstring)."""
    return Seq(tuple(_nest_from(graph, 0)))


def _nest_from(graph: DependencyGraph, start: int) -> list[Node]:
    out: list[Node] = []
    i = start
    while i < graph.n:
        block = _independent_run(graph, i)
        if len(block) == 1:
            out.append(i)
            i += 1
            continue
        rest = _nest_from(graph, i + len(block))
        out.append(Seq((Par(tuple(block)),) + tuple(rest)))
        break
    return out


def _independent_run(graph: DependencyGraph, i: int) -> list[int]:
    """The longest run i, i+1, … of steps no two of which are ordered by the graph.

    Since edges point forward, any path between two members of a run stays inside it, so checking
    the run's own edges is enough.
    """
    block = [i]
    for k in range(i + 1, graph.n):
        if any((m, k) in graph.edges for m in block):
            break
        block.append(k)
    return block


# --------------------------------------------------------------------------- schedule (ii): earliest start


@dataclass(frozen=True, slots=True)
class EarliestSchedule:
    starts: tuple[float, ...]
    finishes: tuple[float, ...]
    makespan: float
    critical_path: tuple[int, ...]


def earliest_schedule(graph: DependencyGraph, durations: Sequence[float]) -> EarliestSchedule:
    """Every step starts when its last predecessor finishes; the makespan is the critical path's length."""
    starts: list[float] = []
    finishes: list[float] = []
    pred = [graph.preds(j) for j in range(graph.n)]
    for j in range(graph.n):
        s = max((finishes[i] for i in pred[j]), default=0.0)
        starts.append(s)
        finishes.append(s + durations[j])
    makespan = max(finishes, default=0.0)
    return EarliestSchedule(tuple(starts), tuple(finishes), makespan, _critical(pred, starts, finishes, makespan))


def _critical(pred, starts, finishes, makespan) -> tuple[int, ...]:
    if not finishes:
        return ()
    eps = 1e-9 * max(1.0, makespan)
    j = min(k for k, f in enumerate(finishes) if abs(f - makespan) <= eps)
    path = [j]
    while True:
        tight = [i for i in pred[j] if abs(finishes[i] - starts[j]) <= eps]
        if not tight:
            break
        j = tight[0]
        path.append(j)
    return tuple(reversed(path))


# --------------------------------------------------------------------------- durations and deviations


def sequential_duration(durations: Sequence[float]) -> float:
    """Eq. 5.1: a sequential plan takes the sum of its steps."""
    return math.fsum(durations)


def structure_duration(node: Node, durations: Sequence[float]) -> float:
    """Eq. 5.2–5.3: a sequential list adds up, a parallel list takes its longest member."""
    return fold(node, lambda i: durations[i], seq=math.fsum, par=max)


def deviation_algorithm3(node: Node, stds: Sequence[float]) -> float:
    """Algorithm 3 as printed: standard deviations add along a sequence; a parallel block takes the
    largest member deviation (independently of which member has the longest mean)."""
    return fold(node, lambda i: stds[i], seq=math.fsum, par=max)


def deviation_sound(node: Node, durations: Sequence[float], stds: Sequence[float]) -> float:
    """Independent durations: variances add along a sequence; a parallel block takes the variance
    of the member with the longest mean (the first such member on a tie)."""

    def walk(n: Node) -> tuple[float, float]:
        if isinstance(n, int):
            return durations[n], stds[n] ** 2
        parts = [walk(c) for c in n.children]
        if not parts:
            return 0.0, 0.0
        if isinstance(n, Seq):
            return math.fsum(m for m, _ in parts), math.fsum(v for _, v in parts)
        return max(parts, key=lambda mv: mv[0])

    return math.sqrt(walk(node)[1])


def path_deviation(path: Sequence[int], stds: Sequence[float]) -> float:
    """Sound deviation of the earliest-start makespan along its critical path."""
    return math.sqrt(math.fsum(stds[i] ** 2 for i in path))


@dataclass(frozen=True, slots=True)
class Comparison:
    """Where the nested structure and the earliest-start schedule disagree."""

    nested: float
    earliest: float
    # steps that start later in the nested structure than they could: (step, nested start, earliest start)
    delayed: tuple[tuple[int, float, float], ...]

    @property
    def differ(self) -> bool:
        return self.nested - self.earliest > 1e-9 * max(1.0, self.nested)


def structure_starts(node: Node, durations: Sequence[float]) -> dict[int, float]:
    """Start time of every step when the nested structure is executed as written."""
    starts: dict[int, float] = {}

    def walk(n: Node, t: float) -> float:
        if isinstance(n, int):
            starts[n] = t
            return t + durations[n]
        if isinstance(n, Seq):
            for c in n.children:
                t = walk(c, t)
            return t
        return max((walk(c, t) for c in n.children), default=t)

    walk(node, 0.0)
    return starts


def compare(node: Node, earliest: EarliestSchedule, durations: Sequence[float]) -> Comparison:
    nested_starts = structure_starts(node, durations)
    eps = 1e-9
    delayed = tuple((i, nested_starts[i], earliest.starts[i]) for i in sorted(nested_starts)
                    if nested_starts[i] - earliest.starts[i] > eps * max(1.0, nested_starts[i]))
    return Comparison(structure_duration(node, durations), earliest.makespan, delayed)


def check_structure(node: Node, graph: DependencyGraph) -> None:
    """Assert the structure holds every step once and never runs two dependent steps in parallel."""
    got = sorted(leaves(node))
    assert got == list(range(graph.n)), f"structure covers {got}, expected 0..{graph.n - 1}"
    reach = graph.reach()

    def walk(n: Node) -> None:
        if isinstance(n, Par):
            groups = [leaves(c) for c in n.children]
            for a in range(len(groups)):
                for b in range(a + 1, len(groups)):
                    for i in groups[a]:
                        for j in groups[b]:
                            assert not graph.depends(i, j, reach), f"steps {i} and {j} are dependent but parallel"
        if not isinstance(n, int):
            for c in n.children:
                walk(c)

    walk(node)
