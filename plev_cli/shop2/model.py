"""Domain and problem model: SHOP2 forms read into frozen dataclasses.

The reader gives S-expressions with positions; this module finds ``defdomain``,
``defproblem``, ``make-problem`` and ``def-problem-set`` forms (also inside wrappers such as
``(defun f () (let (…) (defdomain …)))``), checks their shape and keeps the raw expressions
for the interpreter to compile.  Every error names file, line and column.
"""

from __future__ import annotations

from pathlib import Path

from plev_cli.errors import DomainError, Loc
from plev_cli.records import Record, replace
from plev_cli.shop2 import domainclass, hddl
from plev_cli.shop2.items import (
    parse_axiom,
    parse_domain,
    parse_method,
    parse_op,
    parse_operator,
)
from plev_cli.shop2.lisp.readeval import read_time_value
from plev_cli.shop2.reader import QUOTE, SList, read_file
from plev_cli.shop2.syntax import (
    Axiom,
    AxiomBranch,
    Branch,
    Domain,
    Method,
    Operator,
    Problem,
    is_nil,
    is_var,
    unquote,
)

__all__ = ["Axiom", "AxiomBranch", "Branch", "Domain", "Method", "Operator", "Problem", "SourceFile", "is_nil",
           "is_var", "load_source", "parse_axiom", "parse_defproblem", "parse_domain", "parse_make_problem",
           "parse_method", "parse_op", "parse_operator", "parse_problem_set"]
DEFINERS = ("DEFUN", "DEFPARAMETER", "DEFVAR", "DEFCONSTANT",   # and the forms run at load (lisp/defs.py)
            "SETF", "SETQ", "INCF", "DECF", "PUSH", "DOLIST", "DOTIMES", "LET", "LET*", "LOOP")
TOP_LEVEL_GROUPS = ("EVAL-WHEN", "PROGN")

# Top-level forms SHOP3 files carry around the domain, and why plev does not run them (-v says so).
_ONE_NAMESPACE = "plev reads every file in one namespace (SHOP and Common Lisp package prefixes are dropped)"
_NO_CODE = "a domain file never makes plev load code or read another file"
NOT_RUN = {
    "IN-PACKAGE": _ONE_NAMESPACE, "DEFPACKAGE": _ONE_NAMESPACE, "USE-PACKAGE": _ONE_NAMESPACE,
    "QL:QUICKLOAD": _NO_CODE, "QUICKLOAD": _NO_CODE, "REQUIRE": _NO_CODE, "ASDF:LOAD-SYSTEM": _NO_CODE,
    "ASDF:OOS": _NO_CODE, "LOAD": _NO_CODE,
    "FIND-PLANS": "plev plans the problems its command line names", "FIND-PLANS-STACK": "plev plans the problems its "
    "command line names",
}


class SourceFile(Record):
    __slots__ = ("path", "domains", "problems", "problem_sets", "notes", "definitions", "language", "classes")
    path: str
    domains: list[Domain]
    problems: list[Problem]
    problem_sets: dict[str, tuple[str, ...]]   # def-problem-set name → problem names
    notes: list[str]
    definitions: list[SList]    # top-level Lisp definitions, in file order
    language: str   # or "hddl" (recognised by content: hddl.is_hddl)
    classes: domainclass.Classes   # the file's defclass forms, for defdomain :type

    def __init__(self, path: str, domains: list[Domain] | None = None, problems: list[Problem] | None = None,
                 problem_sets: dict[str, tuple[str, ...]] | None = None, notes: list[str] | None = None,
                 definitions: list[SList] | None = None, language: str = "shop2",
                 classes: domainclass.Classes | None = None) -> None:
        self.path = path
        self.domains = list() if domains is None else domains
        self.problems = list() if problems is None else problems
        self.problem_sets = dict() if problem_sets is None else problem_sets
        self.notes = list() if notes is None else notes
        self.definitions = list() if definitions is None else definitions
        self.language = language
        self.classes = dict() if classes is None else classes


# ---------------------------------------------------------------------------------------
# finding the forms

def load_source(path: str | Path) -> SourceFile:
    """Read a file and collect every domain and problem in it, in file order."""
    forms = read_file(path, read_time_value)
    src = SourceFile(str(path))
    if hddl.is_hddl(forms):
        src.language = "hddl"
        src.domains, src.problems = hddl.source_items(forms, path)
        return src
    for i, form in enumerate(forms):
        _walk(form, forms.item_loc(i), src, top=True)
    definitions = tuple(src.definitions)
    src.domains = [replace(d, definitions=definitions) for d in src.domains]
    return src


def _found(src: SourceFile) -> int:
    return len(src.domains) + len(src.problems) + len(src.problem_sets)


