"""The HTN search: SHOP3's total-order forward decomposition as a generator of plans.

``find_plans`` yields each plan as soon as it is found, so "first" and "all" are one
mechanism (take one, or run the generator to exhaustion).  The search is an explicit stack of
choice points (no Python recursion, so deep decompositions end at the depth limit with a
message instead of a RecursionError); each choice point remembers the trail length and rolls
the state back before it produces its next alternative.

Task networks follow SHOP3's task-reductions: a tree of ``(:ordered …)``, ``(:unordered …)``
and tasks ``(:task imm name args…)``, with a separate agenda of top tasks.  Reductions make
their first task :immediate; :immediate tasks are always expanded first.  Tasks are compared
by value, like SHOP3's ``equal``.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

from plev_cli.shop2 import lisp
from plev_cli.shop2.compiler import (INOP, ORDERED, TASK, UNORDERED, Ctx, EvalError, Goal, Program, TaskT, compile_domain,
                                     tasklist, value)
from plev_cli.errors import PlanningError
from plev_cli.shop2.model import Problem
from plev_cli.shop2.prover import STATE_ENCODINGS, Prover
from plev_cli.shop2.terms import Var, has_var, instantiate, new_env, resolve, unify

DEFAULT_DEPTH_LIMIT = 100_000
# Proofs through recursive axioms recurse in Python (CPython 3.11+ keeps such calls off the C
# stack); the search itself is iterative.
PROOF_RECURSION_LIMIT = 200_000


# ---------------------------------------------------------------------------------------
# task networks (SHOP3's task-reductions, with nested :ordered lists spliced flat)


def mk_task(name, imm, args):
    return (TASK, imm, name, args)


def get_top(L) -> list:
    kind = L[0]
    if kind is TASK:
        return [L]
    if kind is ORDERED:
        return get_top(L[1]) if len(L) > 1 else []
    out = []
    for c in L[1:]:
        out.extend(get_top(c))
    return out


def _remove_first(lst, x) -> list:
    for j, y in enumerate(lst):
        if y == x:
            return lst[:j] + lst[j + 1:]
    return list(lst)


def replace_main(ML, t1, red):
    """Replace the first occurrence of task t1 in the network by the reduction."""
    if ML == t1:
        return red, True
    kind = ML[0]
    if kind is TASK or len(ML) == 1:
        return ML, False
    if kind is UNORDERED:
        out = [UNORDERED]
        found = False
        for c in ML[1:]:
            if not found:
                c, found = replace_main(c, t1, red)
            out.append(c)
        return tuple(out), found
    first, found = replace_main(ML[1], t1, red)
    if not found:
        return ML, False
    if first[0] is ORDERED:
        return (ORDERED,) + first[1:] + ML[2:], True
    return (ORDERED, first) + ML[2:], True


def find_next(task, L):
    """Tasks that become top when ``task`` is done: (answer, found, go_next)."""
    kind = L[0]
    if kind is TASK:
        return [], False, True
    n = len(L)
    if kind is UNORDERED:
        for c in L[1:]:
            if c == task:
                return [], True, n <= 2
            ans, found, go = find_next(task, c)
            if found:
                return ans, True, go and n <= 2
        return [], False, True
    if n == 1:
        return [], False, True
    if L[1] == task:
        if n <= 2:
            return [], True, True
        return get_top(L[2]), True, False
    ans, found, go = find_next(task, L[1])
    if found:
        if go:
            if n <= 2:
                return ans, True, True
            return get_top(L[2]), True, False
        return ans, True, False
    return [], False, False


def delete_main(L, task, deleted=False):
    """Remove the first occurrence of task; empty lists disappear.  (new, status)."""
    kind = L[0]
    if kind is TASK:
        return L, ("TASK" if not deleted and L == task else False)
    if kind is UNORDERED:
        out = [UNORDERED]
        for c in L[1:]:
            nc, cur = delete_main(c, task, deleted)
            deleted = deleted or bool(cur)
            if cur == "TASK" or len(nc) <= 1:
                continue
            out.append(nc)
        return tuple(out), deleted
    if len(L) == 1:
        return L, deleted
    nc, cur = delete_main(L[1], task, deleted)
    deleted = deleted or bool(cur)
    if cur == "TASK" or len(nc) <= 1:
        return (ORDERED,) + L[2:], deleted
    if nc is L[1]:
        return L, deleted
    return (ORDERED, nc) + L[2:], deleted


def already_immediate(red) -> bool:
    kind = red[0]
    if kind is TASK:
        return red[1]
    if kind is ORDERED:
        return len(red) > 1 and already_immediate(red[1])
    return any(already_immediate(c) for c in red[1:])


def force_immediate(red) -> list:
    """SHOP3's force-immediate-reduction: the reductions with a first task made :immediate."""
    if already_immediate(red):
        return [red]
    kind = red[0]
    if kind is TASK:
        return [(TASK, True, red[2], red[3])]
    if kind is ORDERED:
        if len(red) == 1:
            return []
        return [(ORDERED, r) + red[2:] for r in force_immediate(red[1])]
    return [(UNORDERED,) + u for u in _force_unordered(red[1:], ())]


