"""Wiring of the stages: read → model → compile → plan.  Thin on purpose."""

from __future__ import annotations

from pathlib import Path

from plev_cli.errors import DomainError, Loc
from plev_cli.records import replace
from plev_cli.shop2 import hddl
from plev_cli.shop2.compiler import Program, compile_domain
from plev_cli.shop2.model import Domain, Problem, SourceFile, load_source


def load_domain(path: str | Path, name: str | None = None) -> tuple[Domain, SourceFile]:
    src = load_source(path)
    if not src.domains:
        raise DomainError("no (define (domain ...)) form in this file" if src.language == "hddl" else
                          "no defdomain form in this file", Loc(str(path)))
    if name is None:
        return src.domains[-1], src
    for d in src.domains:
        if d.name == name.upper():
            return d, src
    raise DomainError(f"no domain named {name} in this file", Loc(str(path)))


def select_problem(src: SourceFile, path: str | Path, name: str | None, domain: Domain | None = None) -> Problem:
    """The problem ``name`` of the file (the only one when ``name`` is None), with the facts of
    ``domain``'s PDDL constants before its own."""
    problem = _named_problem(src, path, name)
    if src.language == "hddl":
        return problem   # its domain's constants come with hddl.prepare
    if domain is not None and domain.constants:
        problem = replace(problem, state=domain.constants + problem.state)
    return problem


def _named_problem(src: SourceFile, path: str | Path, name: str | None) -> Problem:
    problems = src.problems
    if not problems:
        raise DomainError("no defproblem or make-problem form in this file", Loc(str(path)))
    if name is None:
        if len(problems) > 1:
            names = ", ".join(p.name for p in problems)
            raise DomainError(f"this file defines {len(problems)} problems ({names}): choose one with --problem",
                              Loc(str(path)))
        return problems[0]
    for p in problems:
        if p.name == name.upper():
            return p
    names = ", ".join(p.name for p in problems)
    raise DomainError(f"no problem named {name.upper()} in this file (it has: {names})", Loc(str(path)))


def load_many(domain_path: str | Path, problem_path: str | Path,
              name: str | None = None) -> tuple[Domain, list[Problem], str | None, list[str]]:
    """Like load, but ``name`` may also name a ``def-problem-set``: (domain, problems, set name or
    None, notes about ignored forms)."""
    domain, dsrc = load_domain(domain_path)
    same = Path(problem_path).resolve() == Path(domain_path).resolve()
    psrc = dsrc if same else load_source(problem_path)
    notes = list(dsrc.notes) + ([] if same else list(psrc.notes))
    domain = with_definitions(domain, psrc, same)
    if name is not None and name.upper() in psrc.problem_sets:
        members = psrc.problem_sets[name.upper()]
        return domain, [select_problem(psrc, problem_path, m, domain) for m in members], name.upper(), notes
    problem, domain = hddl.prepare(select_problem(psrc, problem_path, name, domain), domain)
    return domain, [problem], None, notes


def load(domain_path: str | Path, problem_path: str | Path, problem_name: str | None = None) -> tuple[Domain, Problem]:
    """Read a domain file and a problem file (they may be the same file)."""
    domain, dsrc = load_domain(domain_path)
    same = Path(problem_path).resolve() == Path(domain_path).resolve()
    psrc = dsrc if same else load_source(problem_path)
    domain = with_definitions(domain, psrc, same)
    problem, domain = hddl.prepare(select_problem(psrc, problem_path, problem_name, domain), domain)
    return domain, problem


def with_definitions(domain: Domain, problem_source: SourceFile, same: bool) -> Domain:
    """The domain with the Lisp definitions of a separate problem file after its own (SHOP3
    loads both files, so a helper may live in either)."""
    if same or not problem_source.definitions:
        return domain
    return replace(domain, definitions=domain.definitions + tuple(problem_source.definitions))


def compile_program(domain: Domain) -> Program:
    return compile_domain(domain)