def _walk(form: object, loc: Loc, src: SourceFile, top: bool = False) -> None:
    if not isinstance(form, SList) or not form:
        return
    head = form[0]
    if top and head in TOP_LEVEL_GROUPS:   # (eval-when (...) forms...), (progn forms...)
        start = 2 if head == "EVAL-WHEN" else 1
        for j, sub in enumerate(form[start:]):
            _walk(sub, form.item_loc(j + start), src, top=True)
        return
    if top and head in DEFINERS:
        before = _found(src)
        for j, sub in enumerate(form):
            _walk(sub, form.item_loc(j), src)
        if _found(src) == before:   # a helper, not a wrapper around defdomain (blocks, depots)
            src.definitions.append(form)
        return
    if top and head == "DEFCLASS" and (cls := domainclass.read_defclass(form, loc)) is not None:
        src.classes[cls[0]] = (cls[1], loc)
        src.notes.append(f"{loc}: note: (defclass {cls[0].lower()} ...) read as a domain class made of "
                         f"{', '.join(c.lower() for c in cls[1]) or 'nothing'}")
    elif head == "DEFDOMAIN":
        src.domains.append(parse_domain(form, src.classes))
    elif head == "DEFPROBLEM":
        src.problems.append(parse_defproblem(form, src.notes))
    elif head == "MAKE-PROBLEM":
        src.problems.append(parse_make_problem(form, src.notes))
    elif head == "DEF-PROBLEM-SET":
        name, members = parse_problem_set(form)
        src.problem_sets[name] = members
    elif head != QUOTE:
        before = len(src.domains) + len(src.problems) + len(src.problem_sets)
        for j, sub in enumerate(form):
            _walk(sub, form.item_loc(j), src)
        found = len(src.domains) + len(src.problems) + len(src.problem_sets) > before
        if top and not found and isinstance(head, str):
            why = NOT_RUN.get(head)
            src.notes.append(f"{loc}: note: ({head.lower()} ...) not run: {why}" if why
                             else f"{loc}: note: ignored top-level form ({head.lower()} ...)")


def parse_problem_set(form: SList) -> tuple[str, tuple[str, ...]]:
    """``(def-problem-set name (problem ...))``: a named list of problems."""
    if len(form) != 3 or not isinstance(unquote(form[1]), str) or not isinstance(unquote(form[2]), SList):
        raise DomainError("def-problem-set expects (def-problem-set name (problem ...))", form.loc)
    name, members = unquote(form[1]), unquote(form[2])
    assert isinstance(name, str) and isinstance(members, SList)
    names: list[str] = []
    for j, m in enumerate(members):
        if not isinstance(m, str):
            raise DomainError("a problem set lists problem names", members.item_loc(j))
        names.append(m)
    return name, tuple(names)


# ---------------------------------------------------------------------------------------
# problems


def _problem_name(x: object, loc: Loc) -> str:
    x = unquote(x)
    if isinstance(x, SList) and x:
        x = x[0]
    if not isinstance(x, str):
        raise DomainError("problem name must be a symbol", loc)
    return x


def _state(x: object, loc: Loc, notes: list[str] | None = None) -> tuple[SList, ...]:
    """The facts of an initial state.  An empty fact ``()`` (or ``nil``) is dropped, with a note:
    SHOP3 accepts it, and no condition can match it (SEMANTICS 20)."""
    x = unquote(x)
    if is_nil(x):
        return ()
    if not isinstance(x, SList):
        raise DomainError("the initial state must be a list of facts", loc)
    facts = []
    for j, fact in enumerate(x):
        if is_nil(fact):
            if notes is not None:
                notes.append(f"{x.item_loc(j)}: note: empty fact () in the initial state ignored (SHOP3 accepts it; "
                             f"no condition can match it)")
            continue
        if not isinstance(fact, SList) or not fact or not isinstance(fact[0], str):
            raise DomainError(f"a fact must be a list (predicate arg ...), got {fact!r}", x.item_loc(j))
        facts.append(fact)
    return tuple(facts)


def parse_defproblem(form: SList, notes: list[str] | None = None) -> Problem:
    args = form[1:]
    if len(args) == 4:
        name, dom, state, tasks = args
        domain_name = unquote(dom)
        if isinstance(domain_name, SList):
            domain_name = domain_name[0] if domain_name else None
    elif len(args) == 3:
        name, state, tasks = args
        domain_name = None
    else:
        raise DomainError("defproblem expects (defproblem name domain state tasks) or (defproblem name state tasks)", form.loc)
    return Problem(_problem_name(name, form.item_loc(1)), domain_name if isinstance(domain_name, str) else None,
                   _state(state, form.item_loc(len(args) - 1), notes),
                   unquote(tasks), form.loc)


def parse_make_problem(form: SList, notes: list[str] | None = None) -> Problem:
    args = form[1:]
    if len(args) == 4:
        name, dom, state, tasks = args
        domain_name = unquote(dom)
    elif len(args) == 3:
        name, state, tasks = args
        domain_name = None
    else:
        raise DomainError("make-problem expects 'name 'domain 'state 'tasks", form.loc)
    return Problem(_problem_name(name, form.item_loc(1)), domain_name if isinstance(domain_name, str) else None,
                   _state(state, form.item_loc(3 if len(args) == 4 else 2), notes), unquote(tasks), form.loc)
