"""HDDL 1.0 (the IPC 2020 fragment) read into the one model: domains, problems (docs/hddl.md).

A file whose first form is ``(define (domain NAME) ...)`` or ``(define (problem NAME) ...)`` is
HDDL.  Its items become the model's SHOP2 forms, with the PDDL parts read by the code of
:mod:`plev_cli.shop2.pddl` that reads SHOP3's pddl-domain:

- ``:types`` (``either`` included: ``(either a b)`` is a type of its own, the supertype of a and
  b), ``:constants``, ``:predicates``, ``:requirements``.  Types are facts: an object ``k - t``
  is the fact ``(t k)`` and one fact for each supertype of t, ``object`` included.
- ``(:action a :parameters ... :precondition ... :effect ...)``: the operator ``(!a ...)``
  (:func:`pddl.action_parts`), each parameter's type a precondition that fails, not an error.
- ``(:task t :parameters ...)``: declares t's arity.
- ``(:method m :parameters ... :task (t ...) [:precondition P] [:constraints C]
  :ordered-subtasks ... | :subtasks ... [:ordering ...])`` (``:tasks``/``:ordered-tasks`` are
  synonyms): a SHOP2 method of t with one branch labelled m.  Its precondition is P and C's
  conjuncts in order, each parameter's type checked once it is bound; a parameter that no
  positive literal binds is bound by its type's facts before the first literal that needs it
  (a negation, a quantifier, ``or``, ``imply``), else at the end.  ``:subtasks`` with
  ``:ordering`` must be totally ordered: they are sorted, and a real partial order is an error.
- A problem's ``:objects``, ``:init``, ``:htn`` (its subtasks as the problem's ordered task list,
  its ``:parameters`` those of a root method) and ``:goal`` (checked on the final state: a last
  task whose one method has the goal as its precondition).

Names are case-insensitive (the reader folds them to upper case).  :func:`prepare` joins a
problem to its domain (the type facts, which tasks are actions); the loader calls it.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

from plev_cli.errors import DomainError, Loc
from plev_cli.shop2 import pddl
from plev_cli.shop2.items import parse_axiom
from plev_cli.shop2.reader import NIL, LispString, SList
from plev_cli.shop2.syntax import Axiom, Branch, Domain, Method, Operator, Problem

DEFINE = "DEFINE"
ROOT_TASK = sys.intern("__HDDL-ROOT__")   # the problem's :htn when it has parameters
GOAL_TASK = sys.intern("__HDDL-GOAL__")   # the problem's :goal, checked after its tasks
INTERNAL_TASKS = frozenset((ROOT_TASK, GOAL_TASK))
SUBTASK_KEYS = {":ORDERED-SUBTASKS": True, ":ORDERED-TASKS": True, ":SUBTASKS": False, ":TASKS": False}
METHOD_KEYS = (":PARAMETERS", ":TASK", ":PRECONDITION", ":CONSTRAINTS", ":ORDERING") + tuple(SUBTASK_KEYS)
HTN_KEYS = (":PARAMETERS", ":ORDERING", ":CONSTRAINTS") + tuple(SUBTASK_KEYS)
SPECIAL = frozenset(("NOT", "OR", "IMPLY", "FORALL", "EXISTS", "AND", "WHEN"))


def is_hddl(forms: SList) -> bool:
    """Is this file HDDL: its first form ``(define (domain|problem NAME) ...)``?"""
    first = forms[0] if forms else None
    return isinstance(first, SList) and len(first) >= 2 and first[0] == DEFINE and isinstance(first[1], SList) \
        and len(first[1]) == 2 and first[1][0] in ("DOMAIN", "PROBLEM")


def _sl(items: list[object], loc: Loc) -> SList:
    return SList(items, loc, [loc] * len(items))


def _name(x: object, loc: Loc, what: str) -> str:
    if not isinstance(x, str) or isinstance(x, LispString) or x.startswith("?") or x.startswith(":"):
        raise DomainError(f"{what}: expected a name, got {x!r}", loc)
    return x


def _keys(item: SList, start: int, allowed: tuple[str, ...], what: str) -> dict[str, tuple[object, Loc]]:
    """``:key value`` pairs from ``item[start:]``, each key once and one of ``allowed``."""
    keys: dict[str, tuple[object, Loc]] = {}
    i = start
    while i < len(item):
        key = item[i]
        if key not in allowed:
            raise DomainError(f"{what}: unexpected {key!r} (expected one of {' '.join(k.lower() for k in allowed)})",
                              item.item_loc(i))
        if i + 1 >= len(item):
            raise DomainError(f"{what}: {str(key).lower()} needs a value", item.item_loc(i))
        if key in keys:
            raise DomainError(f"{what}: {str(key).lower()} given twice", item.item_loc(i))
        keys[str(key)] = (item[i + 1], item.item_loc(i + 1))
        i += 2
    return keys


# ---------------------------------------------------------------------------------------
# types


class HddlTypes(pddl.PddlTypes):
    """The type hierarchy of an HDDL domain: each type's parents, ``either`` types included."""

    def __init__(self) -> None:
        super().__init__()
        self.parents: dict[str, list[str]] = {pddl.OBJECT: []}

    def either(self, form: SList, loc: Loc) -> str:   # PddlTypes has None: (either ...) refused
        members = [_name(x, loc, "either") for x in form[1:]]
        if not members:
            raise DomainError("(either) needs at least one type", loc)
        name = sys.intern("(EITHER " + " ".join(sorted(set(members))) + ")")
        if name not in self.names:
            self.names.add(name)
            self.parents.setdefault(name, []).append(pddl.OBJECT)
            for member in members:
                self.parents.setdefault(member, [])
                if name not in self.parents[member]:
                    self.parents[member].append(name)
        return name

    def declare(self, item: SList, loc: Loc) -> None:
        pairs = pddl.typed_list(_sl(list(item[1:]), loc), loc, ":types", self.either)
        for name, parent in pairs:
            kind = _name(name, loc, ":types")
            self.names.add(kind)
            self.names.add(parent)
            self.parents.setdefault(parent, [] if parent == pddl.OBJECT else [pddl.OBJECT])
            own = self.parents.setdefault(kind, [])
            if parent not in own and parent != kind:
                own.append(parent)

    def with_supertypes(self, kind: str) -> list[str]:
        """``kind`` and every type above it (``object`` last of all)."""
        out: list[str] = []
        todo = [kind]
        while todo:
            t = todo.pop(0)
            if t in out:
                continue
            out.append(t)
            todo.extend(self.parents.get(t, [pddl.OBJECT] if t != pddl.OBJECT else []))
        if pddl.OBJECT in out:
            out.remove(pddl.OBJECT)
        return out + [pddl.OBJECT]

    def facts(self, name: object, kind: str, loc: Loc) -> list[SList]:
        return [_sl([t, name], loc) for t in self.with_supertypes(kind)]