def _force_unordered(items, previous):
    if not items:
        return []
    out = [previous + (r,) + items[1:] for r in force_immediate(items[0])]
    return out + _force_unordered(items[1:], previous + (items[0],))


def build(template, env):
    """Instantiate a compiled task list template into a network node."""
    if type(template) is TaskT:
        return (TASK, template.imm, template.name, tuple(resolve(instantiate(a, env)) for a in template.args))
    return (template[0],) + tuple(build(c, env) for c in template[1:])


def task_leaves(node) -> list:
    if node[0] is TASK:
        return [node]
    out = []
    for c in node[1:]:
        out.extend(task_leaves(c))
    return out


# ---------------------------------------------------------------------------------------
# search nodes and plans


@dataclass(frozen=True, slots=True)
class Plan:
    steps: tuple          # ((name, arg, ...), ...) — !!INOP removed
    costs: tuple
    total_cost: object
    tree: tuple = ()      # decomposition events, see plan_tree()
    effects: tuple = ()   # StepEffects per step (with ``effects=True``), as step_effects() reports them


@dataclass(slots=True)
class Node:
    net: tuple
    top: list
    plan: object          # linked list (step, cost, prev) or None
    cost: object
    depth: int
    prots: tuple
    events: object        # linked list of decomposition events or None
    acc: object = None    # the caller's bound accumulator (see find_plans' ``extend``)


@dataclass(slots=True)
class SearchStats:
    expansions: int = 0
    depth_cutoffs: int = 0
    max_depth: int = 0
    plans: int = 0
    pruned: int = 0
    elapsed: float = 0.0
    stopped: str = ""     # "", "plan-limit", "time-limit"


def _unlink(plan) -> tuple[list, list, list]:
    steps, costs, effects = [], [], []
    while plan is not None:
        step, cost, plan, eff = plan
        if step[0] != INOP:
            steps.append(step)
            costs.append(cost)
            effects.append(eff)
    steps.reverse()
    costs.reverse()
    effects.reverse()
    return steps, costs, effects


def _events(ev) -> tuple:
    out = []
    while ev is not None:
        e, ev = ev
        out.append(e)
    out.reverse()
    return tuple(out)


