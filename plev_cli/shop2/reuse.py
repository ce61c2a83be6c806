"""Equal search nodes: the loop check on the search path, and finished subtrees kept and
replayed, which make the depth-first search one over a DAG.

Two search nodes with the same state — the same facts, each predicate's in the same order —
the same task network, the same top tasks and the same protections have the same futures:
the prover answers the same (its answers depend on nothing else; the Lisp of a domain file
is pure), so the subtree below them yields the same plan suffixes in the same order.  The
search keeps each finished subtree as an ``Entry`` — its children in order, each with the
step that leads to it — and when an equal node comes back, on any path, ``replay`` yields the
plans the search would find there again, without proving anything.  On the RACE domain the
alternatives of one leg meet again in a handful of states (``tour_tables``: 39,351 search
nodes, 219 of them different).

An entry is kept only when nothing was cut below it.  A loop cut below a node N means some
node below N equals an ancestor on that path; with no cut, no node below N equals N or any
node N's subtree leads to, so replaying N's entry below other ancestors cuts nothing either.
A depth cut depends on where the subtree starts, so an entry carries its depth
(``deepest``: how far below it the deepest node it expanded lies), and it is replayed only
where that stays within the depth limit.

Equal facts in another order: an entry is also kept by the state's content alone (its digest)
when its subtree never read the facts' order — no enumeration in it met two or more facts of a
predicate that can change (``State.order_reads``; a memo hit counts when the miss did, a ``not``
never does, a replayed entry when its own subtree did).  Every query below such a node then
answers alike whatever order its facts are in, so a node with the same facts in another order
expands alike and has the same subtree.  (The tidy-up bench: the same objects put away in
another order, the robot at the same cupboard, the facts in another order.)

Kept on probation: after ``PROBATION`` lookups, the search stops keeping subtrees unless one
lookup in ``WORTH`` found one (most planning problems never meet a state twice, and a key costs
the ids of the changing predicates' facts).  Where some lookups found one but fewer, the probation
doubles, up to ``PROBATION_MAX`` lookups (equal nodes often come back only once the first
subtrees have finished: the tidy-up bench's first finds one in 16 at 1,024 lookups).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Protocol, Union

from plev_cli.shop2.plans import Cost, Link, Step
from plev_cli.shop2.state import State
from plev_cli.shop2.tasks import Network, NetworkKey, Task

# A search node's identity: its state (each changeable predicate's facts in their order, by
# ``State.facts_id``), its network, its top tasks and its protections (see ``node_key``).
NodeKey = tuple[tuple[int, ...], NetworkKey, tuple[Task, ...], tuple[object, ...]]
# The same with the state's content (``State.digest``) for its facts in their order.
LooseKey = tuple[tuple[int, int], NetworkKey, tuple[Task, ...], tuple[object, ...]]
Keys = tuple[NodeKey, LooseKey]
# What the loop check compares: the state's content, the network, the protections.
LoopKey = tuple[tuple[int, int], NetworkKey, tuple[object, ...]]
# An edge of a finished subtree: the step (None for a reduction), its cost, its effects, and the
# child's entry (None at a plan's end).
SubtreeEdge = tuple[Union[Step, None], Cost, object, Union["Entry", None]]


class Node(Protocol):
    """What node identities read of a search node."""

    @property
    def network(self) -> Network: ...
    @property
    def top(self) -> list[Task]: ...
    @property
    def protections(self) -> tuple[object, ...]: ...


PROBATION = 128
PROBATION_MAX = 1 << 14
WORTH = 16
LIMIT = 100_000   # entries kept per search; the memo starts again empty when it is full


def changing(mutable: frozenset[str] | None) -> tuple[object, ...] | None:
    """The predicates whose facts a node identity reads, in a fixed order (None: every predicate,
    when the operators' effects are not known in advance)."""
    return None if mutable is None else tuple(sorted(mutable))


def node_key(state: State, preds: tuple[object, ...] | None, node: Node) -> NodeKey:
    """A search node's identity, with its facts in their order (see ``node_keys``)."""
    return node_keys(state, preds, node)[0]


def node_keys(state: State, preds: tuple[object, ...] | None, node: Node) -> Keys:
    """A search node's identity: what decides its subtree.  Two nodes with equal keys are expanded
    alike (the same children, in the same order), so their subtrees hold the same plans in the
    same order.  ``preds``: the predicates that can change (``changing``).  Beside it the loose
    key, with the facts' content for their order (for the subtrees that never read the order)."""
    if preds is None:
        preds = tuple(sorted(p for p, facts in state.by_pred.items() if facts and isinstance(p, str)))
    facts_id = state.facts_id
    network, top = NetworkKey(node.network), tuple(node.top)
    return ((tuple([facts_id(p) for p in preds]), network, top, node.protections),
            (state.digest(), network, top, node.protections))


class LoopCheck:
    """The nodes on the current search path, by (state content, task network, protections).

    A node equal to one of its ancestors has the same futures, so its subtree holds the
    ancestor's again, without end: SHOP3's depth-first search would never leave it.  Cutting it
    changes nothing where SHOP3 terminates, and ends domains that loop without changing the
    state (two methods that recurse into each other, a task that undoes itself)."""

    def __init__(self, state: State) -> None:
        self.state = state
        self.on_path: set[LoopKey] = set()

    def enter(self, node: Node) -> LoopKey | None:
        """Put a node on the path and return its key; None when an ancestor is the same node
        again (cut it)."""
        key = (self.state.digest(), NetworkKey(node.network), node.protections)
        if key in self.on_path:
            return None
        self.on_path.add(key)
        return key

    def leave(self, key: LoopKey) -> None:
        """Take a node off the path (its search is over)."""
        self.on_path.discard(key)


class Entry:
    """A finished subtree: ``edges`` (step or None, cost, effects, child Entry or None for a
    plan's end) in the search's order, and ``deepest``, its depth below its node."""

    __slots__ = ("edges", "deepest", "cuts", "reads", "ordered")

    def __init__(self, cuts: int, reads: int) -> None:
        self.edges: list[SubtreeEdge] = []
        self.deepest = 0
        self.cuts = cuts       # the search's cut count when the node was entered
        self.reads = reads     # State.order_reads when the node was entered
        self.ordered = True    # did its subtree read the facts' order (known when it is kept)


class Subtrees:
    """The entries of one search, by node identity."""

    def __init__(self, state: State, mutable: frozenset[str] | None) -> None:
        self.state = state
        self.preds = changing(mutable)
        self.entries: dict[NodeKey, Entry] = {}
        self.loose: dict[LooseKey, Entry] = {}   # the entries whose subtrees never read the facts' order
        self.lookups = self.hits = 0
        self.checkpoint = PROBATION   # the next lookup count at which the probation is judged (0: passed)
        self.on = True

    def key(self, node: Node) -> Keys:
        return node_keys(self.state, self.preds, node)

    def find(self, keys: Keys) -> Entry | None:
        """The entry of an equal node, if one finished; counts the lookup for the probation."""
        self.lookups += 1
        entry = self.entries.get(keys[0]) or self.loose.get(keys[1])
        if entry is not None:
            self.hits += 1
            return entry
        if self.lookups == self.checkpoint:
            if self.hits * WORTH >= self.lookups:
                self.checkpoint = 0
            elif self.hits and self.lookups < PROBATION_MAX:
                self.checkpoint *= 2
            else:
                self.on = False
                self.entries.clear()
                self.loose.clear()
        return None

    def keep(self, keys: Keys, entry: Entry) -> None:
        """Keep a finished subtree; ``entry.reads`` against the state's count now says whether it
        read the facts' order."""
        if self.on:
            if len(self.entries) >= LIMIT:
                self.entries.clear()
                self.loose.clear()
            entry.ordered = self.state.order_reads != entry.reads
            self.entries[keys[0]] = entry
            if not entry.ordered:
                self.loose[keys[1]] = entry


def edge(parent_plan: Link | None, plan: Link | None, child: Entry | None) -> SubtreeEdge:
    """The edge to a child whose partial plan is ``plan`` (its parent's is ``parent_plan``)."""
    if plan is parent_plan or plan is None:
        return (None, 0, None, child)
    return (plan.step, plan.cost, plan.effects, child)


def replay(entry: Entry, plan: Link | None, cost: Cost, add: Callable[[Cost, Cost, Step], Cost]
           ) -> Iterator[Link | None]:
    """The partial plans at the ends of an entry's subtree, below ``plan`` (whose cost is
    ``cost``), in the search's order; ``add(total, cost, step)`` adds a step's cost (an error
    where the search would raise one)."""
    stack = [(iter(entry.edges), plan, cost)]
    while stack:
        edges, plan, cost = stack[-1]
        found = next(edges, None)
        if found is None:
            stack.pop()
            continue
        step, step_cost, effects, child = found
        if step is None:
            below, below_cost = plan, cost
        else:
            below, below_cost = Link(step, step_cost, plan, effects), add(cost, step_cost, step)
        if child is None:
            yield below
        else:
            stack.append((iter(child.edges), below, below_cost))