# ---------------------------------------------------------------------------------------
# domains


class _DomainParts:
    """What reading a domain's items collects: its types, action and task names, action items.
    A plain class: a dataclass would compile its methods from source at every start."""

    __slots__ = ("types", "actions", "tasks", "action_items")

    def __init__(self) -> None:
        self.types = HddlTypes()
        self.actions: set[str] = set()
        self.tasks: dict[str, int] = {}
        self.action_items: dict[str, SList] = {}


def read_domain(form: SList) -> Domain:
    """``(define (domain NAME) item ...)`` as a Domain."""
    name = _name(form[1][1], form[1].item_loc(1), "domain")
    items = [(item, form.item_loc(i + 2)) for i, item in enumerate(form[2:])]
    parts = _DomainParts()
    for item, loc in items:
        if not isinstance(item, SList) or not item or not isinstance(item[0], str):
            raise DomainError(f"domain item must be a list starting with a keyword, got {item!r}", loc)
    for item, loc in items:   # types first, then the names of actions and tasks: items may come in any order
        if item[0] == ":TYPES":
            parts.types.declare(item, loc)
    for item, loc in items:
        if item[0] == ":ACTION" and len(item) > 1:
            parts.actions.add(_name(item[1], item.item_loc(1), ":action"))
            parts.action_items[item[1]] = item
        elif item[0] == ":TASK":
            _declare_task(item, loc, parts)
    operators: dict[str, Operator] = {}
    methods: dict[str, list[Method]] = {}
    constants: list[SList] = []
    for item, loc in items:
        kind = item[0]
        if kind == ":ACTION":
            op_name, head, pre, dels, adds, cost = pddl.action_parts(item, parts.types, enforce=False)
            if op_name in operators:
                raise DomainError(f"action {op_name[1:].lower()} is defined twice", loc)
            operators[op_name] = Operator(op_name, head, pre, dels, adds, cost, item.loc, in_order=True)
        elif kind == ":METHOD":
            method = _method(item, loc, parts)
            methods.setdefault(method.name, []).append(method)
        elif kind == ":CONSTANTS":
            for const, ctype in pddl.typed_list(_sl(list(item[1:]), loc), loc, ":constants", parts.types.either):
                parts.types.check(ctype, loc, ":constants")
                constants.extend(parts.types.facts(const, ctype, loc))
        elif kind not in (":TYPES", ":TASK", ":REQUIREMENTS", ":PREDICATES", ":FUNCTIONS"):
            raise DomainError(f"unknown HDDL domain item {kind.lower()}", loc)
    for task in parts.tasks:
        if task in parts.actions:
            raise DomainError(f"{task.lower()} is both a task and an action", form.loc)
    axioms: dict[str, tuple[Axiom, ...]] = {"=": (parse_axiom(pddl.equality_axiom(form.loc)),)}
    return Domain(sys.intern(name), operators, {k: tuple(v) for k, v in methods.items()}, axioms, form.loc,
                  constants=tuple(constants), types=tuple((t, tuple(p)) for t, p in parts.types.parents.items()))