class Planner:
    """One planning run: a program, a problem's state, and the choice-point stack."""

    def __init__(self, program: Program, problem: Problem, record_tree: bool = False, encoding: str = "indexed",
                 extend=None, acc0=None, record_effects: bool = False):
        self.extend = extend
        self.record_effects = record_effects
        self.program = program
        self.problem = problem
        self.state = STATE_ENCODINGS[encoding](_facts(problem))
        self.prover = Prover(self.state, program.axioms)
        self.trail = self.state.trail
        self.record_tree = record_tree
        self.stats = SearchStats()
        ctx = Ctx(problem.name)
        template = tasklist(problem.tasks, ctx, problem.loc, program.task_locs)
        net = build(template, new_env(ctx.nvars))
        self.root = Node(net, get_top(net), None, 0, 0, (), None, acc0)

    # -- the loop ------------------------------------------------------------------------
    def plans(self, depth_limit=DEFAULT_DEPTH_LIMIT, time_limit=None, plan_limit=None):
        start = time.perf_counter()
        deadline = start + time_limit if time_limit else None
        stats = self.stats
        undo = self.state.undo
        trail = self.trail
        root = self.root
        if not root.top:
            stats.plans += 1
            yield self._plan(root)
            return
        stack = [(self.expand(root), len(trail))]
        checks = 0
        try:
            while stack:
                it, mark = stack[-1]
                undo(mark)
                child = next(it, None)
                if child is None:
                    stack.pop()
                    continue
                stats.expansions += 1
                if deadline is not None:
                    checks += 1
                    if checks & 255 == 0 and time.perf_counter() > deadline:
                        stats.stopped = "time-limit"
                        return
                if not child.top:
                    stats.plans += 1
                    stats.elapsed = time.perf_counter() - start
                    yield self._plan(child)
                    if plan_limit is not None and stats.plans >= plan_limit:
                        stats.stopped = "plan-limit"
                        return
                    continue
                if child.depth >= depth_limit:
                    stats.depth_cutoffs += 1
                    continue
                if child.depth > stats.max_depth:
                    stats.max_depth = child.depth
                stack.append((self.expand(child), len(trail)))
        finally:
            stats.elapsed = time.perf_counter() - start
            undo(0)

    def _plan(self, node: Node) -> Plan:
        steps, costs, effects = _unlink(node.plan)
        total = 0
        for c in costs:
            total = total + c
        return Plan(tuple(steps), tuple(costs), total, _events(node.events) if self.record_tree else (),
                    tuple(effects) if self.record_effects else ())

    # -- expansions ----------------------------------------------------------------------
    def expand(self, node: Node):
        top = node.top
        for t in top:
            if t[1]:
                candidates = (t,)
                break
        else:
            candidates = top
        for task in candidates:
            name = task[2]
            if name.startswith("!"):
                yield from self.expand_primitive(node, task)
            else:
                yield from self.expand_method(node, task)

    def _missing(self, name: str, kind: str):
        loc = self.program.task_locs.get(name) or self.problem.loc
        raise PlanningError(f"task ({name.lower()} ...) has no {kind}", loc)

    def expand_primitive(self, node: Node, task):
        op = self.program.operators.get(task[2])
        if op is None:
            self._missing(task[2], "operator" if task[2].startswith("!") else "method or operator")
        envs = [] if self.record_effects else None
        mark = len(self.trail)
        r = self.apply_operator(op, task, node.prots, keep_env=envs)
        if r is None:
            return
        step, cost, prots = r
        eff = _effects_of(op, step, envs[0], self.trail, mark) if envs else None
        acc = node.acc
        if self.extend is not None:
            acc = self.extend(acc, step)
            if acc is None:   # the caller's bound says no completion of this plan can be better
                self.stats.pruned += 1
                return
        top1 = _remove_first(node.top, task) + find_next(task, node.net)[0]
        net1, _ = delete_main(node.net, task)
        events = (("P", task, step), node.events) if self.record_tree else None
        yield Node(net1, top1, (step, cost, node.plan, eff), node.cost + cost, node.depth + 1, prots, events, acc)

    def expand_method(self, node: Node, task):
        methods = self.program.methods.get(task[2])
        if not methods:
            if task[2] in self.program.operators:
                return
            self._missing(task[2], "method or operator")
        args = task[3]
        for m_index, m in enumerate(methods):
            if len(m.head) != len(args):
                raise PlanningError(f"task ({task[2].lower()} ...) has {len(args)} argument(s) but method "
                                    f"{m.name.lower()} takes {len(m.head)}", m.loc)
            env = new_env(m.nvars)
            mark = len(self.trail)
            if not self._unify_head(m.head, args, env):
                self.state.undo(mark)
                continue
            reductions = self.reductions(m, env)
            self.state.undo(mark)
            for label, red in reductions:
                self._unify_head(m.head, args, env)
                top1 = _remove_first(node.top, task) + get_top(red)
                net1, _ = replace_main(node.net, task, red)
                events = (("M", task, label, red, m_index), node.events) if self.record_tree else None
                yield Node(net1, top1, node.plan, node.cost, node.depth + 1, node.prots, events, node.acc)

    def _unify_head(self, head, args, env) -> bool:
        trail = self.trail
        for hp, a in zip(head, args):
            if not unify(instantiate(hp, env), a, trail):
                return False
        return True

    def reductions(self, m, env) -> list:
        prover = self.prover
        for br in m.branches:
            answers = prover.find(br.pre, env, False)
            if not answers:
                continue
            out, seen = [], set()
            for a in answers:
                mark = len(self.trail)
                prover.bind_answer(br.pre.qv, env, a)
                red = build(br.tail, env)
                self.state.undo(mark)
                for r in force_immediate(red):
                    key = (br.label, r)
                    try:
                        if key in seen:
                            continue
                        seen.add(key)
                    except TypeError:
                        pass
                    out.append((br.label, r))
            return out
        return []

    # -- operators -----------------------------------------------------------------------
    def apply_operator(self, op, task, prots, keep_env: list | None = None):
        args = task[3]
        if len(args) != len(op.head):
            raise PlanningError(f"task ({op.name.lower()} ...) has {len(args)} argument(s) but the operator "
                                f"takes {len(op.head)}", op.loc)
        env = new_env(op.nvars)
        trail, state, prover = self.trail, self.state, self.prover
        mark = len(trail)
        if not self._unify_head(op.head, args, env):
            state.undo(mark)
            return None
        if op.pre is not None:
            answers = prover.find(op.pre, env, True)
            if not answers:
                state.undo(mark)
                return None
            prover.bind_answer(op.pre.qv, env, answers[0])
        dels = self._effects(op.dels, env, op)
        adds = self._effects(op.adds, env, op)
        cost = self._cost(op, env)
        step = (op.name,) + tuple(resolve(instantiate(a, env)) for a in op.head)
        # deletions (protections in the delete list lift one count), additions, protection check
        prots1 = prots
        for d in dels:
            if d[0] == ":PROTECTION":
                prots1 = _del_protection(prots1, d[1])
            else:
                state.delete(d)
        for a in adds:
            if a[0] != ":PROTECTION":
                if has_var(a):
                    raise PlanningError(f"operator {op.name.lower()} would add the non-ground atom "
                                        f"{lisp.fmt(_show(a))}: a variable in its effects is unbound", op.loc)
                state.add(a)
        for p, _count in prots1:
            if not state.contains(p) and not self._provable(p):
                state.undo(mark)
                return None
        for a in adds:
            if a[0] == ":PROTECTION":
                p = a[1]
                if not state.contains(p) and not self._provable(p):
                    raise PlanningError(f"operator {op.name.lower()} adds a protection of {lisp.fmt(p)}, "
                                        f"which does not hold", op.loc)
                prots1 = _add_protection(prots1, p)
        if keep_env is not None:
            keep_env.append(env)
        return step, cost, prots1

    def _provable(self, atom) -> bool:
        g = Goal("ATOM", None, pred=atom[0], args=tuple(atom[1:]))
        return self.prover.holds((g,), [])

    def _effects(self, eff, env, op) -> list:
        """SHOP3's process-add-list: each item is pushed to the front of the list (shop-union)."""
        items = []
        if eff.var is not None:
            v = resolve(instantiate(eff.var, env))
            if type(v) is Var:
                raise PlanningError(f"operator {op.name.lower()}: effect variable {v.name} is unbound", op.loc)
            if v != ():
                if not isinstance(v, tuple) or not all(isinstance(a, tuple) and a for a in v):
                    raise PlanningError(f"operator {op.name.lower()}: effect list {lisp.fmt(v)} is not a list of atoms",
                                        op.loc)
                items = list(v)
        else:
            for it in eff.items:
                kind = it[0]
                if kind == "ATOM":
                    items.append(resolve(instantiate(it[1], env)))
                elif kind == "PROT":
                    items.append((":PROTECTION", resolve(instantiate(it[1], env))))
                else:
                    _, qv, goals, terms = it
                    for a in self.prover.sub(goals, env, qv, False):
                        mark = len(self.trail)
                        self.prover.bind_answer(qv, env, a)
                        for t in terms:
                            items.append(resolve(instantiate(t, env)))
                        self.state.undo(mark)
        out: list = []
        for a in items:
            if a in out:
                out.remove(a)
            out.insert(0, a)
        return out

    def _cost(self, op, env):
        if op.cost is None:
            return 1.0
        try:
            c = op.cost(env)
        except EvalError as e:
            raise PlanningError(f"cost of {op.name.lower()}: {e}", op.loc) from None
        if isinstance(c, (int, float)) and not isinstance(c, bool) or type(c).__name__ == "Fraction":
            return c
        return 1


