"""The whitelist: the one list of the Lisp functions a domain file may call.

Nothing in a domain file is ever executed as Python or shell.  A call is allowed when its
function is in :data:`FUNCTIONS` or :data:`HIGHER_ORDER` below, is defined in the domain file
(``defun``, ``flet``, ``labels``, ``lambda``), or is a Python extension the user registered on
the command line (:mod:`plev_cli.shop2.extensions`); the evaluator resolves every call when the
file is loaded, and a call of anything else is refused, with :func:`refusal`'s reason, when
planning reaches it (:mod:`plev_cli.shop2.lisp.refusals`).  The special forms (``let``,
``loop``, ``format``, ``intern`` ...) are listed in :mod:`plev_cli.shop2.lisp.forms`; the printing
functions, which write to the library's output, in :mod:`plev_cli.shop2.lisp.output`.

Every function here is pure: it reads its arguments and returns a value (a hash table given to
``(setf gethash)``, ``remhash`` or ``clrhash`` is changed, as in Lisp).  Values: see
:mod:`plev_cli.shop2.lisp.values`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from fractions import Fraction

from plev_cli.shop2.lisp import arith as ar
from plev_cli.shop2.lisp import chars as ch
from plev_cli.shop2.lisp import conses as cs
from plev_cli.shop2.lisp import hashtables as ht
from plev_cli.shop2.lisp import library as ll
from plev_cli.shop2.lisp import sequences as sq
from plev_cli.shop2.lisp import strings as st
from plev_cli.shop2.lisp.values import (
    NIL,
    Number,
    T,
    eql,
    equal,
    equalp,
    fmt,
    fmt_readably,
    is_number,
    lbool,
    short_float,
    single,
    truthy,
)
from plev_cli.shop2.reader import LispString

check_format = ll.check_format
format_nil = ll.format_nil
symbol_from_string = ll.symbol_from_string

__all__ = ["FUNCTIONS", "HIGHER_ORDER", "NIL", "T", "check_format", "eql", "equal", "equalp", "fmt", "fmt_readably",
           "format_nil", "is_number", "lbool", "lookup", "short_float", "single", "symbol_from_string", "truthy"]


def _unary(fn: Callable[[Number], Number], name: str) -> Callable[[object], object]:
    """A numeric function of one argument, checked and bounded."""
    return lambda x: ar.bounded(fn(ar.number(x, name)))


def _is_symbol(x: object) -> bool:
    return x == NIL or (isinstance(x, str) and not isinstance(x, LispString))


_ARITHMETIC: dict[str, Callable[..., object]] = {
    "+": ar.add, "-": ar.sub, "*": ar.mul, "/": ar.div,
    "=": ar.compare(lambda a, b: a == b, "="), "/=": ar.not_equal,
    "<": ar.compare(lambda a, b: a < b, "<"), ">": ar.compare(lambda a, b: a > b, ">"),
    "<=": ar.compare(lambda a, b: a <= b, "<="), ">=": ar.compare(lambda a, b: a >= b, ">="),
    "1+": lambda x: ar.add(x, 1), "1-": lambda x: ar.sub(x, 1),
    "ABS": _unary(abs, "ABS"),  # type: ignore[arg-type]  # abs is generic in SupportsAbs[T]: no T fits a union
    "MIN": lambda x, *a: min(ar.number(y, "MIN") for y in (x,) + a),
    "MAX": lambda x, *a: max(ar.number(y, "MAX") for y in (x,) + a),
    "MOD": ar.mod, "REM": ar.rem, "FLOOR": ar.floor,
    "CEILING": lambda x, d=1: -ar.floor(ar.sub(x), d), "ROUND": _unary(round, "ROUND"),
    "TRUNCATE": _unary(math.trunc, "TRUNCATE"), "SQRT": ar.sqrt, "EXPT": ar.expt, "FLOAT": ar.to_float,
    "ZEROP": lambda x: lbool(ar.number(x, "ZEROP") == 0), "PLUSP": lambda x: lbool(ar.number(x, "PLUSP") > 0),
    "MINUSP": lambda x: lbool(ar.number(x, "MINUSP") < 0),
    "EVENP": lambda x: lbool(ar.number(x, "EVENP") % 2 == 0), "ODDP": lambda x: lbool(ar.number(x, "ODDP") % 2 == 1),
}

_PREDICATES: dict[str, Callable[..., object]] = {
    "NUMBERP": lambda x: lbool(is_number(x)), "INTEGERP": lambda x: lbool(isinstance(x, int) and not isinstance(x, bool)),
    "FLOATP": lambda x: lbool(isinstance(x, float)), "RATIONALP": lambda x: lbool(isinstance(x, (int, Fraction))),
    "SYMBOLP": lambda x: lbool(_is_symbol(x)), "STRINGP": lambda x: lbool(isinstance(x, LispString)),
    "KEYWORDP": lambda x: lbool(_is_symbol(x) and x != NIL and x.startswith(":")),
    # SHOP3's own predicate (exported by SHOP3, called from domains): a symbol whose name begins with ?
    "VARIABLEP": lambda x: lbool(_is_symbol(x) and x != NIL and x.startswith("?")),
    "ATOM": lambda x: lbool(not isinstance(x, tuple) or x == NIL), "LISTP": lambda x: lbool(isinstance(x, tuple)),
    "CONSP": lambda x: lbool(isinstance(x, tuple) and x != NIL), "NULL": lambda x: lbool(x == NIL),
    "NOT": lambda x: lbool(x == NIL), "ENDP": lambda x: lbool(ll.as_list(x, "ENDP") == ()),
    "EQ": lambda a, b: lbool(eql(a, b)), "EQL": lambda a, b: lbool(eql(a, b)),
    "EQUAL": lambda a, b: lbool(equal(a, b)), "EQUALP": lambda a, b: lbool(equalp(a, b)),
}

_LISTS: dict[str, Callable[..., object]] = {
    "CAR": ll.car, "FIRST": ll.car, "CDR": ll.cdr, "REST": ll.cdr,
    "CAAR": lambda x: ll.car(ll.car(x)), "CADR": lambda x: ll.nth(1, x), "CDDR": lambda x: ll.cdr(ll.cdr(x)),
    "CDAR": lambda x: ll.cdr(ll.car(x)), "CADDR": lambda x: ll.nth(2, x),
    "SECOND": lambda x: ll.nth(1, x), "THIRD": lambda x: ll.nth(2, x), "FOURTH": lambda x: ll.nth(3, x),
    "FIFTH": lambda x: ll.nth(4, x), "NTH": ll.nth, "NTHCDR": ll.nthcdr,
    "LAST": ll.last, "BUTLAST": lambda x: ll.as_list(x, "BUTLAST")[:-1] or NIL,
    "CONS": ll.cons, "LIST": lambda *a: tuple(a), "LIST*": ll.list_star,
    "APPEND": ll.append, "REVERSE": ll.reverse, "NREVERSE": ll.reverse, "COPY-LIST": lambda x: ll.as_list(x, "COPY-LIST"),
    "LENGTH": ll.length, "SUBSEQ": ll.subseq, "ELT": ll.elt,
    "IDENTITY": lambda x: x, "VALUES": lambda x=NIL, *more: x,
}

_STRINGS: dict[str, Callable[..., object]] = {
    "STRING": ll.string_of, "PRINC-TO-STRING": ll.string_of,
    "PRIN1-TO-STRING": lambda x: LispString(fmt_readably(x)), "SYMBOL-NAME": ll.symbol_name,
    "STRING-UPCASE": lambda x: LispString(ll.string_of(x).upper()),
    "STRING-DOWNCASE": lambda x: LispString(ll.string_of(x).lower()),
    "CONCATENATE": ll.concatenate, "PARSE-INTEGER": ll.parse_integer,
    "STRING=": ll.string_compare(lambda a, b: a == b, False, "STRING="),
    "STRING-EQUAL": ll.string_compare(lambda a, b: a == b, True, "STRING-EQUAL"),
}

# name (upper case) → Python function of the Lisp arguments
FUNCTIONS: dict[str, Callable[..., object]] = {**_ARITHMETIC, **_PREDICATES, **_LISTS, **_STRINGS, **st.FUNCTIONS,
                                               **cs.FUNCTIONS, **ht.FUNCTIONS, **ch.FUNCTIONS}

# The commonest calls of the keyword-taking functions, without keywords, as plain functions: a
# precondition's (member ?x ?list) runs without the higher-order machinery (fast_top's path).
FUNCTIONS.update({name: sq.without_keywords(fn, arity) for name, fn, arity in (
    ("MEMBER", cs.member, 2), ("ASSOC", cs.assoc, 2), ("RASSOC", cs.rassoc, 2), ("FIND", sq.HIGHER_ORDER["FIND"], 2),
    ("POSITION", sq.HIGHER_ORDER["POSITION"], 2), ("COUNT", sq.HIGHER_ORDER["COUNT"], 2),
    ("REMOVE", sq.HIGHER_ORDER["REMOVE"], 2), ("REMOVE-DUPLICATES", sq.remove_duplicates, 1),
    ("UNION", cs.HIGHER_ORDER["UNION"], 2), ("INTERSECTION", cs.HIGHER_ORDER["INTERSECTION"], 2),
    ("SET-DIFFERENCE", cs.HIGHER_ORDER["SET-DIFFERENCE"], 2), ("SUBSETP", cs.HIGHER_ORDER["SUBSETP"], 2),
    ("ADJOIN", cs.adjoin, 2))})

# name → function(apply, *arguments): functions that call their function arguments
HIGHER_ORDER: dict[str, Callable[..., object]] = {
    "MAPCAR": ll.mapcar, "SOME": lambda apply, f, x: ll.mapc_some(apply, f, x, True, "SOME"),
    "EVERY": lambda apply, f, x: ll.mapc_some(apply, f, x, False, "EVERY"),
    "NOTANY": lambda apply, f, x: lbool(not truthy(ll.mapc_some(apply, f, x, True, "NOTANY"))),
    "NOTEVERY": lambda apply, f, x: lbool(not truthy(ll.mapc_some(apply, f, x, False, "NOTEVERY"))),
    **sq.HIGHER_ORDER, **cs.HIGHER_ORDER, **ht.HIGHER_ORDER,
}


# Why a function outside the whitelist is refused, for the functions people's files call most
# (the error names it when planning reaches the call; see docs/lisp.md).
_FILES = "a domain file cannot read or write files"
_PROGRAMS = "a domain file cannot run programs or reach the operating system"
_CODE = "a domain file cannot load, read or compile code"
_PLANNER = "it is SHOP3's planner entry point: plev runs the planner itself, a domain file cannot start it"
_PATHS = "it computes a file's path: plev never computes paths or reads another file from a domain file"
REFUSED: dict[str, str] = {
    **dict.fromkeys(("OPEN", "WITH-OPEN-FILE", "WITH-OPEN-STREAM", "PROBE-FILE", "DELETE-FILE", "RENAME-FILE",
                     "DIRECTORY", "ENSURE-DIRECTORIES-EXIST", "FILE-LENGTH", "READ-LINE", "READ-CHAR", "READ-BYTE",
                     "WRITE-BYTE", "CLOSE", "DRIBBLE", "UIOP:READ-FILE-STRING", "UIOP:READ-FILE-FORMS"), _FILES),
    **dict.fromkeys(("RUN-PROGRAM", "SB-EXT:RUN-PROGRAM", "UIOP:RUN-PROGRAM", "UIOP:LAUNCH-PROGRAM", "SHELL",
                     "SB-EXT:POSIX-GETENV", "UIOP:GETENV", "SB-EXT:EXIT", "SB-EXT:QUIT", "UIOP:QUIT", "EXIT",
                     "QUIT"), _PROGRAMS),
    **dict.fromkeys(("LOAD", "COMPILE", "COMPILE-FILE", "READ", "READ-FROM-STRING", "REQUIRE", "QL:QUICKLOAD",
                     "ASDF:LOAD-SYSTEM", "ASDF:OOS", "MACROEXPAND", "COERCE-TO-FUNCTION", "SYMBOL-FUNCTION",
                     "FDEFINITION", "SET-MACRO-CHARACTER"), _CODE),
    **dict.fromkeys(("MERGE-PATHNAMES", "MAKE-PATHNAME", "PATHNAME", "TRUENAME", "PARSE-NAMESTRING", "NAMESTRING",
                     "ASDF:SYSTEM-RELATIVE-PATHNAME", "ASDF:SYSTEM-SOURCE-DIRECTORY", "UIOP:MERGE-PATHNAMES*",
                     "UIOP:SUBPATHNAME"), _PATHS),
    **dict.fromkeys(("DEFUN", "DEFMACRO", "DEFPARAMETER", "DEFVAR", "DEFCONSTANT"),
                    "definitions belong at the top level of the file, where plev loads them"),
    **dict.fromkeys(("FIND-PLANS", "SHOP:FIND-PLANS", "SHOP3:FIND-PLANS", "FIND-PLANS-STACK", "SHOP3:FIND-PLANS-STACK",
                     "SHOP-TRACE", "SHOP-UNTRACE", "DEFDOMAIN", "DEFPROBLEM", "MAKE-PROBLEM"), _PLANNER),
}
NOT_IN_WHITELIST = "it is neither in plev's Lisp whitelist, nor defined in the domain file, nor a registered extension"


def refusal(name: str) -> str:
    """Why a call of ``name`` (a function plev's Lisp does not have) is refused."""
    return f"function {name} is not allowed: {REFUSED.get(name, NOT_IN_WHITELIST)}"


def lookup(name: str) -> Callable[..., object] | None:
    """The whitelisted plain function ``name``, or None."""
    return FUNCTIONS.get(name)
