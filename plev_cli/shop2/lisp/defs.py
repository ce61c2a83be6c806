"""The Lisp definitions of a domain file, loaded: ``defun`` becomes a function of the file,
``defparameter``/``defvar``/``defconstant`` a named variable evaluated once at load, and a
top-level ``setf``/``setq`` (of such a variable, or of a place such as ``(gethash k table)``),
``incf``/``decf``/``push``, ``dolist``/``dotimes``/``let``/``loop`` runs once at load, all in
file order.  A call of a function plev's Lisp lacks is refused only when it
is evaluated (see :mod:`plev_cli.shop2.lisp.compile`); a value that fails to evaluate is a
positioned error.  The standard stream variables (``*standard-output*`` ...) are predefined."""

from __future__ import annotations

from collections.abc import Callable, Mapping

from plev_cli.errors import DomainError, Loc
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.compile import LispCompiler
from plev_cli.shop2.lisp.forms import make_lambda
from plev_cli.shop2.lisp.output import STREAMS
from plev_cli.shop2.lisp.runtime import Closure, EvalError, Library, Run, guarded, root_frame
from plev_cli.shop2.reader import NIL, LispString, SList

LOAD_TIME = ("SETF", "SETQ", "INCF", "DECF", "PUSH", "DOLIST", "DOTIMES", "LET", "LET*", "LOOP")
DEFINERS = ("DEFUN", "DEFPARAMETER", "DEFVAR", "DEFCONSTANT") + LOAD_TIME
ASSIGNERS = ("SETF", "SETQ")


def _name(form: SList, what: str) -> str:
    if len(form) < 2 or not isinstance(form[1], str) or isinstance(form[1], LispString) or form[1] in (NIL, "T") \
            or form[1].startswith((":", "?")):
        raise DomainError(f"{what}: the name must be a symbol", form.item_loc(1) if len(form) > 1 else form.loc)
    return form[1]


def build_library(definitions: tuple[SList, ...],
                  extensions: Mapping[str, Callable[..., object]] | None = None) -> Library:
    """Check, compile and evaluate the definitions; the functions may call each other in any
    order, a constant may use the constants before it."""
    library = Library(extensions=dict(extensions or {}), warnings=[])
    library.global_names.update(STREAMS)
    library.globals.update(STREAMS)
    for form in definitions:
        kind = form[0]
        if kind in LOAD_TIME:
            continue
        name = _name(form, kind.lower())
        if kind == "DEFUN":
            if len(form) < 3:
                raise DomainError(f"defun {name.lower()}: expected (defun name (params...) body...)", form.loc)
            if name in lisp.FUNCTIONS or name in lisp.HIGHER_ORDER:
                raise DomainError(f"defun {name.lower()}: {name.lower()} is a Common Lisp function, which a domain file "
                                  f"cannot redefine (CLHS 11.1.2.1.2); give the helper another name", form.item_loc(1))
            library.function_names.add(name)
        else:
            if len(form) > 4:
                raise DomainError(f"{kind.lower()} {name.lower()}: expected ({kind.lower()} name value [doc])",
                                  form.loc)
            library.global_names.add(name)
    clash = library.function_names & set(library.extensions)
    if clash:
        first = sorted(clash)[0]
        raise DomainError(f"function {first} is defined in the domain file and also registered as an extension",
                          next(f.loc for f in definitions if f[1] == first))
    for form in definitions:
        if form[0] == "DEFUN":
            _compile_function(library, form)
    for form in definitions:
        if form[0] in ASSIGNERS:
            _assign(library, form)
        elif form[0] in LOAD_TIME:   # (dolist (leg legs) (setf (gethash ...) ...)): run once, now
            _run(LispCompiler(library, None, f"top-level {form[0].lower()}").compile(form, None, form.loc),
                 form[0].lower(), form.loc)
        elif form[0] != "DEFUN":
            _evaluate_global(library, form)
    return library


def _assign(library: Library, form: SList) -> None:
    """A top-level ``(setf place value ...)``: a variable of the file gets the value, any other
    place is set by the evaluator's ``setf``."""
    what = form[0].lower()
    if len(form) % 2 == 0:
        raise DomainError(f"{what} takes pairs of place and value", form.loc)
    for i in range(1, len(form), 2):
        place, loc = form[i], form.item_loc(i + 1)
        compiler = LispCompiler(library, None, f"top-level {what}")
        if isinstance(place, str) and not isinstance(place, LispString):
            if place not in library.global_names:
                raise DomainError(f"{what}: {place} is not a variable defined in the file (defparameter it first)",
                                  form.item_loc(i))
            node = compiler.compile(form[i + 1], None, loc)
            library.globals[place] = _run(node, f"{what} {place.lower()}", loc)
        else:
            node = compiler.compile(SList([form[0], place, form[i + 1]], form.loc, [form.loc, form.item_loc(i), loc]),
                                    None, form.loc)
            _run(node, what, form.loc)


def _run(node: Callable[..., object], what: str, loc: Loc | None) -> object:
    try:
        return guarded(lambda: node([], root_frame(), Run()))
    except EvalError as e:
        raise DomainError(f"{what}: {e}", loc) from None


def _compile_function(library: Library, form: SList) -> None:
    name = form[1]
    compiler = LispCompiler(library, None, f"function {name}")
    lam = make_lambda(compiler, name, form[2], list(form[3:]), form.locs[3:], None, form.item_loc(2), block=name)
    library.functions[name] = Closure(name, lam, None, [])


def _evaluate_global(library: Library, form: SList) -> None:
    kind, name = form[0], form[1]
    if kind == "DEFVAR" and (name in library.globals or len(form) == 2):
        return   # defvar keeps an existing value; without a value the variable stays unbound
    if len(form) < 3:
        raise DomainError(f"{kind.lower()} {name.lower()}: a value is needed", form.loc)
    loc = form.item_loc(2)
    node = LispCompiler(library, None, f"{kind.lower()} {name}").compile(form[2], None, loc)
    try:
        library.globals[name] = guarded(lambda: node([], root_frame(), Run()))
    except EvalError as e:
        raise DomainError(f"{kind.lower()} {name.lower()}: {e}", loc) from None


def is_definition(form: object) -> bool:
    """A top-level ``defun``/``defparameter``/``defvar``/``defconstant`` form."""
    return isinstance(form, SList) and bool(form) and form[0] in DEFINERS


def definition_loc(form: SList) -> Loc | None:
    """Where a definition starts."""
    return form.loc