def _declare_task(item: SList, loc: Loc, parts: _DomainParts) -> None:
    if len(item) < 2:
        raise DomainError(":task needs a name", loc)
    task = _name(item[1], item.item_loc(1), ":task")
    keys = _keys(item, 2, (":PARAMETERS",), f"task {task.lower()}")
    params = pddl.typed_list(keys.get(":PARAMETERS", (NIL, loc))[0], loc, f"task {task.lower()}", parts.types.either)
    parts.tasks[task] = len(params)


def _vars_of(x: object) -> Iterator[str]:
    if isinstance(x, str) and x.startswith("?"):
        yield x
    elif isinstance(x, list):
        for e in x:
            yield from _vars_of(e)


def _conjuncts(x: object) -> list[object]:
    """A condition's conjuncts; a constraint ``(sortof ?v - t)`` is the type fact ``(t ?v)``."""
    if pddl.is_empty(x):
        return []
    if isinstance(x, SList) and x and x[0] == "AND":
        return [c for e in x[1:] for c in _conjuncts(e)]
    if isinstance(x, SList) and len(x) == 4 and x[0] == "SORTOF" and x[2] == "-":
        return [SList([x[3], x[1]], x.loc, [x.item_loc(3), x.item_loc(1)])]
    return [x]


def _method(item: SList, loc: Loc, parts: _DomainParts) -> Method:
    if len(item) < 2:
        raise DomainError(":method needs a name", loc)
    label = _name(item[1], item.item_loc(1), ":method")
    what = f"method {label.lower()}"
    keys = _keys(item, 2, METHOD_KEYS, what)
    types = parts.types
    params = pddl.typed_list(keys.get(":PARAMETERS", (NIL, loc))[0], loc, f"{what}: :parameters", types.either)
    for var, kind in params:
        if not isinstance(var, str) or not var.startswith("?"):
            raise DomainError(f"{what}: parameter {var!r} is not a variable", loc)
        types.check(kind, loc, what)
    if ":TASK" not in keys:
        raise DomainError(f"{what} has no :task", loc)
    head, hloc = keys[":TASK"]
    if not isinstance(head, SList) or not head or not isinstance(head[0], str):
        raise DomainError(f"{what}: :task must be a list (task arg ...)", hloc)
    task = head[0]
    if task not in parts.tasks:
        raise DomainError(f"{what}: task {str(task).lower()} is not declared with (:task ...)", hloc)
    if parts.tasks[task] != len(head) - 1:
        raise DomainError(f"{what}: task {task.lower()} takes {parts.tasks[task]} argument(s), here "
                          f"{len(head) - 1}", hloc)
    declared = {v for v, _ in params}
    for v in _vars_of(head):
        if v not in declared:
            raise DomainError(f"{what}: variable {v.lower()} of :task is not a parameter", hloc)
    subtasks = _subtasks(keys, loc, what)
    own = [c for key in (":PRECONDITION", ":CONSTRAINTS") for c in _conjuncts(keys.get(key, (NIL, loc))[0])]
    conditions = [pddl._quantifiers(c, ("FORALL", "EXISTS"), types, loc) for c in own + _pulled_up(subtasks, parts)]
    pre = _ordered_precondition(params, set(_vars_of(head)), conditions, types, loc)
    tail = _task_list(subtasks, parts, declared, what)
    head_sl = SList(list(head), head.loc or hloc, head.locs)
    return Method(sys.intern(task), head_sl, (Branch(sys.intern(label), pre, tail, item.loc or loc),), item.loc or loc)


