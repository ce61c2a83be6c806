"""Plans as the search yields them, their decomposition trees, and their JSON form.

A plan's steps exclude SHOP3's ``!!INOP``; costs are per step.  With ``tree``, a plan carries
the decomposition events of its search path (``Decomposed``/``Done``), which ``plan_tree``
turns into nested dicts.  JSON values follow the conformance files' form.
"""

from __future__ import annotations

from fractions import Fraction
from typing import NamedTuple, Union

from plev_cli.records import Frozen, setfield
from plev_cli.shop2.compiler import INOP
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.reader import LispChar
from plev_cli.shop2.tasks import Network, Task, task_leaves
from plev_cli.shop2.terms import Var

Step = tuple[object, ...]   # a ground step (name arg...), e.g. ("!OPEN", "DOOR1")
Cost = Union[int, float, Fraction]   # a step's cost, and a plan's


class Decomposed(NamedTuple):
    """A compound task reduced by a method's branch (``method_index``: which :method form)."""

    task: Task
    label: str
    reduction: Network
    method_index: int


class Done(NamedTuple):
    """A primitive task done as a plan step."""

    task: Task
    step: Step


Event = Union[Decomposed, Done]
Events = Union[tuple[Event, "Events"], None]   # a linked list (event, earlier events) of a search path


class Plan(Frozen):
    """One plan: its steps ((name, arg, ...), ...), their costs, and what was asked for."""

    __slots__ = ("steps", "costs", "total_cost", "tree", "effects")
    steps: tuple[Step, ...]
    costs: tuple[Cost, ...]
    total_cost: Cost
    tree: tuple[Event, ...]      # decomposition events, see plan_tree()
    effects: tuple[object, ...]  # StepEffects per step (with ``effects``), as step_effects() reports them

    def __init__(self, steps: tuple[Step, ...], costs: tuple[Cost, ...], total_cost: Cost, tree: tuple[Event, ...] = (),
                 effects: tuple[object, ...] = ()) -> None:
        setfield(self, "steps", steps)
        setfield(self, "costs", costs)
        setfield(self, "total_cost", total_cost)
        setfield(self, "tree", tree)
        setfield(self, "effects", effects)

    @property
    def n_steps(self) -> int:
        """How many steps the plan has (``len(steps)``, as ``PlanResult.n_steps``)."""
        return len(self.steps)


class Link(NamedTuple):
    """One step of a partial plan, linked to the steps before it (shared between plans)."""

    step: Step
    cost: Cost
    before: Link | None
    effects: object   # the step's StepEffects (with ``SearchOptions.effects``), else None


def unlink(last: Link | None, tree: tuple[Event, ...], with_effects: bool) -> Plan:
    """The plan whose last step is ``last``, without ``!!INOP`` steps."""
    steps: list[Step] = []
    costs: list[Cost] = []
    effects: list[object] = []
    while last is not None:
        if last.step[0] != INOP:
            steps.append(last.step)
            costs.append(last.cost)
            effects.append(last.effects)
        last = last.before
    steps.reverse()
    costs.reverse()
    effects.reverse()
    total: Cost = 0
    for cost in costs:
        total = total + cost
    return Plan(tuple(steps), tuple(costs), total, tree, tuple(effects) if with_effects else ())


def events(chain: Events) -> tuple[Event, ...]:
    """A linked list (event, earlier) of decomposition events, oldest first."""
    out: list[Event] = []
    while chain is not None:
        event, chain = chain
        out.append(event)
    out.reverse()
    return tuple(out)


def plan_tree(plan: Plan) -> list[dict[str, object]]:
    """The decomposition tree of a plan (requires ``tree``): nested dicts
    ``{"task": [...], "method": NAME, "branch": LABEL, "children": [...]}`` / ``{"step": i}``."""
    nodes: dict[int, dict[str, object]] = {}
    order: list[dict[str, object]] = []
    child_ids: set[int] = set()
    step_index = 0
    for event in plan.tree:
        node = nodes.setdefault(id(event.task), {"task": task_json(event.task)})
        if isinstance(event, Decomposed):
            node["method"] = event.task.name
            node["method_index"] = event.method_index   # which of the task's :method forms, in file order
            node["branch"] = event.label
            kids = [nodes.setdefault(id(leaf), {"task": task_json(leaf)}) for leaf in task_leaves(event.reduction)]
            node["children"] = kids
            child_ids.update(id(kid) for kid in kids)
        elif event.step[0] != INOP:
            node["step"] = step_index
            step_index += 1
        else:
            node["step"] = None
        order.append(node)
    return [node for node in order if id(node) not in child_ids]


def task_json(task: Task) -> list[object]:
    return [task.name] + [to_json(a) for a in task.args]


def to_json(x: object) -> object:
    """Runtime value → JSON in the conformance files' form."""
    if isinstance(x, tuple):
        return "NIL" if not x else [to_json(e) for e in x]
    if isinstance(x, Fraction):
        return f"{x.numerator}/{x.denominator}"
    if type(x) is Var:
        return x.name
    if isinstance(x, float):
        return lisp.single(x)
    if type(x) is LispChar:   # as the oracle's dump writes an atom other than a symbol or number: princ'd
        return x.char
    return x


def step_json(step: Step) -> list[object]:
    return [step[0]] + [to_json(a) for a in step[1:]]


def cost_json(cost: object) -> object:
    if isinstance(cost, Fraction):
        return f"{cost.numerator}/{cost.denominator}"
    if isinstance(cost, float):
        return lisp.single(cost)
    return cost
