"""``plev show``: one plan inside out — its decomposition tree (rich), its listing, its schedule, and where
every duration came from; and the same as JSON.

Tree: each task reduced by a method shows ``method #k`` (which of the task's :method forms, from 1 in file
order), the branch whose precondition held, and the method's file:line; each primitive task shows its step
number and duration with its source.  ``!!INOP`` (SHOP2's no-op) is left out; other internal operators are
shown dimmed.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

from rich.console import ConsoleRenderable
from rich.text import Text
from rich.tree import Tree

from plev_cli.analysis.decomposition import TreeNode
from plev_cli.analysis.gantt import lanes_of
from plev_cli.analysis.views import action_text, plan_label, plan_number, plan_starts
from plev_cli.evaluator.parallel.schedule import to_json
from plev_cli.render.fitted import FittedTable
from plev_cli.render.json import plan_fields

NO_OP = "(!!INOP)"
SOURCES = {"csv": "from the durations CSV", "store": "from the TXX experience store",
           "estimate": "estimated from the world",
           "unknown": "unknown (costed 0)"}


def _where(path: str | None) -> str:
    """A method's file:line, the file by its name only (the domain file, as a rule)."""
    return "" if path is None else os.path.basename(path)


def _label(node: TreeNode, plan: Any) -> Text:
    if node.method is not None:
        text = Text(node.task, style="bold")
        text.append(f"  method #{node.method}, branch {node.branch}", style="cyan")
        if node.where:
            text.append(f"  {_where(node.where)}", style="dim")
        return text
    if node.step is None or node.internal:
        return Text(f"{node.task}  (internal operator)", style="dim")
    a = plan.actions[node.step]
    text = Text(f"{node.step + 1} ", style="bold green")
    text.append(node.task)
    text.append(f"  {a.duration:.2f} s [{a.source}]", style="yellow" if a.known else "red")
    return text


def _grow(branch: Tree, nodes: Sequence[TreeNode], plan: Any) -> None:
    for node in nodes:
        if node.method is None and node.task == NO_OP:
            continue
        _grow(branch.add(_label(node, plan)), node.children, plan)


def decomposition_tree(problem: str, plan: Any, roots: Sequence[TreeNode]) -> Tree:
    """The plan's decomposition as a rich Tree, rooted at the problem."""
    tree = Tree(Text(f"{problem}: plan {plan_label(plan)}", style="bold"))
    _grow(tree, roots, plan)
    return tree


_SCHEDULE_COLUMNS = ("#", "start", "end", "holds", "duration", "source", "action")
_RIGHT = ("#", "start", "end", "duration")
_WRAPPED = ("holds", "action")  # wrapped at token boundaries: a symbol is never split


def schedule_table(plan: Any, mode: str, holds: Any, resources: Sequence[str]) -> ConsoleRenderable:
    """Step, start, end, resources held, duration and its source, action — in plan order; laid out for
    the width it is printed at (see :class:`FittedTable`)."""
    starts = plan_starts(plan, mode)
    title = f"Schedule ({mode}): {plan.parallel_in(mode):.1f} s parallel, {plan.sequential:.1f} s sequential"
    rows = []
    for i, (a, start) in enumerate(zip(plan.actions, starts)):
        lanes = lanes_of(holds((a.op, *a.args)), resources)
        held = "all" if len(lanes) == len(resources) > 1 else ", ".join(lanes)
        std = f" ± {a.std:.2f}" if a.std else ""
        rows.append((str(i + 1), f"{start:.2f}", f"{start + a.duration:.2f}", held, f"{a.duration:.2f}{std}",
                     a.source, action_text(a.op, a.args)))
    return FittedTable(title, _SCHEDULE_COLUMNS, rows, wrapped=_WRAPPED, right=_RIGHT)


def sources_note(plan: Any, inputs: dict[str, str]) -> str:
    """Where the durations came from: each source used, how many actions it gave, and the file behind it."""
    counts: dict[str, int] = {}
    for a in plan.actions:
        counts[a.source] = counts.get(a.source, 0) + 1
    parts = []
    for source in sorted(counts):
        where = f" {inputs[source]}" if source in inputs else ""
        parts.append(f"{counts[source]} {SOURCES.get(source, source)}{where} [{source}]")
    return "Durations: " + "; ".join(parts)


def _tree_json(node: TreeNode) -> dict:
    if node.method is not None:
        return {"task": node.task, "method": node.method, "branch": node.branch, "where": node.where,
                "children": [_tree_json(k) for k in node.children]}
    return {"task": node.task, "step": None if node.step is None else node.step + 1, "internal": node.internal}


def show_json(problem: str, plan: Any, mode: str, roots: Sequence[TreeNode]) -> dict:
    """The plan as JSON: number, durations with sources, schedule (nested lists, starts), decomposition tree."""
    starts = plan_starts(plan, mode)
    return {"problem": problem, "plan": plan_number(plan), **plan_fields(plan), "schedule_mode": mode,
            "actions": [{"step": i + 1, "op": a.op, "args": list(a.args), "duration": a.duration, "std": a.std,
                         "source": a.source, "start": s} for i, (a, s) in enumerate(zip(plan.actions, starts))],
            "schedule": to_json(plan.schedule), "tree": [_tree_json(r) for r in roots]}