def _pulled_up(subtasks: list[tuple[object, Loc]], parts: _DomainParts) -> list[object]:
    """The precondition of a method's first subtask when it is an action, in the method's variables
    (HyperTensioN's pullup): the action runs in the state the method's precondition is proved in
    (nothing comes between them in a total order), so a reduction whose first action cannot apply
    is cut before it is made, and the method's free parameters are bound by the action's literals
    instead of by their types.  The action's own variables are renamed apart."""
    if not subtasks:
        return []
    task, _ = subtasks[0]
    if not isinstance(task, SList) or not task or task[0] not in parts.action_items:
        return []
    item = parts.action_items[task[0]]
    keys = {str(item[i]): item[i + 1] for i in range(2, len(item) - 1, 2)}
    params = pddl.typed_list(keys.get(":PARAMETERS", NIL), item.loc, "action", parts.types.either)
    if len(params) != len(task) - 1:
        return []   # the arity error is reported where the subtask is read
    rename: dict[str, object] = {str(v): arg for (v, _), arg in zip(params, task[1:])}
    checks: list[object] = [_sl([kind, arg], task.loc) for (_, kind), arg in zip(params, task[1:])
                            if kind != pddl.OBJECT]
    return checks + _conjuncts(_renamed(keys.get(":PRECONDITION", NIL), rename, f"?__{task[0]}-"))


def _renamed(x: object, rename: dict[str, object], prefix: str) -> object:
    if isinstance(x, str) and x.startswith("?"):
        return rename.get(x, sys.intern(prefix + x[1:]))
    if isinstance(x, SList):
        return SList([_renamed(e, rename, prefix) for e in x], x.loc, x.locs, x.tail)
    return x


def _ordered_precondition(params: list[tuple[object, str]], bound: set[str], conditions: list[object],
                          types: HddlTypes, loc: Loc) -> SList:
    """The conjuncts with each parameter's type: checked first for the task's arguments, bound by
    the facts of the type before a conjunct that needs its variable bound, else after the
    positive literal that binds it (a check), the rest at the end."""
    kinds = {str(v): k for v, k in params}
    out: list[object] = []

    def typed(v: str) -> None:
        if v not in bound or kinds[v] != pddl.OBJECT:   # every object has the type object
            out.append(_sl([kinds[v], v], loc))
        bound.add(v)

    for v in list(kinds):
        if v in bound:
            typed(v)
    for c in conditions:
        free = [v for v in dict.fromkeys(_vars_of(c)) if v in kinds and v not in bound]
        special = isinstance(c, SList) and c and c[0] in SPECIAL
        if special:
            for v in free:
                typed(v)
            out.append(c)
        else:
            out.append(c)
            for v in free:
                typed(v)
    for v in kinds:
        if v not in bound:
            typed(v)
    return _sl(["AND", *out], loc)


