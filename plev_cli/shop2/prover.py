"""The theorem prover: queries, the memo, and the proof depth.

Answer order (SEMANTICS.md 1–2, 5, read off SHOP3's theorem prover): a query asked for one
answer takes the newest matching fact first; asked for all answers, SHOP3 collects each
choice point's answers by prepending (``shop-union new old``), so every choice point comes out
reversed — oldest fact first — and duplicate answers (same values of the query's variables)
count once.  ``and``/``or`` sub-queries are solved completely and then iterated (reversed
again when all answers are wanted); axioms commit to their first branch whose body holds.
The solvers, one per kind of goal, are in :mod:`plev_cli.shop2.solvers`.

Depth: a proof recurses in Python, a few frames per nested goal.  ``seek`` counts the nesting
(down, in ``room``: the levels left in the running thread); every ``SEGMENT`` levels the proof
goes on in a fresh thread (whose recursion count starts at zero; the caller waits), so proofs never
need a raised recursion limit.  A proof nested deeper than ``PROOF_DEPTH_LIMIT`` levels stops with a
positioned error.

Memo: ``not`` conditions are answered once per (condition, bindings, state content) — the
state's digest makes this hold on every path that reaches the same facts — and method and
operator preconditions once per (precondition, bindings, facts in order of the predicates it
reads), since their answers' order follows the facts' order.  At most ``MEMO_LIMIT`` entries are
kept per prover.
"""

from __future__ import annotations

import contextvars
import functools
import sys
import threading
import time
from collections.abc import Callable, Iterable
from typing import Any

from plev_cli.errors import Loc, PlanningError
from plev_cli.shop2.compiler import Ctx, EvalError, FuncRef, Pre, goal_list, to_form
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.runtime import expired
from plev_cli.shop2.solvers import SOLVERS, Answer, Answers, Axioms, Cont, Goals, MemoKey, Proj, Qv, dedup_rev
from plev_cli.shop2.state import State
from plev_cli.shop2.terms import UNB, Env, Var, bind, deref, has_var

if sys.platform != "win32":   # the address-space limit (ulimit -v) a proof thread must fit in
    import resource

# Nested goals in one proof (an axiom that calls itself forever stops here).
PROOF_DEPTH_LIMIT = 20_000
# Nested goals per thread: at most five Python frames each, well inside the default
# recursion limit of 1000 frames with the caller's frames on top.
SEGMENT = 125
# The stack of each proof thread (4 MiB: SEGMENT nested goals fit with room to spare; under a tight memory
# limit a thread that cannot start is a positioned error, never a crash).
THREAD_STACK = 1 << 22
_OUT_OF_MEMORY = MemoryError()   # a proof thread's outcome when the address space was full
# What one more proof thread may take of the address space: its stack and the C library's malloc arena of
# its own (64 MiB reserved on 64-bit glibc), and a margin kept free for everything else.  A proof stops at
# its positioned memory line while that much is left, before running out for real: near the limit CPython
# fails in ways no Python code can catch (a fatal error normalizing a MemoryError, finalizers and thread
# hooks that cannot print).
THREAD_COST = THREAD_STACK + (64 << 20)
ROOM_KEPT = 128 << 20
# Memo entries kept per prover; the memo starts again empty when it is full.
MEMO_LIMIT = 100_000
# A condition stays in the memo when, over its first MEMO_PROBATION lookups, its hits saved at
# least MEMO_WORTH solver steps per lookup (a key costs about that much to build and look up).
MEMO_PROBATION = 16
MEMO_WORTH = 4
# The work of a reduction or an operator's application besides its proofs, in solver steps.
BUILD_STEPS = 8
# Solver steps between two looks at the clock.
CLOCK_EVERY = 1024


# The end of a query that asks only whether it holds (Proj is never changed once made).
NO_VALUES = Proj([])


