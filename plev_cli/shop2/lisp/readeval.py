"""``#.form``, read-time evaluation (CLHS 2.4.8.6): the reader reads ``form``, evaluates it, and reads
its value in its place.  SHOP3 files use it to compute a problem while the file is read
(``#.(make-problem 'p 'domain '(facts...) '(tasks...))``) or a path to include.

plev evaluates the form with its own Lisp, as a helper's body: the whitelist, the step and size
budgets hold, and nothing it may call reads or writes a file (``merge-pathnames``,
``asdf:system-relative-pathname`` and ``*load-truename*`` are refused, at their position).  The form
sees no function or variable of the file being read (CLHS: those are defined when the file is loaded,
after it is read), only Common Lisp's own.

``make-problem`` is SHOP3's definition of a problem: evaluated while reading, it defines the problem
and reads as the problem object, which loading then evaluates to itself.  plev defines its problems
when it walks the forms read, so ``#.(make-problem a b c d)`` reads as ``(make-problem 'A 'B 'C 'D)``
with each argument's value: the same problem, defined once."""

from __future__ import annotations

from plev_cli.errors import Loc, ReadError
from plev_cli.shop2.lisp.compile import LispCompiler
from plev_cli.shop2.lisp.defs import build_library
from plev_cli.shop2.lisp.runtime import EvalError, Run, guarded, root_frame
from plev_cli.shop2.reader import QUOTE, SList

DEFINITIONS = ("MAKE-PROBLEM",)   # SHOP3's definitions that a read-time form may make (see above)


def read_time_value(form: object, loc: Loc) -> object:
    """The object ``#.form`` reads as; a form that fails or is refused is a ReadError at ``loc``."""
    if isinstance(form, SList) and form and form[0] in DEFINITIONS:
        args = [SList([QUOTE, _evaluate(arg, form.item_loc(j + 1))], form.item_loc(j + 1))
                for j, arg in enumerate(form[1:])]
        return SList([form[0], *args], form.loc, [form.item_loc(0), *(form.item_loc(j + 1) for j in range(len(args)))])
    return _evaluate(form, loc)


def _evaluate(form: object, loc: Loc) -> object:
    """A form's value, as the reader's data (lists as SList at ``loc``)."""
    library = build_library(())
    try:
        node = LispCompiler(library, None, "#.").compile(form, None, loc)
        value = guarded(lambda: node([], root_frame(), Run()))
    except EvalError as e:
        raise ReadError(f"read-time evaluation (#.): {e}", loc) from None
    return _as_read(value, loc)


def _as_read(value: object, loc: Loc) -> object:
    if isinstance(value, tuple):
        return SList([_as_read(v, loc) for v in value], loc, [loc] * len(value)) if value else "NIL"
    return value
