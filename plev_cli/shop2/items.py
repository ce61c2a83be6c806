r"""A ``defdomain`` form read into a :class:`~plev_cli.shop2.syntax.Domain`: its operators
(classic ``:operator``, keyword ``:op``, and a PDDL domain's ``:action`` items), methods and axioms,
each shape checked with a positioned error; a PDDL domain's other items through
:mod:`plev_cli.shop2.pddl`."""

from __future__ import annotations

import sys

from plev_cli.errors import DomainError, Loc
from plev_cli.shop2 import domainclass, pddl
from plev_cli.shop2.reader import NIL, LispString, SList
from plev_cli.shop2.syntax import (
    Axiom,
    AxiomBranch,
    Branch,
    Domain,
    Method,
    Operator,
    is_nil,
    unquote,
)

KW_OPERATOR = ":OPERATOR"
KW_METHOD = ":METHOD"
KW_AXIOM = ":-"
KW_OP = ":OP"
KW_PDDL_METHOD = ":PDDL-METHOD"


def parse_domain(form: SList, classes: domainclass.Classes | None = None) -> Domain:
    """A ``defdomain`` form; ``classes``: the domain classes that the file's defclass forms before
    it define (:mod:`plev_cli.shop2.domainclass`)."""
    if len(form) < 3:
        raise DomainError("defdomain needs a name and a list of items", form.loc)
    name_part = form[1]
    name = name_part[0] if isinstance(name_part, SList) and name_part else name_part
    if not isinstance(name, str):
        raise DomainError("defdomain: the domain name must be a symbol", form.item_loc(1))
    domain_type, kind_of, unique_names = _domain_options(name_part, form.item_loc(1), classes or {})
    is_pddl = kind_of.pddl
    items = form[2]
    if is_nil(items):
        items = SList([], form.item_loc(2))
    if not isinstance(items, SList):
        raise DomainError("defdomain: expected a list of :operator, :method and :- items", form.item_loc(2))
    operators: dict[str, Operator] = {}
    methods: dict[str, list[Method]] = {}
    axioms: dict[str, list[Axiom]] = {}
    notes: list[str] = []
    warnings: list[str] = []
    types = pddl.PddlTypes()
    constants: list[SList] = []
    for item, iloc in _pddl_first(items, is_pddl):
        if not isinstance(item, SList) or not item:
            raise DomainError(f"domain item must be a list starting with :operator, :method or :-, got {item!r}", iloc)
        kind = item[0]
        if kind in (KW_OPERATOR, KW_OP) or (is_pddl and kind == ":ACTION"):
            op = parse_operator(item) if kind == KW_OPERATOR else parse_op(item) if kind == KW_OP else \
                parse_action(item, types)
            if op.name in operators:
                notes.append(f"{iloc}: operator {op.name} redefined; the later definition wins")
            operators[op.name] = op
        elif kind == KW_METHOD:
            m = parse_method(item, warnings)
            if kind_of.pure_logic:
                _check_pure_logic(item, m.name, domain_type)
            methods.setdefault(m.name, []).append(m)
        elif is_pddl and kind == KW_PDDL_METHOD:
            m = parse_pddl_method(item, types, warnings)
            methods.setdefault(m.name, []).append(m)
        elif kind == KW_AXIOM:
            ax = parse_axiom(item)
            axioms.setdefault(ax.pred, []).append(ax)
        elif kind == ":INCLUDE":
            raise DomainError("(:include domain file) is not supported: a domain file never makes plev read another "
                              "file; put the items in this domain", iloc)
        elif is_pddl and kind == ":TYPES":
            types.declare(item, iloc)
        elif is_pddl and kind == ":CONSTANTS":
            constants.extend(pddl.constant_facts(item, iloc))
        elif is_pddl and kind in pddl.PDDL_ITEMS:
            pass   # :requirements, :predicates and :static are declarations (SHOP3 does not check them either)
        elif kind in pddl.PDDL_ITEMS:
            raise DomainError(f"({kind.lower()} ...) belongs to a PDDL domain: write (defdomain ({name.lower()} "
                              f":type pddl-domain) ...)", iloc)
        else:
            raise DomainError(f"unknown domain item keyword {kind}", iloc)
    if is_pddl:
        axioms = _with_pddl_axioms(axioms, types, form.loc)
    if not is_nil(unique_names):
        _check_unique_names(methods, unique_names, warnings)
    return Domain(sys.intern(name), operators, {k: tuple(v) for k, v in methods.items()},
                  {k: tuple(v) for k, v in axioms.items()}, form.loc, tuple(notes), warnings=tuple(warnings),
                  constants=tuple(constants))


