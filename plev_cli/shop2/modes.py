"""SHOP3's other ``find-plans`` modes: shallowest plans, iterative deepening and branch and bound.

Each mode drives the one search of :mod:`search` (the same expansion, the same order) and keeps
SHOP3 4.3.1's bookkeeping of the plans it has found (its ``seek-plans-null``), so the plans, their
order and their costs are SHOP3's:

- the *depth* of a plan is the number of expansions on its search path (each method reduction and
  each operator application, SHOP3's ``!!INOP`` of an empty reduction included);
- ``shallowest``: depth first; each plan found lowers the depth cutoff below its own depth and
  replaces the plans kept, so the first plan of the least depth remains;
- ``all-shallowest``: depth first; a plan shallower than the cutoff drops the plans kept and sets the
  cutoff to its depth: every plan of the least depth remains, in depth-first order;
- ``id-first``/``id-all``: iterative deepening, the whole search again with the cutoff 0, 1, 2, ...
  ``id-first`` stops after the first cutoff that yields plans and returns all of them; ``id-all``
  goes on until a cutoff explores nothing new and returns every plan, shallowest first, each once
  (a plan found again at a deeper cutoff is skipped);
- ``optimize`` (SHOP3's ``:optimize-cost``): True prunes every partial plan dearer than the best
  plan found so far, a number prunes those dearer than the number.  With ``first`` the first
  plan of the least cost remains (a later plan of equal cost, as Lisp's ``eql`` compares them, is
  ignored); with the other modes each acceptable plan first drops the plans kept that cost more.

Where SHOP3's bookkeeping has quirks, they are kept, because the plans are what SHOP3 returns:
SHOP3 drops "the plans that cost more" by walking its list of final states beside its plans, and
it records final states only for plan trees, so without ``tree`` every acceptable plan drops all
plans kept before it (``all`` with ``optimize`` then returns the last cheapest plan, with ``tree``
all of them); iterative deepening keeps its plans from one cutoff to the next, so ``id-first``
with ``optimize`` goes on deepening and ``id-all`` with ``optimize`` returns no plan.  The
iterative deepening ends as SHOP3's does: after the cutoff whose search expanded exactly as many
nodes as the one before (here: one cutoff after the first that cut nothing).

``first`` and ``all`` without ``optimize`` are :func:`search.find_plans` itself.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from fractions import Fraction
from typing import Literal, Union

from plev_cli.records import Frozen, Record, setfield
from plev_cli.shop2.compiler import Program
from plev_cli.shop2.model import Problem
from plev_cli.shop2.plans import Cost, Plan
from plev_cli.shop2.search import DEFAULT_DEPTH_LIMIT, Search, SearchOptions, SearchStats
from plev_cli.shop2.search import find_plans as depth_first
from plev_cli.shop2.trees import Json, TreeLog

Which = Literal["first", "all", "shallowest", "all-shallowest", "id-first", "id-all"]
WHICH: tuple[Which, ...] = ("first", "all", "shallowest", "all-shallowest", "id-first", "id-all")
Optimize = Union[bool, int, float, Fraction]   # False: off; True: the least cost; a number: at most that

__all__ = ["WHICH", "Found", "ModeOptions", "Optimize", "Which", "find_plans", "plan_cost"]


class ModeOptions(Frozen):
    """What ``find-plans`` is asked for: ``which`` and ``optimize`` as SHOP3 takes them, ``tree``
    (SHOP3's ``:plan-tree``, which changes what ``optimize`` keeps, see the module's docstring), and
    the search's limits and state encoding.  ``plan_limit`` stops the search after that many plans
    found (``first`` without ``optimize``: how many first plans)."""

    __slots__ = ("which", "optimize", "tree", "plan_limit", "depth_limit", "time_limit", "encoding", "stats")
    _uncompared = ("stats",)  # as field(compare=False)
    which: Which
    optimize: Optimize
    tree: bool
    plan_limit: int | None
    depth_limit: int
    time_limit: float | None
    encoding: str
    stats: SearchStats | None

    def __init__(self, which: Which = "first", optimize: Optimize = False, tree: bool = False,
                 plan_limit: int | None = None, depth_limit: int = DEFAULT_DEPTH_LIMIT, time_limit: float | None = None,
                 encoding: str = "indexed", stats: SearchStats | None = None) -> None:
        setfield(self, "which", which)
        setfield(self, "optimize", optimize)
        setfield(self, "tree", tree)
        setfield(self, "plan_limit", plan_limit)
        setfield(self, "depth_limit", depth_limit)
        setfield(self, "time_limit", time_limit)
        setfield(self, "encoding", encoding)
        setfield(self, "stats", stats)


def plan_cost(plan: Plan) -> Cost:
    """SHOP3's ``plan-cost``: the steps' costs summed from the last (float sums may differ from the
    running total's in the last bit, as SHOP3's do)."""
    total: Cost = 0
    for cost in reversed(plan.costs):
        total = cost + total
    return total


def _eql(a: Cost | None, b: Cost) -> bool:
    """Lisp's ``eql`` on numbers: the same type and value (2 and 2.0 differ)."""
    return a is not None and type(a) is type(b) and a == b