class Prover:
    """Proves compiled goals against a State with a program's axioms."""

    def __init__(self, state: State, axioms: Axioms, deadline: float | None = None,
                 mutable: frozenset[str] | None = None) -> None:
        self.state = state
        self.mutable = mutable   # the predicates whose facts may change (None: any)
        self.axioms = axioms
        self.trail = state.trail
        self.deadline = deadline
        self.ticks = CLOCK_EVERY
        self.steps_before = 0       # solver steps counted before the running countdown of ``ticks``
        self.depth = 0              # goals nested in the running proof below the running thread's
        self.room = SEGMENT         # goals that may still nest in the running thread before a fresh one
        self.memo: dict[MemoKey, object] = {}
        self.ordered: set[MemoKey] = set()   # memo keys whose answers followed the facts' order (reuse.py)
        self.reads: dict[int, tuple[str, ...] | None] = {}
        self.memo_counts: dict[int, list[int]] = {}   # condition on probation → [lookups, hits, misses' steps]
        self.memoised: set[int] = set()
        self.unmemoised: set[int] = set()
        self.meta: dict[object, tuple[Goals, int]] = {}
        self.cut_flags: list[object] = []   # the axiom proofs running, innermost last (solvers._solve_cut)

    # -- queries -------------------------------------------------------------------------
    def find(self, pre: Pre, env: Env, just1: bool, args: Answer | None = None) -> Answers:
        """SHOP3's find-satisfiers: the answers (values of ``pre.qv``) in SHOP3's order.
        ``args``: the ground task arguments that alone bound ``env`` (a shorter memo key)."""
        just1 = just1 or pre.mode == "first"
        key = self._find_key(pre, env, just1, args)
        if key is not None:
            known = self.recall(key)
            if isinstance(known, list):   # the answers _kept made
                return known
            start, reads = self.steps(), self.state.order_reads
        answers = self.seek(pre.goals, 0, env, Proj([env[i] for i in pre.qv]), just1)
        if pre.mode == "sort" and answers:
            answers = self._sort(pre, env, answers)
        if key is not None:
            kept = _kept(answers, pre.qv, env)
            if kept is not None:
                self.remember(key, kept, self.steps() - start, self.state.order_reads != reads)
                return kept
        return answers

    def sub(self, goals: Goals, env: Env, qv: Qv, just1: bool) -> Answers:
        """The answers (values of the slots ``qv``) of a goal list."""
        return self.seek(goals, 0, env, Proj([env[i] for i in qv]), just1)

    def holds(self, goals: Goals, env: Env) -> bool:
        """Does the goal list have an answer?  (Bindings are left as they were.)"""
        trail = self.trail
        mark = len(trail)
        answers = self.seek(goals, 0, env, NO_VALUES, True)
        if len(trail) > mark:
            self.state.undo(mark)
        return bool(answers)

    def bind_answer(self, qv: Qv, env: Env, answer: Answer) -> None:
        """Bind the query variables ``qv`` of ``env`` to one answer's values."""
        trail = self.trail
        for i, val in zip(qv, answer):
            if val is UNB:   # left unbound by the query
                continue
            cell = deref(env[i])
            if type(cell) is Var and val is not cell:
                if type(val) is Var and deref(val) is cell:
                    continue
                bind(cell, val, trail)

    # -- the workhorse -------------------------------------------------------------------
    def seek(self, goals: Goals, i: int, env: Env, then: Cont | Proj, just1: bool) -> Answers:
        """Prove ``goals[i:]`` and then the continuation ``then``: the answers of the query."""
        while i == len(goals):
            if type(then) is Proj:
                return [then.snap()]
            goals, i, env, then = then.goals, then.i, then.env, then.then
        goal = goals[i]
        room = self.room
        if not room:
            return self._hop(goals, i, env, then, just1)
        self.room = room - 1
        answers = SOLVERS[goal.kind](self, goal, goals, i, env, then, just1)
        self.room = room   # (an exception ends the search: no proof goes on after one)
        return answers

    def incorporate(self, pairs: Iterable[tuple[Qv, Answer]], goals: Goals, i: int, env: Env,
                    then: Cont | Proj, just1: bool) -> Answers:
        """SHOP3's incorporate-unifiers: for each (variables, answer) bind and prove the rest;
        the first success when one answer is wanted, else every chunk, reversed."""
        chunks: list[Answers] = []
        undo = self.state.undo
        for qv, answer in pairs:
            mark = len(self.trail)
            self.bind_answer(qv, env, answer)
            new = self.seek(goals, i + 1, env, then, just1)
            undo(mark)
            if new:
                if just1:
                    return new
                chunks.append(new)
        return dedup_rev(chunks) if chunks else []

    def _hop(self, goals: Goals, i: int, env: Env, then: Cont | Proj, just1: bool) -> Answers:
        """Go on with the proof in a fresh thread (the caller waits: one thread runs at a time)."""
        nested = self.depth + SEGMENT   # the goals nested so far (this thread's are SEGMENT)
        if nested + SEGMENT > PROOF_DEPTH_LIMIT:
            raise PlanningError(f"a proof nested deeper than {PROOF_DEPTH_LIMIT} goals (an axiom that never ends?)",
                                goals[i].loc)
        if not _room_for_a_thread():
            raise _out_of_memory(nested, goals[i].loc)
        # what the thread ends with; its one slot is there before it runs: storing into it allocates nothing
        outcome: list[Answers | BaseException | None] = [None]
        context = contextvars.copy_context()   # the thread runs under the command's --time-limit too

        def run() -> None:
            try:
                outcome[0] = context.run(self.seek, goals, i, env, then, just1)
            except (MemoryError, SystemError):
                # the address space is full (each nested thread's stack, and the C library's malloc arena
                # of each live thread): CPython 3.11 then fails a call with a SystemError ("returned NULL
                # without setting an exception") where a frame cannot be allocated, or a MemoryError.  The
                # caller words the error once this thread's stack is freed (here even that could fail).
                outcome[0] = _OUT_OF_MEMORY
            except BaseException as e:  # handed to the waiting caller, which raises it
                outcome[0] = e

        self.depth, self.room = nested, SEGMENT
        stack = threading.stack_size(THREAD_STACK)  # for this thread only: restored before it runs
        try:
            thread = threading.Thread(target=run, name="plev-proof", daemon=True)
            try:
                thread.start()
            except RuntimeError:  # no memory left for another thread's stack
                raise _out_of_memory(nested, goals[i].loc) from None
            finally:
                threading.stack_size(stack)
            thread.join()
        finally:
            self.depth, self.room = nested - SEGMENT, 0
        result = outcome[0]
        # None: the thread started but could not run (Python: "Exception ignored in thread started by")
        if result is None or result is _OUT_OF_MEMORY:
            raise _out_of_memory(nested, goals[i].loc)
        if isinstance(result, BaseException):
            raise result
        return result

    def tick(self) -> None:
        """Look at the clock (solvers call this when ``ticks``, counted down per step, reaches
        zero): stop if the deadline has passed."""
        self.ticks = CLOCK_EVERY
        self.steps_before += CLOCK_EVERY
        if self.deadline is not None and time.perf_counter() > self.deadline:
            expired()

    def steps(self) -> int:
        """Solver steps so far (the memo weighs what an answer cost with it)."""
        return self.steps_before + CLOCK_EVERY - self.ticks

    # -- memo ------------------------------------------------------------------------------
    def memo_key(self, condition: object, env: Env) -> MemoKey | None:
        """A ``not`` condition's key: (condition, state content, bindings); None when it is not
        worth keeping or a binding is not a plain value (see ``_bindings``)."""
        cid = id(condition)
        if not self.worth_keeping(cid):
            return None
        values = _bindings(env)
        if values is None:
            return None
        return (cid, self.state.digest(), values)

    def worth_keeping(self, cid: int) -> bool:
        """Is the memo worth asking for this condition?  After MEMO_PROBATION lookups (counted
        here; hits in ``recall``, the steps of the misses' proofs in ``remember``) it is kept if
        its hits saved (at the misses' mean cost) MEMO_WORTH steps per lookup, and that decision
        holds for the rest of the search."""
        if cid in self.memoised:
            return True
        if cid in self.unmemoised:
            return False
        counts = self.memo_counts.get(cid)
        if counts is None:
            counts = self.memo_counts[cid] = [0, 0, 0]
        counts[0] += 1
        if counts[0] > MEMO_PROBATION:
            del self.memo_counts[cid]
            lookups, hits, steps = counts
            misses = lookups - 1 - hits
            saved = hits * steps / misses if misses > 0 else hits * MEMO_WORTH
            if saved < MEMO_WORTH * (lookups - 1):
                self.unmemoised.add(cid)
                return False
            self.memoised.add(cid)
        return True

    def facts_key(self, owner: object, goal_lists: Callable[[], Iterable[Goals]]) -> tuple[int, ...] | None:
        """Ids of the facts, in their order, of every predicate that the goal lists of ``owner``
        (a clause; ``goal_lists()`` gives them, asked once) may read, through axioms too; None
        when that is not known (a condition held in a variable)."""
        reads = self.reads.get(id(owner), ())
        if reads == ():
            found: set[str] | None = set()
            for goals in goal_lists():
                preds = _predicates_read(goals, self.axioms)
                if preds is None or found is None:
                    found = None
                    break
                found.update(preds)
            if found is not None and self.mutable is not None:
                found &= self.mutable   # facts that never change need no key
            reads = self.reads[id(owner)] = None if found is None else tuple(sorted(found))
        if reads is None:
            return None
        facts_id = self.state.facts_id
        return tuple([facts_id(p) for p in reads])

    def _find_key(self, pre: Pre, env: Env, just1: bool, args: Answer | None) -> MemoKey | None:
        """A precondition's answers depend on the bindings (the task's ground arguments
        ``args`` when the clause's variables are bound by nothing else) and on the facts, in
        their order, of the predicates it reads."""
        cid = id(pre)
        if not self.worth_keeping(cid):
            return None
        facts = self.facts_key(pre, lambda: (pre.goals,))
        if facts is None:
            return None
        if args is not None:
            return (cid, just1, facts, "args", args)
        values = _bindings(env)
        return None if values is None else (cid, just1, facts, "env", values)

    def recall(self, key: MemoKey) -> object:
        """The memo's answer for a key (None when there is none), counted as a hit (and as a read
        of the facts' order when finding it was one)."""
        known = self.memo.get(key)
        if known is not None:
            if key in self.ordered:
                self.state.order_reads += 1
            counts = self.memo_counts.get(key[0])
            if counts is not None:
                counts[1] += 1
        return known

    def remember(self, key: MemoKey, answer: object, steps: int, ordered: bool = True) -> None:
        """Keep an answer that took ``steps`` solver steps to find; ``ordered``: finding it read
        the facts' order (State.order_reads changed meanwhile; the default assumes so)."""
        counts = self.memo_counts.get(key[0])
        if counts is not None:
            counts[2] += steps
        if len(self.memo) >= MEMO_LIMIT:
            self.memo.clear()
            self.ordered.clear()
        self.memo[key] = answer
        if ordered:
            self.ordered.add(key)

    def compiled_condition(self, value: object, loc: Loc | None) -> tuple[Goals, int]:
        """A condition held in a variable, compiled once per value: (goals, slots)."""
        compiled = self.meta.get(value)
        if compiled is None:
            ctx = Ctx("condition")
            # to_form and goal_list take a goal without a position too (their errors then have none)
            compiled = (goal_list(to_form(value, loc), ctx, loc), ctx.nvars)  # type: ignore[arg-type]
            if len(self.meta) >= MEMO_LIMIT:
                self.meta.clear()
            self.meta[value] = compiled
        return compiled

    def _sort(self, pre: Pre, env: Env, answers: Answers) -> Answers:
        keyed: list[tuple[Any, Answer]] = []   # the :sort-by keys are Lisp values, in Python's order
        key_of, cmp_of = pre.key, pre.cmp
        if not callable(key_of):   # the compiler gives every :sort-by precondition its key
            raise TypeError(f"a :sort-by precondition without a key: {key_of!r}")
        for answer in answers:
            mark = len(self.trail)
            self.bind_answer(pre.qv, env, answer)
            try:
                keyed.append((key_of(env), answer))
            except EvalError as e:
                raise PlanningError(f":sort-by key: {e}") from None
            finally:
                self.state.undo(mark)
        cmp = cmp_of(env) if callable(cmp_of) else None
        name = cmp.name if isinstance(cmp, FuncRef) else "<"
        if name in ("<", "<=") or not isinstance(cmp, FuncRef):
            keyed.sort(key=lambda pair: pair[0])
        elif name in (">", ">="):
            keyed.sort(key=lambda pair: pair[0], reverse=True)
        else:
            keyed.sort(key=functools.cmp_to_key(_comparison(cmp.fn)))
        return [answer for _, answer in keyed]