def _domain_options(name_part: object, loc: Loc, classes: domainclass.Classes
                    ) -> tuple[str, domainclass.DomainKind, object]:
    """The ``:type`` of ``(defdomain (name :type class ...) ...)`` (DOMAIN without one), what it
    means, and the ``:unique-method-names`` option (NIL without one)."""
    if not isinstance(name_part, SList):
        return "DOMAIN", domainclass.SHOP_DOMAIN, NIL
    kind: object = "DOMAIN"
    kind_loc = loc
    unique: object = NIL
    options = list(name_part[1:])
    for j in range(0, len(options) - 1, 2):
        if options[j] == ":TYPE":
            kind, kind_loc = unquote(options[j + 1]), name_part.item_loc(j + 2)
        elif options[j] == ":UNIQUE-METHOD-NAMES":
            unique = unquote(options[j + 1])
    if not isinstance(kind, str) or isinstance(kind, LispString):
        raise DomainError(f"defdomain: :type must name a domain class, got {kind!r}", kind_loc)
    return kind, domainclass.resolve(kind, classes, kind_loc), unique


def _check_pure_logic(item: SList, name: str, domain_type: str) -> None:
    """SHOP3's pure-logic-domain-mixin check: after the head and the first label (a symbol), at
    most a precondition and a task list (SHOP3 counts from the item's third element, so a method
    written ``(:method label (task) ...)`` is refused as well)."""
    body = list(item[2:])
    if body and (isinstance(body[0], str) or is_nil(body[0])):
        body = body[1:]
    if len(body) > 2:
        raise DomainError(f"method {name.lower()}: a {domain_type.lower()} (a pure-logic-domain-mixin) does not take "
                          f"methods with if-then-else branches (SHOP3 refuses them too)", item.loc)


def _pddl_first(items: SList, is_pddl: bool) -> list[tuple[object, Loc]]:
    """The items with their locations; in a PDDL domain :types first, since an action's typed
    parameters name the types whichever order the file has."""
    pairs = [(item, items.item_loc(i)) for i, item in enumerate(items)]
    if not is_pddl:
        return pairs
    return sorted(pairs, key=lambda pair: not (isinstance(pair[0], SList) and pair[0] and pair[0][0] == ":TYPES"))


def _with_pddl_axioms(axioms: dict[str, list[Axiom]], types: pddl.PddlTypes, loc: Loc) -> dict[str, list[Axiom]]:
    """A PDDL domain's axioms in the order SHOP3 4.3.1 keeps them (the prover tries the last
    first): equality, the domain's own, then the type hierarchy's in reverse, so that a type's
    subtypes are tried in the order :types declares them, before the domain's own axioms."""
    out: dict[str, list[Axiom]] = {}
    for form in [pddl.equality_axiom(loc)]:
        ax = parse_axiom(form)
        out.setdefault(ax.pred, []).append(ax)
    for pred, own in axioms.items():
        out.setdefault(pred, []).extend(own)
    for form in reversed(types.axioms):
        ax = parse_axiom(form)
        out.setdefault(ax.pred, []).append(ax)
    return out


def _check_unique_names(methods: dict[str, list[Method]], unique: object, warnings: list[str]) -> None:
    """``:unique-method-names t`` (or ``:warn``): a method label given twice is an error (a
    warning), as SHOP3 checks the labels that a file writes."""
    seen: set[str] = set()
    for name, ms in methods.items():
        for m in ms:
            for b in m.branches:
                if b.label.startswith(f"{name}-BRANCH-") or b.label.startswith(f"{name}-PDDL-METHOD-"):
                    continue   # plev's own name for a branch without a label
                if b.label in seen and unique == ":WARN":
                    warnings.append(f"{m.loc}: warning: method name {b.label.lower()} is not unique")
                elif b.label in seen:
                    raise DomainError(f"method name {b.label.lower()} is not unique, and the domain says "
                                      f":unique-method-names t (SHOP3 refuses it too)", m.loc)
                seen.add(b.label)