def _show(x):
    if type(x) is Var:
        return x.name
    if type(x) is tuple:
        return tuple(_show(e) for e in x)
    return x


def _add_protection(prots, atom):
    out = list(prots)
    for j, (p, n) in enumerate(out):
        if p == atom:
            out[j] = (p, n + 1)
            return tuple(out)
    return tuple(out) + ((atom, 1),)


def _del_protection(prots, atom):
    out = list(prots)
    for j, (p, n) in enumerate(out):
        if p == atom:
            if n > 1:
                out[j] = (p, n - 1)
            else:
                del out[j]
            return tuple(out)
    return prots


def _facts(problem: Problem) -> list:
    return [value(f) for f in problem.state]


# ---------------------------------------------------------------------------------------
# public API


def find_plans(program_or_domain, problem: Problem, which: str = "all", plan_limit=None,
               depth_limit=None, time_limit=None, tree: bool = False, stats: SearchStats | None = None,
               encoding: str = "indexed", extend=None, acc0=None, effects: bool = False):
    """Generator of plans in SHOP3's order.  ``which="first"`` stops after the first plan.
    ``encoding`` picks the state representation ("indexed" or "plain"); plans are the same.

    Branch and bound: ``extend(acc, step)`` is called for every step as it is added to a partial
    plan, with the parent's accumulator (``acc0`` at the root); it returns the child's
    accumulator, or None to prune the partial plan and everything below it.  Plans are yielded
    as usual, so a caller can tighten its bound between plans.

    ``effects=True`` attaches each step's StepEffects to the plan as the search applies it (what
    ``step_effects`` would report by replaying), so plans sharing a prefix share its work."""
    program = program_or_domain if isinstance(program_or_domain, Program) else compile_domain(program_or_domain)
    if sys.getrecursionlimit() < PROOF_RECURSION_LIMIT:
        sys.setrecursionlimit(PROOF_RECURSION_LIMIT)
    planner = Planner(program, problem, record_tree=tree, encoding=encoding, extend=extend, acc0=acc0,
                      record_effects=effects)
    limit = 1 if which == "first" else plan_limit
    gen = planner.plans(depth_limit=depth_limit or DEFAULT_DEPTH_LIMIT, time_limit=time_limit, plan_limit=limit)
    try:
        yield from gen
    except RecursionError:
        raise PlanningError(f"a proof recursed deeper than {PROOF_RECURSION_LIMIT} calls (an axiom that never "
                            f"ends?)", problem.loc) from None
    finally:
        if which == "first" and planner.stats.stopped == "plan-limit":
            planner.stats.stopped = ""   # one plan was asked for: not a limit the user set
        if stats is not None:
            for f in SearchStats.__slots__:
                setattr(stats, f, getattr(planner.stats, f))