def _bindings(env: Env) -> Answer | None:
    """The environment's values (UNB for a fresh variable), or None when a variable is aliased
    or a value holds a variable (equal keys would then mean different queries)."""
    values = []
    for cell in env:
        val = deref(cell)
        if type(val) is Var:
            if val is not cell:
                return None
            val = UNB
        elif type(val) is tuple and has_var(val):
            return None
        values.append(val)
    return tuple(values)


def _predicates_read(goals: Goals, axioms: Axioms) -> tuple[str, ...] | None:
    """The predicates a goal list may read, through axioms too; None if it proves a condition
    held in a variable (unknown until it runs)."""
    preds: set[str] = set()
    todo = list(goals)
    while todo:
        goal = todo.pop()
        if goal.kind == "META":
            return None
        if goal.kind == "ATOM" and goal.pred not in preds:
            preds.add(goal.pred)
            for axiom in axioms.get(goal.pred, ()):
                for branch in axiom.branches:
                    todo.extend(branch.goals)
        for sub in goal.sub:
            todo.extend(sub)
    return tuple(sorted(preds))


def _kept(answers: Answers, qv: Qv, env: Env) -> Answers | None:
    """The answers as the memo keeps them: a query variable left unbound becomes UNB; None
    when an answer holds another variable (it would not mean the same in another query)."""
    kept = []
    for answer in answers:
        values = []
        for slot, val in zip(qv, answer):
            if type(val) is Var:
                if val is not deref(env[slot]):
                    return None
                val = UNB
            elif type(val) is tuple and has_var(val):
                return None
            values.append(val)
        kept.append(tuple(values))
    return kept


