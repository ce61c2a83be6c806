"""The Lisp that ``call``, ``eval``, ``assign`` and cost expressions may use: an explicit
whitelist implemented in Python.  Nothing in a domain file is ever executed as Python or shell.

Runtime values: symbols are upper-case ``str``, NIL and the empty list are ``()``, lists are
tuples, numbers are ``int``/``float``/``Fraction``.  Lisp truth: everything but ``()`` is true;
predicates return ``"T"`` or ``()``.

Domain-specific functions are registered Python functions::

    from plev_cli.shop2.lisp import register
    @register("DISTANCE")
    def distance(a, b): ...

``EXTENSIONS`` is the plain dict behind it; ``FUNCTIONS`` holds the standard whitelist.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Callable

T = "T"
NIL = ()


def lbool(x: bool):
    return T if x else NIL


def truthy(x) -> bool:
    return x != NIL and x is not None


def _num(x, fname):
    if isinstance(x, bool) or not isinstance(x, (int, float, Fraction)):
        raise TypeError(f"{fname}: {fmt(x)} is not a number")
    return x


def _norm(x):
    if isinstance(x, Fraction) and x.denominator == 1:
        return x.numerator
    return x


def _add(*a):
    return _norm(sum((_num(x, "+") for x in a), 0))


def _sub(x, *a):
    _num(x, "-")
    if not a:
        return -x
    for y in a:
        x = x - _num(y, "-")
    return _norm(x)


def _mul(*a):
    r = 1
    for x in a:
        r = r * _num(x, "*")
    return _norm(r)


def _div(x, *a):
    _num(x, "/")
    if not a:
        a, x = (x,), 1
    for y in a:
        _num(y, "/")
        if y == 0:
            raise ZeroDivisionError("/: division by zero")
        if isinstance(x, int) and isinstance(y, int) or isinstance(x, Fraction) or isinstance(y, Fraction):
            if isinstance(x, float) or isinstance(y, float):
                x = x / y
            else:
                x = Fraction(x) / Fraction(y)
        else:
            x = x / y
    return _norm(x)


def _cmp(op: Callable[[object, object], bool], name: str):
    def f(*a):
        for x in a:
            _num(x, name)
        return lbool(all(op(a[i], a[i + 1]) for i in range(len(a) - 1)))
    return f


def _neq(*a):
    for x in a:
        _num(x, "/=")
    return lbool(len(set(a)) == len(a))


def _listify(x, fname):
    if x == NIL:
        return ()
    if not isinstance(x, tuple):
        raise TypeError(f"{fname}: {fmt(x)} is not a list")
    return x


def _car(x):
    x = _listify(x, "CAR")
    return x[0] if x else NIL


def _cdr(x):
    x = _listify(x, "CDR")
    return x[1:] if x else NIL


def _nth(n, x):
    x = _listify(x, "NTH")
    return x[n] if 0 <= n < len(x) else NIL


def _cons(a, b):
    b = _listify(b, "CONS")
    return (a,) + b


def _append(*lists):
    out = ()
    for lst in lists:
        out += _listify(lst, "APPEND")
    return out


def _member(x, lst):
    lst = _listify(lst, "MEMBER")
    for i, y in enumerate(lst):
        if eql(x, y):
            return lst[i:]
    return NIL


def eql(a, b) -> bool:
    if type(a) is not type(b) and not (isinstance(a, str) and isinstance(b, str)):
        return False
    if isinstance(a, tuple):
        return a == () and b == ()
    return a == b


def equal(a, b) -> bool:
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(equal(x, y) for x, y in zip(a, b))
    return eql(a, b)


def equalp(a, b) -> bool:
    if isinstance(a, (int, float, Fraction)) and isinstance(b, (int, float, Fraction)):
        return a == b
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(equalp(x, y) for x, y in zip(a, b))
    if isinstance(a, str) and isinstance(b, str):
        return a.upper() == b.upper()
    return a == b


def _floor(x, d=1):
    return math.floor(Fraction(x) / Fraction(d)) if not isinstance(x, float) and not isinstance(d, float) else math.floor(x / d)


FUNCTIONS: dict[str, Callable] = {
    "+": _add, "-": _sub, "*": _mul, "/": _div,
    "=": _cmp(lambda a, b: a == b, "="), "/=": _neq,
    "<": _cmp(lambda a, b: a < b, "<"), ">": _cmp(lambda a, b: a > b, ">"),
    "<=": _cmp(lambda a, b: a <= b, "<="), ">=": _cmp(lambda a, b: a >= b, ">="),
    "1+": lambda x: _num(x, "1+") + 1, "1-": lambda x: _num(x, "1-") - 1,
    "ABS": lambda x: abs(_num(x, "ABS")),
    "MIN": lambda *a: min(_num(x, "MIN") for x in a), "MAX": lambda *a: max(_num(x, "MAX") for x in a),
    "MOD": lambda a, b: _num(a, "MOD") % _num(b, "MOD"),
    "REM": lambda a, b: int(math.fmod(_num(a, "REM"), _num(b, "REM"))) if isinstance(a, int) and isinstance(b, int) else math.fmod(a, b),
    "FLOOR": _floor, "CEILING": lambda x: math.ceil(_num(x, "CEILING")),
    "ROUND": lambda x: round(_num(x, "ROUND")), "TRUNCATE": lambda x: math.trunc(_num(x, "TRUNCATE")),
    "SQRT": lambda x: math.sqrt(_num(x, "SQRT")), "EXPT": lambda a, b: _norm(Fraction(a) ** b) if isinstance(a, (int, Fraction)) and isinstance(b, int) else a ** b,
    "FLOAT": lambda x: float(_num(x, "FLOAT")),
    "ZEROP": lambda x: lbool(_num(x, "ZEROP") == 0), "PLUSP": lambda x: lbool(_num(x, "PLUSP") > 0),
    "MINUSP": lambda x: lbool(_num(x, "MINUSP") < 0),
    "EVENP": lambda x: lbool(_num(x, "EVENP") % 2 == 0), "ODDP": lambda x: lbool(_num(x, "ODDP") % 2 == 1),
    "NUMBERP": lambda x: lbool(isinstance(x, (int, float, Fraction)) and not isinstance(x, bool)),
    "INTEGERP": lambda x: lbool(isinstance(x, int)),
    "SYMBOLP": lambda x: lbool(isinstance(x, str) or x == NIL),
    "ATOM": lambda x: lbool(not isinstance(x, tuple) or x == NIL),
    "LISTP": lambda x: lbool(isinstance(x, tuple)),
    "CONSP": lambda x: lbool(isinstance(x, tuple) and x != NIL),
    "NULL": lambda x: lbool(x == NIL), "NOT": lambda x: lbool(x == NIL),
    "EQ": lambda a, b: lbool(eql(a, b)), "EQL": lambda a, b: lbool(eql(a, b)),
    "EQUAL": lambda a, b: lbool(equal(a, b)), "EQUALP": lambda a, b: lbool(equalp(a, b)),
    "CAR": _car, "FIRST": _car, "CDR": _cdr, "REST": _cdr,
    "SECOND": lambda x: _nth(1, x), "THIRD": lambda x: _nth(2, x), "FOURTH": lambda x: _nth(3, x),
    "NTH": _nth, "NTHCDR": lambda n, x: _listify(x, "NTHCDR")[n:] or NIL,
    "LAST": lambda x: _listify(x, "LAST")[-1:] or NIL,
    "CONS": _cons, "LIST": lambda *a: tuple(a), "LIST*": lambda *a: tuple(a[:-1]) + _listify(a[-1], "LIST*"),
    "APPEND": _append, "REVERSE": lambda x: tuple(reversed(_listify(x, "REVERSE"))),
    "LENGTH": lambda x: len(_listify(x, "LENGTH")) if not isinstance(x, str) or x == NIL else len(x),
    "MEMBER": _member,
    "REMOVE": lambda x, lst: tuple(y for y in _listify(lst, "REMOVE") if not eql(x, y)),
    "POSITION": lambda x, lst: next((i for i, y in enumerate(_listify(lst, "POSITION")) if eql(x, y)), NIL),
    "FIND": lambda x, lst: next((y for y in _listify(lst, "FIND") if eql(x, y)), NIL),
    "UNION": lambda a, b: _listify(a, "UNION") + tuple(y for y in _listify(b, "UNION") if not any(eql(y, x) for x in a)),
    "INTERSECTION": lambda a, b: tuple(x for x in _listify(a, "INTERSECTION") if any(eql(x, y) for y in _listify(b, "INTERSECTION"))),
    "SET-DIFFERENCE": lambda a, b: tuple(x for x in _listify(a, "SET-DIFFERENCE") if not any(eql(x, y) for y in _listify(b, "SET-DIFFERENCE"))),
    "SUBSETP": lambda a, b: lbool(all(any(eql(x, y) for y in _listify(b, "SUBSETP")) for x in _listify(a, "SUBSETP"))),
    "ASSOC": lambda k, al: next((p for p in _listify(al, "ASSOC") if isinstance(p, tuple) and p and eql(p[0], k)), NIL),
    "IDENTITY": lambda x: x,
}

# Domain-specific extension functions: name (upper case) -> Python callable.
EXTENSIONS: dict[str, Callable] = {}


def register(name: str):
    """Decorator: make a Python function callable from domains as ``(name args…)``."""
    def deco(fn):
        EXTENSIONS[name.upper()] = fn
        return fn
    return deco


def lookup(name: str) -> Callable | None:
    return EXTENSIONS.get(name) or FUNCTIONS.get(name)


def fmt(x) -> str:
    """Print a runtime value the way Lisp would (upper-case symbols, NIL, (a b))."""
    if isinstance(x, tuple):
        return "NIL" if not x else "(" + " ".join(fmt(y) for y in x) + ")"
    if isinstance(x, Fraction):
        return f"{x.numerator}/{x.denominator}"
    if isinstance(x, float):
        return short_float(x)
    return str(x)


def short_float(x: float) -> str:
    """The shortest decimal that reads back as the same single-precision float: SHOP3 reads
    float literals as single floats and prints them that way (0.1 + 0.2 → 0.3)."""
    import struct
    if math.isnan(x) or math.isinf(x):
        return repr(x)
    target = struct.unpack("f", struct.pack("f", x))[0]
    for digits in range(1, 10):
        s = f"{target:.{digits}g}"
        if struct.unpack("f", struct.pack("f", float(s)))[0] == target:
            if "e" not in s and "." not in s:
                s += ".0"
            return s
    return repr(target)


def single(x: float) -> float:
    """The float that SHOP3 would print for x (single precision, shortest form)."""
    return float(short_float(x))
