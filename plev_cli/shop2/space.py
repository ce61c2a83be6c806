"""A problem's search graph: the planner's search tree with equivalent search nodes merged — the one
exploration that both enumerates the plans and feeds the optimiser.

Two search nodes are *equivalent* when they have the same identity (``reuse.node_key``: the same
state, the same remaining task network and top tasks, the same protections): the planner then
expands them identically, so their subtrees hold the same plans in the same order.  "The same
state" is the same facts, in the state's order, of every predicate an operator can change (the
order decides which answer a precondition finds first; the other predicates never change).  The
graph keeps one node per class.  A node's edges are the planner's children in its order: a method
reduction (no step) or an operator application (the step, with the StepEffects the parallelizer
needs).  Every plan of the exhaustive search is a root-to-leaf path, met in the same order by a
depth-first walk of the edges:

- ``plans()``: the plans themselves, with their StepEffects, in the planner's order (what
  ``find_plans`` returns, read off the graph: nothing is searched again);
- ``decompositions()``: how many root-to-leaf paths (what the exhaustive search returns);
- ``paths_spelling(steps)``: the decompositions of one plan;
- ``number(path)``: a plan's position in the planner's order of *distinct* plans, from 1 — one plus the
  number of distinct step sequences on the leaves before it.  Those leaves hang off the path's left
  siblings; the sequences are counted by reading the plan step by step over sets of graph nodes (a subset
  construction, memoised per set: the sets of nodes one step sequence reaches), so plans are never listed.

``explore`` finds the nodes depth-first by driving the planner's own expansion (``search.Search``, read
here only); its state is trail-based, so a node is expanded exactly when the planner's state is that
node's.
"""

from __future__ import annotations

import heapq
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import NamedTuple, Union

from plev_cli import clock
from plev_cli.shop2.compiler import INOP, Program
from plev_cli.shop2.model import Problem
from plev_cli.shop2.operators import StepEffects, mutable_predicates
from plev_cli.shop2.plans import Step
from plev_cli.shop2.reuse import LoopCheck, LoopKey, NodeKey, changing, node_key
from plev_cli.shop2.search import Node, Search, SearchOptions, SearchStats

NODE_LIMIT = 100_000  # graph nodes before exploring gives up (SpaceError; the caller enumerates instead)
SET_LIMIT = 200_000  # node sets the distinct-plan count may memoise before it gives up (number None)

# A member of a node set (see ``SpaceGraph._closure``): a node, or (node, how many of its edges).
Member = Union[int, tuple[int, int]]
Path = list[tuple[int, Union[int, None]]]  # (node, index of the edge taken), ending with (leaf, None)


class SpaceError(Exception):
    """The merged space cannot be built for this problem (too large, a cycle, an internal operator)."""


class Edge(NamedTuple):
    """One child of a graph node: ``step`` None for a method reduction (or SHOP's !!INOP)."""

    step: Step | None
    effects: StepEffects | None
    child: int