def _comparison(fn: Callable[..., object]) -> Callable[[tuple[object, Answer], tuple[object, Answer]], int]:
    """A sort comparison from a Lisp predicate ``(fn a b)``: a first when it holds."""
    def compare(p: tuple[object, Answer], q: tuple[object, Answer]) -> int:
        if lisp.truthy(fn(p[0], q[0])):
            return -1
        if lisp.truthy(fn(q[0], p[0])):
            return 1
        return 0
    return compare


def _out_of_memory(nested: int, loc: Loc | None) -> PlanningError:
    return PlanningError(f"a proof nested {nested} goals deep ran out of memory (an axiom that never ends?)", loc)


def _room_for_a_thread() -> bool:
    """Whether the address-space limit, if there is one, leaves room for another proof thread
    (THREAD_COST) and ROOM_KEPT besides, measured by the process's current size (/proc/self/statm)."""
    if sys.platform == "win32":
        return True
    limit = resource.getrlimit(resource.RLIMIT_AS)[0]
    if limit == resource.RLIM_INFINITY:
        return True
    try:
        with open("/proc/self/statm", "rb") as statm:
            used = int(statm.read().split()[0]) * resource.getpagesize()
    except (OSError, ValueError, IndexError):   # not Linux: no size to go by, try the thread
        return True
    return used + THREAD_COST + ROOM_KEPT <= limit
