"""A plan's decomposition tree in SHOP3's form (``find-plans :plan-tree t``), as JSON.

SHOP3 returns one forest per plan.  A *complex node* is a compound task with the method that
reduced it and its children; a *primitive node* is an operator step with its cost and its position
in the plan (from 0); ``!!INOP`` steps are left out, and a task without children has no method.

SHOP3 does not keep a tree per plan.  While it searches, it records in tables for the whole run
each subtask's parent (and the method branch that made it) at every reduction it tries, and for
each primitive task the operator step it was last done as, telling tasks apart by identity; when
the search ends it reads every plan's tree off those tables.  So a node's children are the
subtasks of *every* reduction of that task tried anywhere in the search, in the order they were
made, keeping the compound ones and those primitive ones last done as a step of this plan; the
method shown is the one that made the first child; the roots are the compound tasks without a
parent that the plan's steps lead up to, in the order the steps reach them.  Where the search
tried one task several ways, the tree carries the other ways' compound subtasks (with no children
when they were never reduced), and a step done again on a later path is missing from the earlier
plan's tree.  :class:`TreeLog` keeps the same tables from the search's events
(``SearchOptions.record``) and :meth:`TreeLog.forest` reads a plan's tree off them, so the trees are
SHOP3's.

Which subtasks are "the same task" follows from how SHOP3 builds a reduction: it substitutes the
method's task list, sharing every part the substitution leaves unchanged.  A subtask written without
variables or with only the method head's variables is one task in all the reductions of one attempt
of the method on one node (SHOP3 copies the method for each attempt); one with the precondition's
variables is new in each reduction, and so is the first subtask, which SHOP3 copies to make it
immediate.
"""

from __future__ import annotations

from typing import Union

from plev_cli.records import Frozen, Record, setfield
from plev_cli.shop2.compiler import INOP, CMethod, Program, TaskT
from plev_cli.shop2.plans import Decomposed, Done, Event, Events, Plan, cost_json, step_json, task_json
from plev_cli.shop2.tasks import Task, task_leaves
from plev_cli.shop2.terms import Compound, Slot

Json = dict[str, object]
Key = tuple[object, ...]   # a task's identity as SHOP3 has it (see the module's docstring)


class Step(Frozen):
    """A primitive node of one plan: the step's event and its position."""

    __slots__ = ("done", "position")
    done: Done
    position: int

    def __init__(self, done: Done, position: int) -> None:
        setfield(self, "done", done)
        setfield(self, "position", position)


Node = Union[Key, Step]

__all__ = ["Json", "TreeLog"]