class GraphPlan(NamedTuple):
    """One root-to-leaf path's plan: its steps and each step's StepEffects."""

    steps: tuple[Step, ...]
    effects: tuple[StepEffects, ...]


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
    _distinct: dict[frozenset[Member], int] = field(default_factory=dict)
    _closures: dict[frozenset[Member], tuple[bool, dict[Step, frozenset[Member]]]] = field(default_factory=dict)

    @property
    def size(self) -> int:
        return len(self.leaf)

    def plans(self) -> Iterator[GraphPlan]:
        """Every root-to-leaf path's plan, in the planner's order (the exhaustive search's plans)."""
        steps: list[Step] = []
        effects: list[StepEffects] = []
        stack = [(0, 0)]  # node, next edge; steps/effects hold the steps on the way to the top node
        marks = [0]
        if self.leaf[0]:
            yield GraphPlan((), ())
        while stack:
            node, nxt = stack[-1]
            edges = self.edges[node]
            if nxt == len(edges):
                stack.pop()
                marks.pop()
                continue
            stack[-1] = (node, nxt + 1)
            e = edges[nxt]
            del steps[marks[-1]:]
            del effects[len(steps):]
            if e.step is not None and e.effects is not None:
                steps.append(e.step)
                effects.append(e.effects)
            if self.leaf[e.child]:
                yield GraphPlan(tuple(steps), tuple(effects))
            stack.append((e.child, 0))
            marks.append(len(steps))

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

    def paths_spelling(self, steps: tuple[Step, ...]) -> int:
        """How many root-to-leaf paths have exactly these steps (a plan's decompositions)."""
        rank = self.rank()
        current = {0: 1}
        for position in range(len(steps) + 1):
            counts, heap, done = dict(current), [-rank[c] for c in current], 0
            following: dict[int, int] = {}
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

    def _closure(self, members: frozenset[Member]) -> tuple[bool, dict[Step, frozenset[Member]]]:
        """Members are nodes (all their edges) or (node, cut) pairs (the node's first ``cut`` edges, the node
        itself not a plan).  Closed under reductions: whether a plan ends here, and per next step the set
        of nodes it leads to."""
        cached = self._closures.get(members)
        if cached is not None:
            return cached
        accept = False
        groups: dict[Step, set[Member]] = {}
        seen: set[int] = set()
        todo = list(members)
        while todo:
            m = todo.pop()
            cut: int | None
            if isinstance(m, int):
                node, cut = m, None
            else:
                node, cut = m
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

    def distinct(self, members: frozenset[Member]) -> int:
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

    def number(self, path: Path) -> int:
        """The position, in the order of distinct plans from 1, of the plan on ``path`` — a list of (node,
        index of the edge taken), ending with (leaf, None) — which must be the first path with its steps."""
        before, k = 0, 0
        following: frozenset[Member] = frozenset()
        while True:
            members: set[Member] = set(following)
            while True:  # the path's nodes at this prefix: their edges before the path's are left of it
                node, taken = path[k]
                members.add((node, 0 if taken is None else taken))
                if taken is None or self.edges[node][taken].step is not None:
                    break
                k += 1
            accept, groups = self._closure(frozenset(members))
            step = None if taken is None else self.edges[node][taken].step
            before += int(accept) + sum(self.distinct(kids) for s, kids in groups.items() if s != step)
            if step is None:  # the path's leaf (every other stop of the inner loop is at a step)
                return before + 1
            following = groups.get(step, frozenset())
            k += 1

    def first_path(self, steps: tuple[Step, ...]) -> Path | None:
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


def explore(program: Program, problem: Problem, node_limit: int = NODE_LIMIT) -> SpaceGraph:
    """The merged search space, depth-first in the planner's order (SpaceError when it cannot be built).

    The planner's own search (``search.Search``: its ``root``, ``expand`` and trail-based ``state``)
    is driven here, once; a child whose identity (``reuse.node_key``) is a finished node's is merged
    into it, and a child the planner's loop check would cut ends the exploration (the planner's
    search cuts it and goes on; ``find_plans`` treats such a domain)."""
    internal = sorted(n for n in program.operators if n.startswith("!!") and n != INOP)
    if internal:
        raise SpaceError(f"internal operators ({', '.join(internal)}) are not costed by the optimiser")
    planner = Search(program, problem, SearchOptions(effects=True), SearchStats())
    fluents = mutable_predicates(program)
    preds, state, path = changing(fluents), planner.state, LoopCheck(planner.state)
    graph, finished = SpaceGraph(fluents=fluents), []
    ids: dict[NodeKey, int] = {}

    def add(node: Node, key: NodeKey) -> Frame:
        entered = path.enter(node)
        if entered is None:  # the planner's loop check cuts it: find_plans treats the domain
            raise SpaceError("a search node repeats an ancestor (the planner's loop check cuts it)")
        ids[key] = len(graph.leaf)
        graph.edges.append([])
        graph.leaf.append(not node.top)
        finished.append(False)
        if len(graph.leaf) > node_limit:
            raise SpaceError(f"more than {node_limit} distinct search nodes")
        return len(graph.leaf) - 1, node, planner.expand(node), len(state.trail), entered

    stack = [add(planner.root, node_key(state, preds, planner.root))]
    try:
        while stack:
            nid, node, children, mark, entered = stack[-1]
            state.undo(mark)
            child = next(children, None)
            if child is None:
                stack.pop()
                path.leave(entered)
                graph.post.append(nid)
                finished[nid] = True
                continue
            graph.expanded += 1
            clock.check()   # the command's --time-limit, at every expansion (a node key walks the state)
            step, effects = _step(node, child)
            key = node_key(state, preds, child)
            cid = ids.get(key)
            if cid is None:
                frame = add(child, key)
                cid = frame[0]
                stack.append(frame)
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


Frame = tuple[int, Node, Iterator[Node], int, LoopKey]  # graph node, search node, its children, trail mark, path key


def _step(parent: Node, child: Node) -> tuple[Step | None, StepEffects | None]:
    """The step (and its effects) an operator child added; (None, None) for a method reduction."""
    plan = child.plan
    if plan is parent.plan or plan is None:
        return None, None
    return (None, None) if plan.step[0] == INOP else (plan.step, _effects(plan.effects))


def _effects(effects: object) -> StepEffects:
    if not isinstance(effects, StepEffects):
        raise TypeError("the planner recorded no StepEffects for a step")
    return effects