def parse_pddl_method(item: SList, types: pddl.PddlTypes, warnings: list[str]) -> Method:
    """SHOP3's ``(:pddl-method (task arg ...) [name] precondition task-list)``: one branch whose
    precondition is PDDL's (``forall``/``exists`` over typed variables, :mod:`plev_cli.shop2.pddl`)
    and whose task list is taken as written, never evaluated.  As in SHOP3, the third element is
    the name when it is a symbol (``()`` too: it is NIL), and anything after the task list is not
    read (plev warns)."""
    head, name = _head(item, ":pddl-method")
    named = len(item) > 2 and (isinstance(item[2], str) and not isinstance(item[2], LispString) or is_nil(item[2]))
    start = 3 if named else 2
    label = str(item[2]) if named and not isinstance(item[2], SList) else "NIL" if named else \
        f"{name}-PDDL-METHOD-{item.loc.line}"
    pre = item[start] if len(item) > start else NIL
    tail = item[start + 1] if len(item) > start + 1 else NIL
    here = item.item_loc(start) if len(item) > start else item.loc
    if len(item) > start + 2:
        warnings.append(f"{item.item_loc(start + 2)}: warning: :pddl-method {name.lower()} takes one precondition "
                        f"and one task list; the rest is not read (SHOP3 does not read it either)")
    _check_pddl_tasks(tail, item.item_loc(start + 1) if len(item) > start + 1 else item.loc)
    pre = pddl.translated_precondition(pre, types, here)
    return Method(name, head, (Branch(sys.intern(label), pre, tail, here),), item.loc)


def _check_pddl_tasks(tasks: object, loc: Loc) -> None:
    """A :pddl-method's task list: ``()``, ``(:ordered list ...)``, ``(:task name ...)`` or a task
    ``(name arg ...)``; a list of tasks without ``:ordered`` is an error in SHOP3's reading."""
    if is_nil(tasks):
        return
    if not isinstance(tasks, SList):
        raise DomainError(f":pddl-method: illegal task network {tasks!r}", loc)
    if tasks[0] == ":UNORDERED":
        raise DomainError(":pddl-method: (:unordered ...) task lists are not supported (SHOP3 4.3.1 reads them as a "
                          "task named :unordered)", loc)
    if tasks[0] == ":ORDERED":
        for j, sub in enumerate(tasks[1:]):
            _check_pddl_tasks(sub, tasks.item_loc(j + 1))
    elif isinstance(tasks[0], SList):
        raise DomainError(":pddl-method: illegal task network: a list of tasks needs (:ordered ...) here "
                          "(SHOP3 refuses it too)", loc)


def parse_action(item: SList, types: pddl.PddlTypes) -> Operator:
    """A PDDL ``:action`` as the SHOP operator it stands for (see :mod:`plev_cli.shop2.pddl`)."""
    name, head, pre, dels, adds, cost = pddl.action_parts(item, types)
    return Operator(name, head, pre, dels, adds, cost, item.loc, in_order=True)


def _head(item: SList, what: str) -> tuple[SList, str]:
    """The head ``(name arg ...)`` of a domain item, and its name."""
    head = item[1] if len(item) > 1 else None
    if not isinstance(head, SList) or not head or not isinstance(head[0], str):
        raise DomainError(f"{what}: the head must be a list (name arg ...)", item.item_loc(1))
    return head, head[0]


def parse_operator(item: SList) -> Operator:
    head, name = _head(item, ":operator")
    if not name.startswith("!"):
        raise DomainError(f"operator name {name} must start with '!'", head.loc)
    parts = list(item[2:])
    n = len(parts)
    pre: object
    cost: object
    # SHOP1 style (head delete add [cost]) when the part count says so (SEMANTICS 8)
    if n == 2:
        pre, dels, adds, cost = NIL, parts[0], parts[1], None
    elif n == 3 and isinstance(parts[2], (int, float)) and not isinstance(parts[2], bool):
        pre, dels, adds, cost = NIL, parts[0], parts[1], parts[2]
    elif n == 3:
        pre, dels, adds, cost = parts[0], parts[1], parts[2], None
    elif n == 4:
        pre, dels, adds, cost = parts
    else:
        raise DomainError(
            f"operator {name}: expected (:operator head precondition delete add [cost]), got {n} parts after the head",
            item.loc)
    return Operator(name, head, pre, dels, adds, cost, item.loc)


