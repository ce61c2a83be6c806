"""A plan in the IPC 2020 HTN track's format, with its decomposition (docs/hddl.md).

::

    ==>
    0 drive truck-0 city-loc-0 city-loc-1       one line per action: id, name, arguments
    root 2                                      the ids of the problem's tasks
    2 deliver package-0 city-loc-1 -> m-deliver 3 0 ...   one line per method application
    <==

Actions are numbered from 0 in plan order, compound tasks after them.  Names are printed as the
files spell them (``spell``: the reader folds them to upper case; the IPC's verifier compares
them as written).  SHOP's ``!!INOP`` (an empty task list) is left out, and so are the tasks
plev adds to an HDDL problem (the root of an :htn with parameters: its subtasks are the root;
the :goal's check).  A SHOP2 plan prints the same way: its methods are named by their branch
labels, its operators without the ``!``.
"""

from __future__ import annotations

from collections.abc import Callable

from plev_cli.shop2.compiler import INOP
from plev_cli.shop2.hddl import GOAL_TASK, ROOT_TASK
from plev_cli.shop2.plans import Decomposed, Done, Plan
from plev_cli.shop2.tasks import Task, task_leaves

Spell = Callable[[str, bool], str]   # (name, is it an object?) → as the files write it


def _name(symbol: object, spell: Spell) -> str:
    text = str(symbol)
    while text.startswith("!"):
        text = text[1:]
    return spell(text, False)


def _lower(name: str, is_object: bool) -> str:
    return name.lower()


def _words(task: Task | tuple[object, ...], spell: Spell) -> str:
    name, args = (task.name, task.args) if isinstance(task, Task) else (task[0], task[1:])
    return " ".join([_name(name, spell)] + [spell(str(a), True) for a in args])


def ipc_lines(plan: Plan, spell: Spell = _lower) -> list[str]:
    """The plan (with its tree: ``SearchOptions.tree``) in the IPC 2020 format, one line each."""
    if plan.steps and not plan.tree:
        raise ValueError("the IPC format needs the plan's decomposition (search with tree=True)")
    ids: dict[int, int] = {}
    actions: list[str] = []
    for event in plan.tree:
        if isinstance(event, Done) and event.step[0] != INOP:
            ids[id(event.task)] = len(actions)
            actions.append(f"{len(actions)} {_words(event.step, spell)}")
    methods: list[tuple[int, Decomposed]] = []
    children: set[int] = set()
    skipped: dict[int, list[Task]] = {}   # plev's own tasks: their subtasks stand in for them
    for event in plan.tree:
        if isinstance(event, Decomposed):
            leaves = [leaf for leaf in task_leaves(event.reduction) if leaf.name != INOP]
            children.update(id(leaf) for leaf in leaves)
            if event.task.name in (ROOT_TASK, GOAL_TASK):
                skipped[id(event.task)] = leaves
                continue
            ids.setdefault(id(event.task), len(ids))
            methods.append((ids[id(event.task)], event))
    tops = [event.task for event in plan.tree if id(event.task) not in children]
    roots: list[int] = []
    for task in dict.fromkeys(tops):
        for leaf in skipped.get(id(task), [task]):
            if id(leaf) in ids:
                roots.append(ids[id(leaf)])
    lines = ["==>", *actions, "root " + " ".join(str(r) for r in roots)]
    for number, event in methods:
        kids = [str(ids[id(leaf)]) for leaf in task_leaves(event.reduction) if id(leaf) in ids]
        lines.append(f"{number} {_words(event.task, spell)} -> {_name(event.label, spell)}"
                     + "".join(" " + k for k in kids))
    lines.append("<==")
    return [line.rstrip() for line in lines]
