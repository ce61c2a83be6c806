"""Run-time values of the Lisp in domain files, and how they print and compare.

Symbols are upper-case ``str``, strings :class:`~plev_cli.shop2.reader.LispString`, NIL and the
empty list ``()``, lists tuples, numbers ``int``/``float``/``Fraction``.  A dotted list
``(a b . 7)`` is the tuple ``("A", "B", ".", 7)``: the dot before the last element, as plev's
terms and SHOP3's recorded plans write it (the reader never makes a symbol named ``.``).  Lisp truth: everything
but ``()`` is true; predicates return ``"T"`` or ``()``.
"""

from __future__ import annotations

import math
import struct
from fractions import Fraction
from typing import TypeAlias, TypeGuard

from plev_cli.shop2.lisp.floats import DoubleFloat
from plev_cli.shop2.reader import CHAR_NAMES, LispChar, LispString

T = "T"
NIL = ()
Number: TypeAlias = int | float | Fraction
DOT = "."


def is_dotted(x: object) -> bool:
    """A dotted list ``(a ... . z)``: a tuple whose next-to-last element is the dot."""
    return isinstance(x, tuple) and len(x) >= 3 and x[-2] == DOT


def dotted(items: tuple[object, ...], tail: object) -> tuple[object, ...]:
    """``items`` followed by ``tail``: a proper list when the tail is a list[object], else dotted."""
    return items + tail if isinstance(tail, tuple) else items + (DOT, tail)


def lbool(condition: bool) -> object:
    """A Python truth value as Lisp's T or NIL."""
    return T if condition else NIL


def truthy(x: object) -> bool:
    """Lisp truth: everything but NIL."""
    return x != NIL and x is not None


def is_number(x: object) -> TypeGuard[Number]:
    """A Lisp number (never a Python bool)."""
    return isinstance(x, (int, float, Fraction)) and not isinstance(x, bool)


def fmt(x: object) -> str:
    """Print a runtime value the way Lisp's ``princ`` would (upper-case symbols, NIL, (a b))."""
    t = type(x)
    if t is str or t is int:   # a symbol or an integer, the usual (Fraction's isinstance is slow: an ABC)
        return str(x)
    if isinstance(x, float) and t is float:
        return short_float(x)
    if isinstance(x, tuple):
        return "NIL" if not x else "(" + " ".join(fmt(y) for y in x) + ")"
    if isinstance(x, LispChar):   # princ: the character itself
        return x.char
    if isinstance(x, Fraction):
        return f"{x.numerator}/{x.denominator}"
    if isinstance(x, DoubleFloat):
        return repr(float(x)).replace("e", "d") if "e" in repr(float(x)) else repr(float(x)) + "d0"
    if isinstance(x, float):
        return short_float(x)
    return str(x)


def fmt_readably(x: object) -> str:
    """Print a runtime value the way ``prin1`` would: strings in double quotes."""
    if type(x) is str:   # a symbol
        return x
    if isinstance(x, LispString):
        return '"' + x.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(x, tuple) and x:
        return "(" + " ".join(fmt_readably(y) for y in x) + ")"
    if type(x) is LispChar:
        return char_readably(x)
    return fmt(x)


def char_readably(c: LispChar) -> str:
    """``prin1`` of a character as SBCL prints it: hash, backslash, then a graphic character itself
    (space too), else its name (Newline)."""
    if c.char.isprintable():
        return "#\\" + c.char
    name = next((n for n, v in CHAR_NAMES.items() if v == c.char), None)
    return "#\\" + (name.capitalize() if name else f"U+{ord(c.char):04X}")


def short_float(x: float) -> str:
    """The shortest decimal that reads back as the same single-precision float: SHOP3 reads
    float literals as single floats and prints them that way (0.1 + 0.2 → 0.3)."""
    # Fast path (see ``single``): a shortest repr of at most 6 digits in fixed-point range is the
    # single float's shortest form too
    if x == 0.0 or 1e-3 <= abs(x) < 1e7:
        text = repr(x)
        if len(text) <= 7:
            return text
    if math.isnan(x) or math.isinf(x):
        return repr(x)
    try:
        target = struct.unpack("f", struct.pack("f", x))[0]
    except OverflowError:   # beyond single precision: print the double
        return repr(x)
    if math.isinf(target):   # a finite double beyond single range (a sum of large costs): the double
        return repr(x)
    for digits in range(1, 10):
        text = f"{target:.{digits}g}"
        if struct.unpack("f", struct.pack("f", float(text)))[0] == target:
            return _lisp_float_text(text, digits)
    return repr(target)


def _lisp_float_text(text: str, digits: int) -> str:
    """A shortest decimal (``digits`` significant) in Lisp's print form: fixed point from 10^-3
    to 10^7 (``10.0``, not Python's ``1e+01``), else ``1.0e7`` / ``1.5e-5``."""
    value = float(text)
    if value == 0 or 1e-3 <= abs(value) < 1e7:
        return repr(value)   # the same digits: a shorter repr would have been found first
    mantissa, exponent = f"{value:.{digits - 1}e}".split("e")
    if "." not in mantissa:
        mantissa += ".0"
    return f"{mantissa}e{int(exponent)}"


def single(x: float) -> float:
    """The float that SHOP3 would print for x (single precision, shortest form; a double stays)."""
    if isinstance(x, DoubleFloat):
        return float(x)
    # Fast path: a double whose shortest repr has at most 6 significant digits (a repr of at most 7
    # characters, in the normal single range) reads back from single precision as itself — every
    # 6-digit decimal names a distinct single — so it is already the shortest form SHOP3 prints.
    if (x == 0.0 or 1e-37 < abs(x) < 1e38) and len(repr(x)) <= 7:
        return x
    return float(short_float(x))


def eql(a: object, b: object) -> bool:
    """Lisp's ``eql``: same symbol, same number of the same type, or both NIL; a string is eql
    only to itself (CLHS eql: two strings of the same characters may be different objects)."""
    if isinstance(a, LispString) or isinstance(b, LispString):
        return a is b
    if type(a) is not type(b) and not (isinstance(a, str) and isinstance(b, str)):
        return False
    if isinstance(a, tuple):
        return a == () and b == ()
    return a == b


def equal(a: object, b: object) -> bool:
    """Lisp's ``equal``: structure, strings by content."""
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(equal(x, y) for x, y in zip(a, b))
    if isinstance(a, LispString) and isinstance(b, LispString):
        return str(a) == str(b)
    return eql(a, b)


def equalp(a: object, b: object) -> bool:
    """Lisp's ``equalp``: numbers by value, strings ignoring case, structure."""
    if is_number(a) and is_number(b):
        return a == b
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(equalp(x, y) for x, y in zip(a, b))
    if isinstance(a, str) and isinstance(b, str):
        return a.upper() == b.upper()
    if type(a) is LispChar and type(b) is LispChar:   # characters as char-equal compares them
        return a.char.upper() == b.char.upper()
    return a == b