def _subtasks(keys: dict[str, tuple[object, Loc]], loc: Loc, what: str) -> list[tuple[object, Loc]]:
    """The subtasks (task, location) of a method or :htn in their total order."""
    given = [k for k in SUBTASK_KEYS if k in keys]
    if len(given) > 1:
        raise DomainError(f"{what}: {' and '.join(k.lower() for k in given)} given together", loc)
    if not given:
        if ":ORDERING" in keys:
            raise DomainError(f"{what}: :ordering without subtasks", keys[":ORDERING"][1])
        return []
    body, bloc = keys[given[0]]
    entries: list[tuple[str | None, object, Loc]] = []
    for sub, sloc in _entries(body, bloc):
        if isinstance(sub, SList) and len(sub) == 2 and isinstance(sub[0], str) and isinstance(sub[1], SList):
            entries.append((sub[0], sub[1], sloc))    # (label (task args))
        else:
            entries.append((None, sub, sloc))
    ordered = SUBTASK_KEYS[given[0]]
    if ordered or len(entries) <= 1:
        if ordered and ":ORDERING" in keys and not pddl.is_empty(keys[":ORDERING"][0]):
            raise DomainError(f"{what}: :ordering beside {given[0].lower()}", keys[":ORDERING"][1])
        return [(t, sloc) for _, t, sloc in entries]
    return _sorted(entries, keys.get(":ORDERING"), bloc, what)


def _entries(body: object, loc: Loc) -> list[tuple[object, Loc]]:
    if pddl.is_empty(body):
        return []
    if not isinstance(body, SList):
        raise DomainError(f"expected a list of subtasks, got {body!r}", loc)
    if body and body[0] == "AND":
        return [(body[i], body.item_loc(i)) for i in range(1, len(body))]
    return [(body, loc)]


def _sorted(entries: list[tuple[str | None, object, Loc]], ordering: tuple[object, Loc] | None, loc: Loc,
            what: str) -> list[tuple[object, Loc]]:
    """Subtasks sorted by ``(< a b)`` constraints, which must order them totally."""
    labels: dict[str, int] = {}
    for label, _, sloc in entries:
        if label is None:
            raise DomainError(f"{what}: unordered subtasks need labels (label (task ...)) and an :ordering", sloc)
        if label in labels:
            raise DomainError(f"{what}: subtask label {label.lower()} used twice", sloc)
        labels[label] = len(labels)
    before: dict[str, set[str]] = {label: set() for label in labels}
    oform, oloc = ordering if ordering is not None else (NIL, loc)
    for c, cloc in _entries(oform, oloc):
        if not (isinstance(c, SList) and len(c) == 3 and c[0] in ("<", ">") and c[1] in labels and c[2] in labels):
            raise DomainError(f"{what}: an ordering constraint is (< label label) over the subtasks' labels, got "
                              f"{c!r}", cloc)
        a, b = (c[1], c[2]) if c[0] == "<" else (c[2], c[1])
        before[b].add(a)
    out: list[tuple[object, Loc]] = []
    done: set[str] = set()
    while len(done) < len(labels):
        ready = [label for label in labels if label not in done and before[label] <= done]
        if len(ready) != 1:
            why = "a cycle" if not ready else f"no order between {' and '.join(r.lower() for r in ready)}"
            raise DomainError(f"{what}: the subtasks are not totally ordered ({why}); plev plans totally ordered "
                              f"HDDL only", oloc)
        done.add(ready[0])
        _, task, sloc = entries[labels[ready[0]]]
        out.append((task, sloc))
    return out