OP_KEYWORDS = (":PRECOND", ":DELETE", ":ADD", ":COST")


def parse_op(item: SList) -> Operator:
    """SHOP3's keyword form ``(:op head [:precond p] [:delete d] [:add a] [:cost c])``, in any
    order, empty parts omitted; the cost defaults to 1 as in the classic form."""
    head, name = _head(item, ":op")
    if not name.startswith("!"):
        raise DomainError(f"operator name {name} must start with '!'", head.loc)
    parts: dict[str, object] = {}
    i = 2
    while i < len(item):
        key = str(item[i])
        if key not in OP_KEYWORDS:
            raise DomainError(f":op {name.lower()}: expected one of :precond :delete :add :cost, got {item[i]!r}",
                              item.item_loc(i))
        if key in parts:
            raise DomainError(f":op {name.lower()}: {key.lower()} given twice", item.item_loc(i))
        if i + 1 >= len(item):
            raise DomainError(f":op {name.lower()}: {key.lower()} needs a value", item.item_loc(i))
        parts[key] = item[i + 1]
        i += 2
    return Operator(name, head, parts.get(":PRECOND", NIL), parts.get(":DELETE", NIL), parts.get(":ADD", NIL),
                    parts.get(":COST"), item.loc)


def _method_head(item: SList) -> tuple[SList, str, int]:
    """The head of ``(:method [name] head ...)``, its task name and where the branches start."""
    if len(item) > 2 and isinstance(item[1], str) and item[1] != NIL and isinstance(item[2], SList):
        return *_head(SList([item[0]] + list(item[2:]), item.loc, [item.loc] + item.locs[2:]), ":method"), 3
    return *_head(item, ":method"), 2


def parse_method(item: SList, warnings: list[str] | None = None) -> Method:
    """``(:method head [label] pre tasks [label] pre tasks ...)``.  A last precondition without a
    task list is read as having an empty one, as SHOP3 does, with a warning in ``warnings``."""
    head, name, start = _method_head(item)
    rest = list(item[start:])
    rest_locs = item.locs[start:]
    branches: list[Branch] = []
    i = 0
    pre: object
    tail: object
    while i < len(rest):
        label: object = None
        if isinstance(rest[i], str) and rest[i] != NIL:
            label = rest[i]
            i += 1
        if i >= len(rest):
            raise DomainError(f"method {name}: branch name {label} has no precondition and task list", rest_locs[i - 1])
        if i + 1 >= len(rest):
            if warnings is not None:
                warnings.append(f"{rest_locs[i]}: warning: method {name.lower()}: the last precondition has no task "
                                f"list; read as an empty one (SHOP3 does the same)")
            pre, tail = rest[i], NIL
        else:
            pre, tail = rest[i], rest[i + 1]
        branches.append(Branch(sys.intern(str(label) if label else f"{name}-BRANCH-{len(branches)}"), pre, tail,
                               rest_locs[i]))
        i += 2
    if not branches:
        raise DomainError(f"method {name} has no branches", item.loc)
    return Method(name, head, tuple(branches), item.loc)


def parse_axiom(item: SList) -> Axiom:
    head, pred = _head(item, ":-")
    rest = list(item[2:])
    rest_locs = item.locs[2:]
    branches: list[AxiomBranch] = []
    i = 0
    k = 0
    while i < len(rest):
        label: str | None = None
        candidate = rest[i]
        if isinstance(candidate, str) and candidate != NIL:
            label = candidate
            i += 1
            if i >= len(rest):
                raise DomainError(f"axiom {pred}: branch name {label} without a body", rest_locs[i - 1])
        branches.append(AxiomBranch(sys.intern(label or f"{pred}-AXIOM-{k}"), rest[i], rest_locs[i]))
        k += 1
        i += 1
    if not branches:  # (:- (p)) with no body: always true
        branches.append(AxiomBranch(f"{pred}-AXIOM-0", NIL, item.loc))
    return Axiom(pred, head, tuple(branches), item.loc)