class Kept(Record):
    """SHOP3's bookkeeping of the plans found (``*plans-found*``, ``*optimal-cost*``, the depth
    cutoff): what each plan found does to it, and when the search may stop."""

    __slots__ = ("which", "optimize", "states", "plans", "optimal", "cutoff", "old_depth")
    which: Which
    optimize: Optimize
    states: bool                          # SHOP3 records final states (with plan trees)
    plans: list[Plan]
    optimal: Cost | None           # the least cost of an acceptable plan so far
    cutoff: int | None             # the depth cutoff the plans set (None: the user's)
    old_depth: int                   # iterative deepening: the previous cutoff

    def __init__(self, which: Which, optimize: Optimize, states: bool, plans: list[Plan] | None = None,
                 optimal: Cost | None = None, cutoff: int | None = None, old_depth: int = -1) -> None:
        self.which = which
        self.optimize = optimize
        self.states = states
        self.plans = list() if plans is None else plans
        self.optimal = optimal
        self.cutoff = cutoff
        self.old_depth = old_depth

    @property
    def optimizing(self) -> bool:
        return self.optimize is not False

    def acceptable(self, cost: Cost) -> bool:
        """SHOP3's ``acceptable-cost-p``: within the bound, or no dearer than the best so far."""
        if self.optimize is not True and self.optimize is not False:
            return cost <= self.optimize
        if self.optimize is True and self.optimal is not None:
            return cost <= self.optimal
        return True

    def go_on(self, which: Which) -> bool:
        """SHOP3's ``optimize-continue-p``: must the search go on for a cheaper plan?"""
        if not self.optimizing:
            return False
        if which == "first" and self.optimal is not None and self.optimal == 0:
            return False
        if self.optimize is not True and self.optimal is not None:
            return self.optimal >= self.optimize
        return True

    def done(self) -> bool:
        """SHOP3's ``when-done`` for a depth-first search: ``first`` has its plan."""
        return bool(self.plans) and self.which == "first" and not self.go_on("first")

    def found(self, plan: Plan, depth: int) -> None:
        """SHOP3's ``seek-plans-null``: a plan of this depth was found."""
        cost = plan.total_cost
        ok = self.acceptable(cost)
        if self.optimizing and ok:
            if self.which == "first" and _eql(self.optimal, cost):
                return   # a plan as cheap as the one kept
            if self.optimal is None or cost < self.optimal:
                self.optimal = cost
            if self.which in ("first", "shallowest"):
                self.plans = []
            else:
                self._drop_dearer()
        if self.which == "all-shallowest" or (self.which == "shallowest" and self.optimizing):
            if self.cutoff != depth:
                self.plans, self.cutoff = [], depth
        elif self.which == "id-all":
            if depth <= self.old_depth:
                return   # found at an earlier cutoff
        elif self.which == "shallowest":
            self.plans, self.cutoff = [], depth - 1
        if ok:
            self.plans.append(plan)

    def _drop_dearer(self) -> None:
        """SHOP3's ``dump-higher-cost-plans!``, which walks the final states beside the plans: without
        them (no plan trees) it keeps nothing."""
        self.plans = [p for p in self.plans if self.acceptable(plan_cost(p))] if self.states else []


class Found(Frozen):
    """What ``find-plans`` returns: the plans, and with ``tree`` each plan's tree (SHOP3's form,
    see :mod:`trees`)."""

    __slots__ = ("plans", "trees")
    plans: tuple[Plan, ...]
    trees: tuple[list[Json], ...] | None

    def __init__(self, plans: tuple[Plan, ...], trees: tuple[list[Json], ...] | None = None) -> None:
        setfield(self, "plans", plans)
        setfield(self, "trees", trees)


def find_plans(program: Program, problem: Problem, options: ModeOptions = ModeOptions()) -> Found:
    """The plans SHOP3's ``find-plans`` returns with ``:which``/``:optimize-cost``/``:plan-tree``."""
    stats = options.stats if options.stats is not None else SearchStats()
    if options.which in ("first", "all") and options.optimize is False and not options.tree:
        return Found(tuple(depth_first(program, problem, _search_options(options, stats, None, None, reuse=True))))
    kept = Kept(options.which, options.optimize, options.tree)
    log = TreeLog(program) if options.tree else None
    if options.which in ("id-first", "id-all"):
        _deepening(program, problem, options, kept, stats, log)
    else:
        _depth_first(program, problem, options, kept, stats, log)
    plans = tuple(kept.plans)
    return Found(plans, None if log is None else tuple(log.forest(plan) for plan in plans))


