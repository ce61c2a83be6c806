"""A problem's merged search space: the planner's search tree with equivalent search nodes merged.

Two search nodes are *equivalent* when they have the same state, the same remaining task network (the
network and its top tasks) and the same protections: the planner then expands them identically, so their
subtrees hold the same plans in the same order.  "The same state" is the same facts, in the state's order,
of every predicate an operator can change (the order decides which answer a precondition finds first;
the other predicates never change).  The graph keeps one node per class.  A node's edges are the
planner's children in its order: a method reduction (no step) or an operator application (the step, with
the StepEffects the parallelizer needs).  Every plan of the exhaustive search is a root-to-leaf path, met
in the same order by a depth-first walk of the edges, so counts and optima are computed on the graph
without enumerating the plans:

- ``decompositions()``: root-to-leaf paths (what the exhaustive search returns);
- ``paths_spelling(steps)``: the decompositions of one plan;
- ``number(path)``: a plan's position in the planner's order of *distinct* plans, from 1 — one plus the
  number of distinct step sequences on the leaves before it.  Those leaves hang off the path's left
  siblings; the sequences are counted by reading the plan step by step over sets of graph nodes (a subset
  construction, memoised per set: the sets of nodes one step sequence reaches), so plans are never listed.

Nodes are found depth-first by driving the planner's own expansion (``search.Search``); its state is
trail-based, so a node is expanded exactly when the planner's state is that node's.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field
from typing import NamedTuple

from plev_cli.shop2.compiler import INOP, Program
from plev_cli.shop2.model import Problem
from plev_cli.shop2.search import Node, Search, SearchOptions, SearchStats, StepEffects
from plev_cli.shop2.terms import Compound

NODE_LIMIT = 100_000  # graph nodes before exploring gives up (SpaceError; the caller enumerates instead)
SET_LIMIT = 200_000  # node sets the distinct-plan count may memoise before it gives up (number None)


class SpaceError(Exception):
    """The merged space cannot be built for this problem (too large, a cycle, an internal operator)."""


class Edge(NamedTuple):
    """One child of a graph node: ``step`` None for a method reduction (or SHOP's !!INOP)."""

    step: tuple | None
    effects: StepEffects | None
    child: int


@dataclass(slots=True)
class SpaceGraph:
    """Graph nodes 0..n-1 (0 the root); ``post`` lists them children first (a topological order)."""

    edges: list[list[Edge]] = field(default_factory=list)
    leaf: list[bool] = field(default_factory=list)
    post: list[int] = field(default_factory=list)
    expanded: int = 0  # planner children generated (search nodes expanded)
    merged: int = 0  # children that were equivalent to a node already in the graph
    fluents: frozenset[str] | None = None  # the predicates operators change (None: any may change)
    _rank: list[int] = field(default_factory=list)
    _distinct: dict = field(default_factory=dict)
    _closures: dict = field(default_factory=dict)

    @property
    def size(self) -> int:
        return len(self.leaf)

    def decompositions(self) -> int:
        """Root-to-leaf paths: the plans the exhaustive search returns."""
        paths = [0] * self.size
        for c in self.post:
            paths[c] = int(self.leaf[c]) + sum(paths[e.child] for e in self.edges[c])
        return paths[0]

    def rank(self) -> list[int]:
        """Each node's position in ``post`` (children have smaller ranks)."""
        if not self._rank:
            self._rank = [0] * self.size
            for r, c in enumerate(self.post):
                self._rank[c] = r
        return self._rank

    def paths_spelling(self, steps: tuple[tuple, ...]) -> int:
        """How many root-to-leaf paths have exactly these steps (a plan's decompositions)."""
        rank = self.rank()
        current = {0: 1}
        for position in range(len(steps) + 1):
            counts, heap, following, done = dict(current), [-rank[c] for c in current], {}, 0
            heapq.heapify(heap)
            while heap:  # reductions, parents before children: every count is complete when it is read
                c = self.post[-heapq.heappop(heap)]
                n = counts[c]
                done += n if self.leaf[c] and position == len(steps) else 0
                for e in self.edges[c]:
                    if e.step is None:
                        if e.child not in counts:
                            counts[e.child] = 0
                            heapq.heappush(heap, -rank[e.child])
                        counts[e.child] += n
                    elif position < len(steps) and e.step == steps[position]:
                        following[e.child] = following.get(e.child, 0) + n
            if position == len(steps):
                return done
            current = following
        return 0

    def _closure(self, members: frozenset) -> tuple[bool, dict[tuple, frozenset]]:
        """Members are nodes (all their edges) or (node, cut) pairs (the node's first ``cut`` edges, the node
        itself not a plan).  Closed under reductions: whether a plan ends here, and per next step the set
        of nodes it leads to."""
        cached = self._closures.get(members)
        if cached is not None:
            return cached
        accept, groups, seen = False, {}, set()
        todo = list(members)
        while todo:
            m = todo.pop()
            node, cut = (m, None) if isinstance(m, int) else m
            if cut is None:
                if node in seen:
                    continue
                seen.add(node)
                accept = accept or self.leaf[node]
            for e in self.edges[node][:cut]:
                if e.step is None:
                    todo.append(e.child)
                else:
                    groups.setdefault(e.step, set()).add(e.child)
        result = accept, {step: frozenset(kids) for step, kids in groups.items()}
        if len(self._closures) < SET_LIMIT:
            self._closures[members] = result
        return result

    def distinct(self, members: frozenset) -> int:
        """How many distinct step sequences the plans below these nodes have (iterative, memoised)."""
        memo, stack = self._distinct, [members]
        while stack:
            top = stack[-1]
            if top in memo:
                stack.pop()
                continue
            accept, groups = self._closure(top)
            missing = [kids for kids in groups.values() if kids not in memo]
            if missing:
                stack.extend(missing)
                continue
            if len(memo) >= SET_LIMIT:
                raise SpaceError(f"more than {SET_LIMIT} sets of equivalent nodes to count distinct plans over")
            memo[top] = int(accept) + sum(memo[kids] for kids in groups.values())
            stack.pop()
        return memo[members]

    def number(self, path: list[tuple[int, int | None]]) -> int:
        """The position, in the order of distinct plans from 1, of the plan on ``path`` — a list of (node,
        index of the edge taken), ending with (leaf, None) — which must be the first path with its steps."""
        before, following, k = 0, frozenset(), 0
        while True:
            members = set(following)
            while True:  # the path's nodes at this prefix: their edges before the path's are left of it
                node, taken = path[k]
                members.add((node, 0 if taken is None else taken))
                if taken is None or self.edges[node][taken].step is not None:
                    break
                k += 1
            accept, groups = self._closure(frozenset(members))
            step = None if taken is None else self.edges[node][taken].step
            before += int(accept) + sum(self.distinct(kids) for s, kids in groups.items() if s != step)
            if taken is None:
                return before + 1
            following = groups.get(step, frozenset())
            k += 1


    def first_path(self, steps: tuple[tuple, ...]) -> list[tuple[int, int | None]] | None:
        """The first root-to-leaf path, in the planner's order, with exactly these steps (None: no plan has
        them) — what ``number`` takes; depth-first over (node, steps read), failures remembered."""
        failed: set[tuple[int, int]] = set()
        frames = [[0, 0, 0]]  # node, steps read, next edge to try
        while frames:
            frame = frames[-1]
            node, read, nxt = frame
            if self.leaf[node] and read == len(steps):
                return [(f[0], f[2] - 1) for f in frames[:-1]] + [(node, None)]
            edges = self.edges[node]
            while nxt < len(edges):
                e = edges[nxt]
                nxt += 1
                ahead = read if e.step is None else read + 1
                if (e.step is None or read < len(steps) and e.step == steps[read]) and (e.child, ahead) not in failed:
                    break
            else:
                failed.add((node, read))
                frames.pop()
                continue
            frame[2] = nxt
            frames.append([e.child, ahead, 0])
        return None


# --------------------------------------------------------------------------- building the graph


def fluent_predicates(program: Program) -> frozenset[str] | None:
    """The predicates some operator adds or deletes (None: an effect list whose atoms are not known
    until it runs, so every predicate counts)."""
    found: set[str] = set()
    for op in program.operators.values():
        for part in (op.adds, op.dels):
            if part.var is not None:
                return None
            for item in part.items:
                atoms = item[3] if item[0] == "FORALL" else (item[1],) if item[0] == "ATOM" else ()
                for atom in atoms:
                    pred = _predicate(atom)
                    if pred is None:
                        return None
                    found.add(pred)
    return frozenset(found)


def _predicate(template) -> str | None:
    items = template.items if isinstance(template, Compound) else template
    return items[0] if isinstance(items, tuple) and items and isinstance(items[0], str) else None


def explore(program: Program, problem: Problem, node_limit: int = NODE_LIMIT) -> SpaceGraph:
    """The merged search space, depth-first in the planner's order (SpaceError when it cannot be built)."""
    internal = sorted(n for n in program.operators if n.startswith("!!") and n != INOP)
    if internal:
        raise SpaceError(f"internal operators ({', '.join(internal)}) are not costed by the optimiser")
    planner = _planner(program, problem)
    fluents = fluent_predicates(program)
    graph, ids, finished = SpaceGraph(fluents=fluents), {}, []

    def add(node: Node) -> int:
        ids[_key(planner, node, fluents)] = len(graph.leaf)
        graph.edges.append([])
        graph.leaf.append(not node.top)
        finished.append(False)
        if len(graph.leaf) > node_limit:
            raise SpaceError(f"more than {node_limit} distinct search nodes")
        return len(graph.leaf) - 1

    state = planner.state
    stack = [(add(planner.root), planner.root, planner.expand(planner.root), len(state.trail))]
    try:
        while stack:
            nid, node, children, mark = stack[-1]
            state.undo(mark)
            child = next(children, None)
            if child is None:
                stack.pop()
                graph.post.append(nid)
                finished[nid] = True
                continue
            graph.expanded += 1
            step, effects = _step(node, child)
            cid = ids.get(_key(planner, child, fluents))
            if cid is None:
                cid = add(child)
                stack.append((cid, child, planner.expand(child), len(state.trail)))
            elif not finished[cid]:
                raise SpaceError("a task network reduces to itself (the search would not end)")
            else:
                graph.merged += 1
            graph.edges[nid].append(Edge(step, effects, cid))
    except RecursionError:  # a proof too deep for Python's stack: find_plans reports it properly
        raise SpaceError("a proof recursed too deep") from None
    finally:
        state.undo(0)
    return graph


# --------------------------------------------------------------------------- the planner's search, read here only


def _planner(program: Program, problem: Problem) -> Search:
    """The planner's search, recording each step's StepEffects (its ``root``, ``expand`` and ``state`` drive
    ``explore``)."""
    return Search(program, problem, SearchOptions(effects=True), SearchStats())


def _step(parent: Node, child: Node) -> tuple[tuple | None, StepEffects | None]:
    """The step (and its effects) an operator child added; (None, None) for a method reduction."""
    if child.plan is parent.plan:
        return None, None
    step, _cost, _previous, effects = child.plan
    return (None, None) if step[0] == INOP else (step, effects)


def _key(planner: Search, node: Node, fluents: frozenset[str] | None) -> tuple:
    """What decides a node's subtree: the changeable facts in state order, the network, its top, protections.
    (The planner's search nodes, ``search.Node``, are read here and in ``_step`` only.)"""
    by_pred = planner.state.by_pred
    preds = sorted(fluents) if fluents is not None else sorted(p for p, facts in by_pred.items() if facts)
    facts = tuple(tuple(by_pred.get(p, ())) for p in preds)
    return facts, network_key(node.network), tuple(node.top), node.protections


def network_key(network) -> object:
    """A task network as a value: tuples (tasks, and networks written as tuples) are values already; a
    network of linked list objects (``first``/``rest``, ``children``) becomes nested tuples."""
    if network is None or isinstance(network, tuple):
        return network
    children = getattr(network, "children", None)
    if children is not None:
        return ("unordered",) + tuple(network_key(c) for c in children)
    out = ["ordered"]
    while network is not None:  # an ordered chain: its first member, then the rest of the chain
        out.append(network_key(network.first))
        network = network.rest
    return tuple(out)
