"""The HTN search: SHOP3's total-order forward decomposition as a generator of plans.

``find_plans`` yields each plan as soon as it is found, so "first" and "all" are one
mechanism (take one, or run the generator on), and a caller that streams them holds one plan
at a time.  The search is an explicit stack of choice points (no Python recursion): each
remembers the trail length and rolls the state back before it gives its next alternative.
A node shares its task network, plan and events with its parent (see :mod:`tasks`), so a path
of depth d costs O(d) memory.

The loop reads like GTPyhop's: pick the candidate tasks (the immediate case, the unordered
case), then expand each — a primitive task by its operator, a compound task by its methods.
Reductions make their first task :immediate; tasks are compared by value, like SHOP3's ``equal``.

A search ends when the plans run out or a limit stops it; ``SearchStats.stopped`` says which:
``"plan-limit"``, ``"time-limit"`` (checked between expansions and inside proofs),
``"depth-limit"`` when decompositions were cut at the depth limit (the plans found are then
those within it), or ``"loop-check"`` when nodes that repeat an ancestor were cut (where
SHOP3 itself would search forever).  The outcome depends only on the domain, the problem and
the options — never on timing — except for the time limit.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Generator, Iterator
from typing import NamedTuple, NoReturn

from plev_cli import clock
from plev_cli.errors import PlanningError
from plev_cli.records import Frozen, Record, setfield
from plev_cli.shop2 import reuse
from plev_cli.shop2.compiler import CMethod, Ctx, Program, TaskT, compile_domain, tasklist
from plev_cli.shop2.lisp.runtime import TimeLimitReached, expired
from plev_cli.shop2.model import Domain, Problem
from plev_cli.shop2.operators import (
    Protections,
    StepEffects,
    add_cost,
    apply_operator,
    effects_of,
    initial_state,
    mutable_predicates,
    step_effects,
    unify_head,
)
from plev_cli.shop2.plans import (
    Cost,
    Decomposed,
    Done,
    Event,
    Events,
    Link,
    Plan,
    Step,
    cost_json,
    events,
    plan_tree,
    step_json,
    to_json,
    unlink,
)
from plev_cli.shop2.prover import BUILD_STEPS, Prover
from plev_cli.shop2.solvers import MemoKey
from plev_cli.shop2.tasks import (
    EMPTY,
    NESTING_LIMIT,
    NestingTooDeep,
    Network,
    NetworkKey,
    Task,
    build,
    candidates,
    delete_task,
    force_immediate,
    next_tasks,
    replace_task,
    task_leaves,
    top_tasks,
    without,
)
from plev_cli.shop2.terms import Env, has_var, new_env

Reductions = list[tuple[str, Network]]   # a method's reductions of a task: (branch label, network)

__all__ = ["DEFAULT_DEPTH_LIMIT", "Plan", "SearchOptions", "SearchStats", "StepEffects", "cost_json", "find_plans",
           "plan_tree", "step_effects", "step_json", "to_json"]

# Decompositions deeper than this are cut (a domain that recurses forever ends here).  A search
# path costs about 2.6 kB per level (measured on a left-recursive method), so the default also
# bounds a search's memory: some 260 MB at most.
DEFAULT_DEPTH_LIMIT = 100_000
# Expansions between two looks at the clock (one may splice a long task list: left recursion).
CLOCK_EVERY = 64


class SearchStats(Record):
    """What a search did; filled in as it runs."""

    __slots__ = ("expansions", "depth_cutoffs", "max_depth", "plans", "pruned", "loop_cutoffs", "reused", "elapsed",
                 "stopped")
    expansions: int
    depth_cutoffs: int
    max_depth: int
    plans: int
    pruned: int
    loop_cutoffs: int
    reused: int       # nodes whose plans were replayed from an equal node's finished subtree
    elapsed: float
    stopped: str     # "", "plan-limit", "time-limit", "depth-limit", "loop-check"

    def __init__(self, expansions: int = 0, depth_cutoffs: int = 0, max_depth: int = 0, plans: int = 0, pruned: int = 0,
                 loop_cutoffs: int = 0, reused: int = 0, elapsed: float = 0.0, stopped: str = "") -> None:
        self.expansions = expansions
        self.depth_cutoffs = depth_cutoffs
        self.max_depth = max_depth
        self.plans = plans
        self.pruned = pruned
        self.loop_cutoffs = loop_cutoffs
        self.reused = reused
        self.elapsed = elapsed
        self.stopped = stopped


class SearchOptions(Frozen):
    """How to search.

    ``which``: "first" or "all"; ``plan_limit``/``depth_limit``/``time_limit`` (seconds): the
    limits; ``encoding``: the state representation ("indexed" or "plain": same plans);
    ``tree``: attach decomposition events to each plan; ``effects``: attach each step's
    StepEffects as the search applies it (what ``step_effects`` would report by replaying).

    Branch and bound: ``extend(acc, step)`` is called for every step as it is added to a
    partial plan, with the parent's accumulator (``acc0`` at the root); it returns the child's
    accumulator, or None to prune the partial plan and everything below it.  Plans are yielded
    as usual, so a caller can tighten its bound between plans.  ``bound(cost)``: the same on the
    partial plan's cost after each step (False prunes it; SHOP3's branch and bound, see
    :mod:`modes`).  ``record(event, events)``: with ``tree``, every decomposition event as the search
    makes it, on every path, with the events of the node it was made at (SHOP3's plan trees are read
    off all of them, see :mod:`trees`).

    ``loop_check``: cut a node equal to one of its ancestors (see LoopCheck).  ``reuse``: replay
    the plans of a finished subtree when an equal node comes back (see :mod:`reuse`).
    ``task_loops`` (totally ordered networks; always on for HDDL domains): a compound task met again
    in the same state below its own decomposition is a dead end (see Frame), counted in
    ``loop_cutoffs``.

    ``stats``: a SearchStats the search fills in (read it after the generator ends)."""

    __slots__ = ("which", "plan_limit", "depth_limit", "time_limit", "encoding", "tree", "effects", "extend", "acc0",
                 "bound", "record", "loop_check", "reuse", "task_loops", "stats")
    _uncompared = ("stats",)  # as field(compare=False)
    which: str
    plan_limit: int | None
    depth_limit: int
    time_limit: float | None
    encoding: str
    tree: bool
    effects: bool
    extend: Callable[[object, Step], object] | None
    acc0: object
    bound: Callable[[Cost], bool] | None
    record: Callable[[Event, Events], None] | None
    loop_check: bool
    reuse: bool
    task_loops: bool
    stats: SearchStats | None

    def __init__(self, which: str = "all", plan_limit: int | None = None, depth_limit: int = DEFAULT_DEPTH_LIMIT,
                 time_limit: float | None = None, encoding: str = "indexed", tree: bool = False, effects: bool = False,
                 extend: Callable[[object, Step], object] | None = None, acc0: object = None,
                 bound: Callable[[Cost], bool] | None = None, record: Callable[[Event, Events], None] | None = None,
                 loop_check: bool = True, reuse: bool = True, task_loops: bool = False,
                 stats: SearchStats | None = None) -> None:
        setfield(self, "which", which)
        setfield(self, "plan_limit", plan_limit)
        setfield(self, "depth_limit", depth_limit)
        setfield(self, "time_limit", time_limit)
        setfield(self, "encoding", encoding)
        setfield(self, "tree", tree)
        setfield(self, "effects", effects)
        setfield(self, "extend", extend)
        setfield(self, "acc0", acc0)
        setfield(self, "bound", bound)
        setfield(self, "record", record)
        setfield(self, "loop_check", loop_check)
        setfield(self, "reuse", reuse)
        setfield(self, "task_loops", task_loops)
        setfield(self, "stats", stats)


class Frame(NamedTuple):
    """A decomposition in progress (``task_loops``): its task, the state's digest when it was
    reduced, how many of its subtasks are left, and the decomposition it is part of."""

    task: tuple[str, tuple[object, ...]]   # (name, args)
    digest: tuple[int, int]
    left: int
    up: Frame | None


def _finish(frame: Frame | None) -> Frame | None:
    """The frames after the first task of the network is done: one subtask fewer left in the
    innermost decomposition, which ends (and counts as done in its own) at none."""
    while frame is not None:
        if frame.left > 1:
            return Frame(frame.task, frame.digest, frame.left - 1, frame.up)
        frame = frame.up
    return None


class Node(Record):
    """A search node: the task network left, its top tasks, and the partial plan."""

    __slots__ = ("network", "top", "plan", "cost", "depth", "protections", "events", "acc", "frames")
    network: Network
    top: list[Task]
    plan: Link | None
    cost: Cost
    depth: int
    protections: Protections
    events: Events         # linked list (event, earlier) with ``tree``
    acc: object     # the caller's bound accumulator (see SearchOptions.extend)
    frames: Frame | None   # the decompositions in progress (with SearchOptions.task_loops)

    def __init__(self, network: Network, top: list[Task], plan: Link | None, cost: Cost, depth: int,
                 protections: Protections, events: Events, acc: object = None, frames: Frame | None = None) -> None:
        self.network = network
        self.top = top
        self.plan = plan
        self.cost = cost
        self.depth = depth
        self.protections = protections
        self.events = events
        self.acc = acc
        self.frames = frames


class Search:
    """One planning run: a program, a problem's state, and the choice-point stack."""

    def __init__(self, program: Program, problem: Problem, options: SearchOptions, stats: SearchStats) -> None:
        self.program = program
        self.problem = problem
        self.options = options
        self.stats = stats
        self.task_loops = options.task_loops or bool(program.domain.types)   # on for HDDL's total order
        self.state = initial_state(problem, options.encoding)
        self.trail = self.state.trail
        self.start = time.perf_counter()
        self.depth_limit = options.depth_limit   # a caller may lower it between plans (see modes)
        self.last_depth = 0                      # the search depth of the plan yielded last
        # the sooner of this search's --time-limit and the command's (plev_cli.clock)
        self.deadline = clock.sooner(self.start + options.time_limit if options.time_limit else None)
        self.prover = Prover(self.state, program.axioms, self.deadline, mutable_predicates(program))
        self.state.watched = self.prover.mutable   # the predicates whose order a query can read (reuse.py)
        program.library.state_view = self.state.atoms   # what print-current-state shows
        program.library.deadline = self.deadline         # read inside long Lisp evaluations
        ctx = Ctx(problem.name)
        template = tasklist(problem.tasks, ctx, problem.loc, program.task_locs)
        if not isinstance(template, (TaskT, tuple)):
            raise TypeError(f"the problem's task list compiled to {template!r}")
        network = build(template, new_env(ctx.nvars))
        self.root = Node(network, top_tasks(network), None, 0, 0, (), None, options.acc0)
        # finished subtrees are replayed unless plans carry their trees (which tell tasks apart by
        # identity) or a caller prunes partial plans as they grow
        self.subtrees = None if options.tree or options.extend is not None or options.bound is not None \
            or not options.reuse else \
            reuse.Subtrees(self.state, self.prover.mutable)

    # -- the loop ------------------------------------------------------------------------
    def plans(self, plan_limit: int | None) -> Iterator[Plan]:
        """Depth first over the choice points, yielding each plan as it is found; a node equal to
        one whose subtree finished has its plans replayed (see :mod:`reuse`)."""
        stats, trail, undo = self.stats, self.trail, self.state.undo
        depth_limit, subtrees = self.depth_limit, self.subtrees
        try:
            if not self.root.top:
                stats.plans += 1
                yield self._plan(self.root)
                return
            path = reuse.LoopCheck(self.state) if self.options.loop_check else None
            stack: list[tuple[Iterator[Node], int, reuse.LoopKey | None, Node, reuse.Keys | None,
                              reuse.Entry | None]] = [
                (self.expand(self.root), len(trail), path.enter(self.root) if path is not None else None,
                 self.root, None, None)]
            while stack:
                alternatives, mark, entered, node, key, entry = stack[-1]
                undo(mark)
                child = next(alternatives, None)
                if child is None:
                    stack.pop()
                    if entered is not None and path is not None:
                        path.leave(entered)
                    if entry is not None and key is not None:
                        self._finished(key, entry, stack[-1][5] if stack else None)
                    continue
                stats.expansions += 1
                if self.deadline is not None and stats.expansions % CLOCK_EVERY == 0 \
                        and time.perf_counter() > self.deadline:
                    expired()
                if not child.top:
                    if entry is not None:
                        entry.edges.append(reuse.edge(node.plan, child.plan, None))
                    stats.plans += 1
                    stats.elapsed = time.perf_counter() - self.start
                    yield self._plan(child)
                    if plan_limit is not None and stats.plans >= plan_limit:
                        stats.stopped = "plan-limit"
                        return
                    depth_limit = self.depth_limit
                    continue
                if child.depth >= depth_limit:
                    stats.depth_cutoffs += 1
                    continue
                child_key: reuse.Keys | None = None
                child_entry: reuse.Entry | None = None
                if subtrees is not None and subtrees.on:
                    child_key = subtrees.key(child)
                    known = subtrees.find(child_key)
                    if known is not None and child.depth + known.deepest < depth_limit:
                        yield from self._replay(node, entry, child, known, plan_limit)
                        if stats.stopped:
                            return
                        continue
                    if subtrees.on:
                        child_entry = reuse.Entry(stats.loop_cutoffs + stats.depth_cutoffs, self.state.order_reads)
                        if entry is not None:
                            entry.edges.append(reuse.edge(node.plan, child.plan, child_entry))
                entered = None
                if path is not None:
                    entered = path.enter(child)
                    if entered is None:
                        stats.loop_cutoffs += 1
                        continue
                if child.depth > stats.max_depth:
                    stats.max_depth = child.depth
                stack.append((self.expand(child), len(trail), entered, child, child_key, child_entry))
            stats.stopped = "depth-limit" if stats.depth_cutoffs else "loop-check" if stats.loop_cutoffs else ""
        except TimeLimitReached:
            stats.stopped = "time-limit"
        finally:
            stats.elapsed = time.perf_counter() - self.start
            undo(0)

    def _replay(self, node: Node, entry: reuse.Entry | None, child: Node, known: reuse.Entry,
                plan_limit: int | None) -> Iterator[Plan]:
        """The plans below ``child`` (a child of ``node``), replayed from an equal node's
        finished subtree ``known``; ``stats.stopped`` is "plan-limit" when the limit ends it."""
        stats = self.stats
        stats.reused += 1
        if known.ordered:   # the replayed subtree read the facts' order: so did the nodes above
            self.state.order_reads += 1
        if entry is not None:
            entry.edges.append(reuse.edge(node.plan, child.plan, known))
            entry.deepest = max(entry.deepest, known.deepest + 1)
        for end in reuse.replay(known, child.plan, child.cost, self._add_cost):
            if self.deadline is not None and stats.plans % CLOCK_EVERY == 0 and time.perf_counter() > self.deadline:
                expired()
            stats.plans += 1
            stats.elapsed = time.perf_counter() - self.start
            yield unlink(end, (), self.options.effects)
            if plan_limit is not None and stats.plans >= plan_limit:
                stats.stopped = "plan-limit"
                return

    def _finished(self, key: reuse.Keys, entry: reuse.Entry, parent: reuse.Entry | None) -> None:
        """A node's subtree is done: keep it when nothing was cut below it (its depth counts in
        its parent's, plans or none); a subtree without plans leaves no edge in its parent."""
        stats = self.stats
        if entry.cuts != stats.loop_cutoffs + stats.depth_cutoffs or self.subtrees is None:
            return
        self.subtrees.keep(key, entry)
        if parent is not None:
            parent.deepest = max(parent.deepest, entry.deepest + 1)
            if not entry.edges and parent.edges and parent.edges[-1][3] is entry:
                parent.edges.pop()

    def _add_cost(self, total: Cost, cost: Cost, step: Step) -> Cost:
        name = step[0]
        if not isinstance(name, str):
            raise TypeError(f"a step's name is not a string: {step!r}")
        return add_cost(total, cost, self.program.operators[name])

    def _plan(self, node: Node) -> Plan:
        self.last_depth = node.depth
        return unlink(node.plan, events(node.events) if self.options.tree else (), self.options.effects)

    # -- which tasks ---------------------------------------------------------------------
    def expand(self, node: Node) -> Iterator[Node]:
        """Every child of a node: each candidate task, expanded in turn."""
        for task in candidates(node.top):
            if task.name.startswith("!"):
                child = self.expand_primitive(node, task)
                if child is not None:
                    yield child
            else:
                yield from self.expand_compound(node, task)

    # -- primitive tasks -----------------------------------------------------------------
    def expand_primitive(self, node: Node, task: Task) -> Node | None:
        """A primitive task: apply its operator; the one child, with the step added and the
        task removed from the network, or None when the operator does not apply."""
        op = self.program.operators.get(task.name)
        if op is None:
            self._missing(task.name, "operator")
        mark = len(self.trail)
        applied = apply_operator(self.prover, op, task, node.protections, keep_bindings=self.options.effects)
        if applied is None:
            return None
        effects = effects_of(op, applied, self.trail, mark) if self.options.effects else None
        acc = node.acc
        if self.options.extend is not None:
            acc = self.options.extend(acc, applied.step)
            if acc is None:   # the caller's bound says no completion of this plan can be better
                self.stats.pruned += 1
                return None
        top = without(node.top, task) + next_tasks(task, node.network)[0]
        network, _ = delete_task(node.network, task)
        done = Done(task, applied.step) if self.options.tree else None
        if done is not None and self.options.record is not None:
            self.options.record(done, node.events)
        cost = add_cost(node.cost, applied.cost, op)
        if self.options.bound is not None and not self.options.bound(cost):
            self.stats.pruned += 1
            return None
        history = (done, node.events) if done is not None else None
        return Node(EMPTY if network is None else network, top, Link(applied.step, applied.cost, node.plan, effects),
                    cost, node.depth + 1, applied.protections, history, acc,
                    _finish(node.frames) if self.task_loops else None)

    # -- compound tasks ------------------------------------------------------------------
    def expand_compound(self, node: Node, task: Task) -> Iterator[Node]:
        """A compound task: each method, in file order; each reduction of the method's first
        branch whose precondition holds, one child per reduction."""
        methods = self.program.methods.get(task.name)
        if not methods:
            if task.name in self.program.operators:
                return
            self._missing(task.name, "method or operator")
        if self.task_loops and self._repeats(node.frames, task):
            self.stats.loop_cutoffs += 1
            return
        ground = not has_var(task.args)
        for index, method in enumerate(methods):
            if len(method.head) != len(task.args):
                raise PlanningError(f"task ({task.name.lower()} ...) has {len(task.args)} argument(s) but method "
                                    f"{method.name.lower()} takes {len(method.head)}", method.loc)
            env = None if ground else new_env(method.nvars)   # a ground task binds no variable of its own
            for label, reduction in self.reductions(method, env, task, ground):
                if env is not None:   # the task's variables, bound by the method's head while below
                    unify_head(method.head, task.args, env, self.trail)
                yield self._reduced(node, task, label, reduction, index, method)

    def _reduced(self, node: Node, task: Task, label: str, reduction: Network, index: int,
                 method: CMethod) -> Node:
        """The child in which ``task`` is replaced by ``reduction``."""
        try:
            network, _ = replace_task(node.network, task, reduction)
        except NestingTooDeep:
            raise PlanningError(f"method {method.name.lower()} nests the task network deeper than the limit of "
                                f"{NESTING_LIMIT} levels", method.loc) from None
        top = without(node.top, task) + top_tasks(reduction)
        history = None
        if self.options.tree:
            event = Decomposed(task, label, reduction, index)
            history = (event, node.events)
            if self.options.record is not None:
                self.options.record(event, node.events)
        frames = None
        if self.task_loops:
            n = len(task_leaves(reduction))
            frames = Frame((task.name, task.args), self.state.digest(), n, node.frames) if n else _finish(node.frames)
        return Node(network, top, node.plan, node.cost, node.depth + 1, node.protections, history, node.acc, frames)

    def _repeats(self, frame: Frame | None, task: Task) -> bool:
        """Is ``task`` being decomposed already, in this state, on its own path?"""
        digest = None
        key = (task.name, task.args)
        while frame is not None:
            if frame.task == key:
                digest = self.state.digest() if digest is None else digest
                if frame.digest == digest:
                    return True
            frame = frame.up
        return False

    def reductions(self, method: CMethod, env: Env | None, task: Task, ground: bool) -> Reductions:
        """SHOP3's apply-method: the first branch whose precondition holds gives one reduction
        per answer (duplicates dropped), each with its first task made :immediate.  Kept per
        (method, ground task, facts the preconditions read), unless plans carry their trees
        (which tell tasks apart by identity)."""
        key: MemoKey | None = None
        if ground and not self.options.tree and self.prover.worth_keeping(id(method)):
            facts = self.prover.facts_key(method, lambda: [branch.pre.goals for branch in method.branches])
            if facts is not None:
                key = (id(method), task.args, facts)
                known = self.prover.recall(key)
                if isinstance(known, list):   # what _reductions returned for this key
                    return known
        start, reads = self.prover.steps(), self.state.order_reads
        out = self._reductions(method, new_env(method.nvars) if env is None else env, task, ground)
        if key is not None:
            self.prover.remember(key, out, self.prover.steps() - start + BUILD_STEPS, self.state.order_reads != reads)
        return out

    def _reductions(self, method: CMethod, env: Env, task: Task, ground: bool) -> Reductions:
        prover, trail, undo = self.prover, self.trail, self.state.undo
        mark = len(trail)
        try:
            if not unify_head(method.head, task.args, env, trail):
                return []
            args = task.args if ground else None
            for branch in method.branches:
                answers = prover.find(branch.pre, env, False, args)
                if not answers:
                    continue
                out: Reductions = []
                seen: set[tuple[str, NetworkKey]] = set()
                for answer in answers:
                    answer_mark = len(trail)
                    prover.bind_answer(branch.pre.qv, env, answer)
                    reduction = build(branch.tail, env)
                    undo(answer_mark)
                    for forced in force_immediate(reduction):
                        key = (branch.label, NetworkKey(forced))
                        if key not in seen:
                            seen.add(key)
                            out.append((branch.label, forced))
                return out
            return []
        finally:
            undo(mark)

    def _missing(self, name: str, kind: str) -> NoReturn:
        loc = self.program.task_locs.get(name) or self.problem.loc
        raise PlanningError(f"task ({name.lower()} ...) has no {kind}", loc)


# ---------------------------------------------------------------------------------------
# public API


def find_plans(program: Program | Domain, problem: Problem, options: SearchOptions = SearchOptions()
               ) -> Generator[Plan, None, None]:
    """Generator of plans in SHOP3's order (see SearchOptions).  Each plan is yielded as it is
    found; when the generator ends, ``options.stats`` (if given) says what stopped it."""
    if not isinstance(program, Program):
        program = compile_domain(program)
    stats = options.stats if options.stats is not None else SearchStats()
    search = Search(program, problem, options, stats)
    first = options.which == "first"
    yield from search.plans(1 if first else options.plan_limit)
    if first and stats.stopped == "plan-limit":
        stats.stopped = ""   # one plan was asked for: not a limit the user set