def _search_options(options: ModeOptions, stats: SearchStats, kept: Kept | None, log: TreeLog | None, *,
                    reuse: bool = False, depth_limit: int | None = None,
                    time_limit: float | None = None) -> SearchOptions:
    bound = kept.acceptable if kept is not None and kept.optimizing else None
    return SearchOptions(which=options.which if options.which in ("first", "all") else "all",
                         plan_limit=options.plan_limit, encoding=options.encoding,
                         time_limit=options.time_limit if time_limit is None else time_limit,
                         depth_limit=options.depth_limit if depth_limit is None else depth_limit,
                         tree=options.tree, bound=bound, record=None if log is None else log.record, reuse=reuse,
                         stats=stats)


def _plans(search: Search, plan_limit: int | None) -> Iterator[tuple[Plan, int]]:
    """The search's plans, each with its depth."""
    for plan in search.plans(plan_limit):
        yield plan, search.last_depth


def _depth_first(program: Program, problem: Problem, options: ModeOptions, kept: Kept, stats: SearchStats,
                 log: TreeLog | None) -> None:
    """One depth-first search whose cutoff the plans found lower (shallowest, all-shallowest, and
    first/all with optimize).  Cuts at a lowered cutoff are the mode's, not the depth limit's."""
    search = Search(program, problem, _search_options(options, stats, kept, log), stats)
    if log is not None:
        log.new_run()
    user_cuts: int | None = None
    for plan, depth in _plans(search, options.plan_limit):
        kept.found(plan, depth)
        if kept.cutoff is not None and kept.cutoff < search.depth_limit:
            if user_cuts is None:
                user_cuts = stats.depth_cutoffs
            search.depth_limit = kept.cutoff
        if kept.done():
            break
    if user_cuts is not None:
        stats.depth_cutoffs = user_cuts
    _settle(stats)


def _deepening(program: Program, problem: Problem, options: ModeOptions, kept: Kept, stats: SearchStats,
               log: TreeLog | None) -> None:
    """SHOP3's ``id-search``: the search again with the cutoff 1, 2, ... (SHOP3 begins at 0, where
    only an empty task list has a plan, the one cutoff 1 finds first) until a cutoff's plans end it,
    or a cutoff's search expanded as many nodes as the one before (SHOP3 also compares the number of
    inferences, which plev does not count: where only those differ, SHOP3 searches one cutoff more),
    or a limit.  Every cutoff searches the same root task network, as SHOP3's does (its plan trees
    tell tasks apart by identity)."""
    which: Which = "first" if options.which == "id-first" else "all"
    before = -1
    root = None
    start = time.perf_counter()
    for cutoff in range(1, options.depth_limit + 1):
        if kept.plans and not (kept.go_on(which) or options.which == "id-all"):
            break
        left = None if options.time_limit is None else options.time_limit - (time.perf_counter() - start)
        if left is not None and left <= 0:
            stats.stopped = "time-limit"
            break
        one = SearchStats()
        search = Search(program, problem, _search_options(options, one, kept, log, depth_limit=cutoff,
                                                          time_limit=left), one)
        if root is None:
            root = search.root
        search.root = root
        if log is not None:
            log.new_run()
        for plan, depth in _plans(search, options.plan_limit):
            kept.found(plan, depth)
        _add(stats, one)
        kept.old_depth = cutoff
        stats.depth_cutoffs = one.depth_cutoffs if cutoff == options.depth_limit else 0
        if one.stopped in ("time-limit", "plan-limit") or one.expansions == before:
            break
        before = one.expansions
    _settle(stats)


def _add(total: SearchStats, one: SearchStats) -> None:
    total.expansions += one.expansions
    total.plans += one.plans
    total.pruned += one.pruned
    total.loop_cutoffs = one.loop_cutoffs
    total.max_depth = max(total.max_depth, one.max_depth)
    total.elapsed += one.elapsed
    if one.stopped in ("time-limit", "plan-limit"):
        total.stopped = one.stopped


def _settle(stats: SearchStats) -> None:
    """Why the search ended, once the mode's own cuts are taken out."""
    if stats.stopped in ("time-limit", "plan-limit"):
        return
    stats.stopped = "depth-limit" if stats.depth_cutoffs else "loop-check" if stats.loop_cutoffs else ""