def _task_list(subtasks: list[tuple[object, Loc]], parts: _DomainParts, variables: set[object] | None,
               what: str) -> object:
    """SHOP2's ``(:ordered (t ...) (!a ...))`` of the subtasks, NIL for none."""
    if not subtasks:
        return NIL
    tasks: list[object] = [":ORDERED"]
    locs: list[Loc] = [subtasks[0][1]]
    for task, sloc in subtasks:
        tasks.append(_task(task, sloc, parts, variables, what))
        locs.append(sloc)
    return SList(tasks, subtasks[0][1], locs)


def _task(task: object, loc: Loc, parts: _DomainParts, variables: set[object] | None, what: str) -> SList:
    if not isinstance(task, SList) or not task or not isinstance(task[0], str):
        raise DomainError(f"{what}: a subtask is (task arg ...), got {task!r}", loc)
    name = task[0]
    if name in parts.actions:
        name = sys.intern("!" + name)
    elif name not in parts.tasks:
        raise DomainError(f"{what}: {name.lower()} is neither a task nor an action", task.loc or loc)
    if variables is not None:
        for v in _vars_of(task):
            if v not in variables:
                raise DomainError(f"{what}: variable {v.lower()} is not a parameter", task.loc or loc)
    return SList([name, *task[1:]], task.loc or loc, task.locs)


# ---------------------------------------------------------------------------------------
# problems


def read_problem(form: SList) -> Problem:
    """``(define (problem NAME) (:domain D) item ...)`` as a Problem whose tasks and facts are
    still the file's: :func:`complete_problem` joins it to its domain."""
    name = _name(form[1][1], form[1].item_loc(1), "problem")
    domain_name: str | None = None
    for i, item in enumerate(form[2:]):
        loc = form.item_loc(i + 2)
        if not isinstance(item, SList) or not item or not isinstance(item[0], str):
            raise DomainError(f"problem item must be a list starting with a keyword, got {item!r}", loc)
        if item[0] == ":DOMAIN" and len(item) == 2:
            domain_name = _name(item[1], item.item_loc(1), ":domain")
        elif item[0] not in (":OBJECTS", ":INIT", ":HTN", ":GOAL", ":REQUIREMENTS", ":DOMAIN"):
            raise DomainError(f"unknown HDDL problem item {item[0].lower()}", loc)
    return Problem(sys.intern(name), domain_name, (), _sl([form], form.loc), form.loc)


def prepare(problem: Problem, domain: Domain) -> tuple[Problem, Domain]:
    """An HDDL problem joined to its domain: its initial state (the domain's constants, each
    object's types, :init) and its task list (the :htn's subtasks, a root task when the :htn has
    parameters, the :goal's check last); the domain with the methods of those two tasks.  A
    problem that is not HDDL comes back as it is."""
    form = problem.tasks[0] if isinstance(problem.tasks, SList) and problem.tasks else None
    if not domain.types or not isinstance(form, SList) or form[:1] != [DEFINE]:
        return problem, domain
    parts = _DomainParts()
    parts.types.parents = {t: list(p) for t, p in domain.types}
    parts.types.names = set(parts.types.parents)
    parts.actions = {op[1:] for op in domain.operators}
    parts.tasks = {t: len(ms[0].head) - 1 for t, ms in domain.methods.items()}
    facts: list[SList] = list(domain.constants)
    htn: SList | None = None
    goal: tuple[object, Loc] | None = None
    for i, item in enumerate(form[2:]):
        loc = form.item_loc(i + 2)
        if item[0] == ":OBJECTS":
            for obj, kind in pddl.typed_list(_sl(list(item[1:]), loc), loc, ":objects", parts.types.either):
                parts.types.check(kind, loc, ":objects")
                facts.extend(parts.types.facts(obj, kind, loc))
        elif item[0] == ":INIT":
            for j, fact in enumerate(item[1:]):
                if not isinstance(fact, SList) or not fact or not isinstance(fact[0], str):
                    raise DomainError(f":init: a fact is (predicate arg ...), got {fact!r}", item.item_loc(j + 1))
                facts.append(fact)
        elif item[0] == ":HTN":
            htn = item
        elif item[0] == ":GOAL" and len(item) == 2:
            goal = (item[1], item.item_loc(1))
    methods = dict(domain.methods)
    tasks: list[object] = [":ORDERED"]
    if htn is not None:
        tasks.extend(_root_tasks(htn, parts, methods))
    if goal is not None and not pddl.is_empty(goal[0]):
        pre = pddl._quantifiers(goal[0], ("FORALL", "EXISTS"), parts.types, goal[1])
        head = _sl([GOAL_TASK], goal[1])
        methods[GOAL_TASK] = (Method(GOAL_TASK, head, (Branch(sys.intern("__GOAL"), pre, NIL, goal[1]),), goal[1]),)
        tasks.append(head)
    task_list: object = NIL if len(tasks) == 1 else _sl(tasks, problem.loc)
    completed = Problem(problem.name, problem.domain_name, tuple(facts), task_list, problem.loc)
    return completed, Domain(domain.name, domain.operators, methods, domain.axioms, domain.loc, domain.notes,
                             domain.definitions, domain.warnings, domain.constants, domain.types)