@dataclass(frozen=True, slots=True)
class StepEffects:
    """What one plan step read and changed, for the parallelizer.

    ``reads``: ground atoms its precondition matched; ``absent``: atoms or patterns (variables as
    ``"?"``) its precondition required to be absent, and patterns it read under a quantifier;
    ``adds``/``dels``: the ground atoms the step actually added/deleted in the replayed state."""

    step: tuple
    reads: frozenset
    absent: frozenset
    adds: frozenset
    dels: frozenset


def step_effects(program_or_domain, problem: Problem, steps) -> list[StepEffects]:
    """Replay ``steps`` from the problem's initial state and report each step's effects."""
    program = program_or_domain if isinstance(program_or_domain, Program) else compile_domain(program_or_domain)
    planner = Planner(program, problem)
    state = planner.state
    out, prots = [], ()
    for n, step in enumerate(steps):
        op = program.operators.get(step[0])
        if op is None:
            raise PlanningError(f"step {n + 1} ({step[0].lower()} ...) has no operator", problem.loc)
        envs: list = []
        before = len(state.trail)
        r = planner.apply_operator(op, (TASK, False, step[0], tuple(step[1:])), prots, keep_env=envs)
        if r is None:
            raise PlanningError(f"step {n + 1} ({lisp.fmt(step)}) is not applicable when the plan is replayed",
                                problem.loc)
        prots = r[2]
        out.append(_effects_of(op, r[0], envs[0], state.trail, before))
    return out