class TreeLog(Record):
    """SHOP3's tables of one planning run: each subtask's parent and the reduction that made it (in
    the order first recorded), and each primitive task's latest step."""

    __slots__ = ("program", "parents", "last_done", "tasks", "_alias", "_calls", "_runs", "_kids")
    program: Program
    parents: dict[Key, tuple[Key, Decomposed]]
    last_done: dict[Key, Done]
    tasks: dict[Key, Task]          # a task of each identity
    _alias: dict[int, tuple[Task, Key]]   # id(task) -> (task, identity)
    _calls: dict[tuple[int, int, int], tuple[Events, int]]
    _runs: int
    _kids: dict[Key, list[Key]] | None

    def __init__(self, program: Program, parents: dict[Key, tuple[Key, Decomposed]] | None = None,
                 last_done: dict[Key, Done] | None = None, tasks: dict[Key, Task] | None = None,
                 _alias: dict[int, tuple[Task, Key]] | None = None,
                 _calls: dict[tuple[int, int, int], tuple[Events, int]] | None = None, _runs: int = 0,
                 _kids: dict[Key, list[Key]] | None = None) -> None:
        self.program = program
        self.parents = dict() if parents is None else parents
        self.last_done = dict() if last_done is None else last_done
        self.tasks = dict() if tasks is None else tasks
        self._alias = dict() if _alias is None else _alias
        self._calls = dict() if _calls is None else _calls
        self._runs = _runs
        self._kids = _kids

    def new_run(self) -> None:
        """A search begins (iterative deepening searches again: new attempts at the root)."""
        self._runs += 1

    def record(self, event: Event, at: Events) -> None:
        """One event of the search (``SearchOptions.record``), made at a node with events ``at``."""
        self._kids = None
        if isinstance(event, Done):
            self.last_done[self._key(event.task)] = event
            return
        parent = self._key(event.task)
        leaves = task_leaves(event.reduction)
        for sub, key in zip(leaves, self._made(event, leaves, at)):
            self._alias[id(sub)] = (sub, key)
            self.tasks.setdefault(key, sub)
            self.parents[key] = (parent, event)

    def _key(self, task: Task) -> Key:
        known = self._alias.get(id(task))
        if known is not None:
            return known[1]
        key: Key = ("task", id(task))
        self._alias[id(task)] = (task, key)
        self.tasks.setdefault(key, task)
        return key

    def _made(self, event: Decomposed, leaves: list[Task], at: Events) -> list[Key]:
        """The identities of a reduction's subtasks."""
        method = self.program.methods[event.task.name][event.method_index]
        branch = next((b for b in method.branches if b.label == event.label), None)
        templates = [] if branch is None else _template_leaves(branch.tail)
        if len(templates) != len(leaves) or any(t.name != leaf.name for t, leaf in zip(templates, leaves)):
            return [("task", id(leaf)) for leaf in leaves]
        head = _slots(method.head)
        call = self._call(at, event)
        out: list[Key] = []
        for template, leaf in zip(templates, leaves):
            slots = _slots(template.args)
            if leaf.immediate and not template.imm:
                out.append(("task", id(leaf)))          # copied to be immediate
            elif slots <= head:
                out.append(("attempt", call, id(template)))
            else:
                out.append(("task", id(leaf)))
        return out

    def _call(self, at: Events, event: Decomposed) -> int:
        """A number for one attempt of a method on one node."""
        where = id(at) if at is not None else -self._runs
        key = (where, id(event.task), event.method_index)
        known = self._calls.get(key)
        if known is None or known[0] is not at:
            known = (at, len(self._calls))
            self._calls[key] = known
        return known[1]

    def forest(self, plan: Plan) -> list[Json]:
        """SHOP3's tree of ``plan`` (found in this run, with its decomposition events)."""
        steps = [e for e in plan.tree if isinstance(e, Done) and e.step[0] != INOP]
        nodes: list[Node] = [Step(done, k) for k, done in enumerate(steps)]
        by_done = {id(n.done): n for n in nodes if isinstance(n, Step)}
        return [self._subtree(root, plan, by_done) for root in self._roots(nodes)]

    def _parent(self, node: Node) -> Key | None:
        entry = self.parents.get(self._key(node.done.task) if isinstance(node, Step) else node)
        return None if entry is None else entry[0]

    def _roots(self, nodes: list[Node]) -> list[Key]:
        """SHOP3's ``plan-tree-nodes``: the steps and their ancestors, each once, in the order the
        steps reach them; the compound ones without a parent."""
        order = list(nodes)
        while True:
            grown: dict[object, Node] = {}
            for node in order:
                grown.setdefault(id(node) if isinstance(node, Step) else node, node)
                up = self._parent(node)
                if up is not None:
                    grown.setdefault(up, up)
            if len(grown) == len(order):   # nothing new: every parent is in the list already
                return [n for n in order if not isinstance(n, Step) and self._parent(n) is None]
            order = list(grown.values())

    def _children(self, key: Key) -> list[Key]:
        if self._kids is None:
            kids: dict[Key, list[Key]] = {}
            for sub, (parent, _) in self.parents.items():
                kids.setdefault(parent, []).append(sub)
            self._kids = kids
        return self._kids.get(key, [])

    def _subtree(self, key: Key, plan: Plan, by_done: dict[int, Step]) -> Json:
        children: list[tuple[Key, Json]] = []
        for sub in self._children(key):
            task = self.tasks[sub]
            if task.name == INOP:
                continue
            if task.name.startswith("!"):
                done = self.last_done.get(sub)
                step = None if done is None else by_done.get(id(done))
                if step is not None:
                    children.append((sub, {"cost": cost_json(plan.costs[step.position]),
                                           "step": step_json(step.done.step), "position": step.position}))
            else:
                children.append((sub, self._subtree(sub, plan, by_done)))
        method = self._method(self.parents[children[0][0]][1]) if children else None
        return {"task": task_json(self.tasks[key]), "method": method, "children": [json for _, json in children]}

    def _method(self, event: Decomposed) -> Json:
        """Which method and branch made a subtask; ``label`` the branch's name, None when unnamed."""
        method: CMethod = self.program.methods[event.task.name][event.method_index]
        labels = [branch.label for branch in method.branches]
        branch = labels.index(event.label) if event.label in labels else None
        named = branch is None or event.label != f"{method.name}-BRANCH-{branch}"
        return {"label": event.label if named else None, "method_index": event.method_index,
                "branch_index": branch}


def _template_leaves(template: object) -> list[TaskT]:
    """A compiled task list's tasks, in written order (as :func:`tasks.build` makes them)."""
    if isinstance(template, TaskT):
        return [template]
    if not isinstance(template, tuple):
        return []
    out: list[TaskT] = []
    for child in template[1:]:
        if isinstance(child, (TaskT, tuple)):
            out.extend(_template_leaves(child))
    return out


def _slots(args: object) -> set[int]:
    """The variable slots a compiled term uses."""
    out: set[int] = set()
    todo = [args]
    while todo:
        x = todo.pop()
        if type(x) is Slot:
            out.add(x.i)
        elif type(x) is Compound:
            todo.extend(x.items)
            todo.append(x.tail)
        elif type(x) is tuple:
            todo.extend(x)
    return out