def _root_tasks(htn: SList, parts: _DomainParts, methods: dict[str, tuple[Method, ...]]) -> list[object]:
    loc = htn.loc
    keys = _keys(htn, 1, HTN_KEYS, ":htn")
    params = pddl.typed_list(keys.get(":PARAMETERS", (NIL, loc))[0], loc, ":htn :parameters", parts.types.either)
    subtasks = _subtasks(keys, loc, ":htn")
    if not params:
        tail = _task_list(subtasks, parts, set(), ":htn")
        return list(tail[1:]) if isinstance(tail, SList) else []
    parts.tasks[ROOT_TASK] = 0
    tail = _task_list(subtasks, parts, {v for v, _ in params}, ":htn")
    pre = _ordered_precondition(params, set(), [], parts.types, loc)
    methods[ROOT_TASK] = (Method(ROOT_TASK, _sl([ROOT_TASK], loc), (Branch(sys.intern("__ROOT"), pre, tail, loc),),
                                 loc),)
    return [_sl([ROOT_TASK], loc)]


def source_items(forms: SList, path: str | Path) -> tuple[list[Domain], list[Problem]]:
    """The domains and problems of an HDDL file's forms."""
    domains: list[Domain] = []
    problems: list[Problem] = []
    for i, form in enumerate(forms):
        if not (isinstance(form, SList) and len(form) >= 2 and form[0] == DEFINE and isinstance(form[1], SList)
                and len(form[1]) == 2 and form[1][0] in ("DOMAIN", "PROBLEM")):
            raise DomainError("an HDDL file holds (define (domain NAME) ...) and (define (problem NAME) ...) forms",
                              forms.item_loc(i) if forms.item_loc(i) else Loc(str(path)))
        if form[1][0] == "DOMAIN":
            domains.append(read_domain(form))
        else:
            problems.append(read_problem(form))
    return domains, problems


_TOKEN = re.compile(r"[^\s()]+")
_OBJECTS = re.compile(r"\(\s*:(?:objects|constants)\b([^()]*)\)", re.IGNORECASE)


def spelling(*paths: str | Path) -> Callable[[str, bool], str]:
    """``spell(name, is_object)``: a name (folded to upper case by the reader) as the files first
    spell it, objects as their :objects and :constants do (a type may share an object's name in
    another case); lower case for a name they do not hold.  The IPC's plan verifier compares
    names as written."""
    names: dict[str, str] = {}
    objects: dict[str, str] = {}
    for path in paths:
        try:
            text = re.sub(r";[^\n]*", "", Path(path).read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError):
            continue
        for token in _TOKEN.findall(text):
            names.setdefault(token.upper(), token)
        for section in _OBJECTS.findall(text):
            tokens = _TOKEN.findall(section)
            for j, token in enumerate(tokens):
                if token != "-" and (j == 0 or tokens[j - 1] != "-"):
                    objects.setdefault(token.upper(), token)
    return lambda name, is_object: (objects if is_object else names).get(name) or names.get(name, name.lower())