def _effects_of(op, step, env, trail, mark) -> StepEffects:
    """A step's effects: its precondition's atoms under the bindings, the trail's changes since mark."""
    changes = [e for e in trail[mark:] if type(e) is tuple]
    reads: set = set()
    absent: set = set()
    if op.pre is not None:
        _collect_reads(op.pre.goals, env, reads, absent, False)
    return StepEffects(step, frozenset(reads), frozenset(absent),
                       frozenset(a for sign, a in changes if sign == "+"),
                       frozenset(a for sign, a in changes if sign == "-"))


def _pattern(x):
    x = resolve(x)
    if type(x) is Var:
        return "?"
    if type(x) is tuple:
        return tuple(_pattern(e) for e in x)
    return x


def _collect_reads(goals, env, reads: set, absent: set, negated: bool) -> None:
    for g in goals:
        kind = g.kind
        if kind == "ATOM":
            atom = (g.pred,) + tuple(_pattern(instantiate(a, env)) for a in g.args)
            ground = "?" not in _flat(atom)
            if negated or not ground:
                absent.add(atom)
            else:
                reads.add(atom)
        elif kind == "NOT":
            _collect_reads(g.sub[0], env, reads, absent, not negated)
        elif kind in ("AND", "OR", "IMPLY", "FORALL", "EXISTS", "SETOF", "BAGOF"):
            for sub in g.sub:
                _collect_reads(sub, env, reads, absent, negated)


def _flat(x):
    if type(x) is tuple:
        for e in x:
            yield from _flat(e)
    else:
        yield x


def plan_tree(plan: Plan, problem_top: list | None = None) -> list:
    """The decomposition tree of a plan (requires ``tree=True``): nested dicts
    ``{"task": [...], "method": NAME, "branch": LABEL, "children": [...]}`` / ``{"step": i}``."""
    nodes: dict[int, dict] = {}
    order: list = []
    step_index = 0
    children_of: dict[int, list] = {}
    for e in plan.tree:
        if e[0] == "M":
            _, task, label, red, m_index = e
            node = nodes.setdefault(id(task), {"task": task_json(task)})
            node["method"] = task[2]
            node["method_index"] = m_index   # which of the task's :method forms, in file order
            node["branch"] = label
            kids = []
            for leaf in task_leaves(red):
                kid = nodes.setdefault(id(leaf), {"task": task_json(leaf)})
                kids.append(kid)
            node["children"] = kids
            children_of[id(task)] = kids
            order.append(node)
        else:
            _, task, step = e
            node = nodes.setdefault(id(task), {"task": task_json(task)})
            if step[0] != INOP:
                node["step"] = step_index
                step_index += 1
            else:
                node["step"] = None
            order.append(node)
    child_ids = {id(k) for kids in children_of.values() for k in kids}
    roots = [n for n in order if id(n) not in child_ids]
    return roots


def task_json(task):
    return [task[2]] + [to_json(a) for a in task[3]]


def to_json(x):
    """Runtime value → JSON in the conformance files' form."""
    from fractions import Fraction
    if isinstance(x, tuple):
        return "NIL" if not x else [to_json(e) for e in x]
    if isinstance(x, Fraction):
        return f"{x.numerator}/{x.denominator}"
    if type(x) is Var:
        return x.name
    if isinstance(x, float):
        return lisp.single(x)
    return x


def step_json(step) -> list:
    return [step[0]] + [to_json(a) for a in step[1:]]


def cost_json(c):
    from fractions import Fraction
    if isinstance(c, Fraction):
        return f"{c.numerator}/{c.denominator}"
    if isinstance(c, float):
        return lisp.single(c)
    return c

