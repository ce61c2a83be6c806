"""Floats as SHOP3's Lisp has them (SEMANTICS 17): a literal such as ``1.5`` or ``1e3`` is a
single float, and every operation on single floats (or a single float and a rational) rounds
its result to single precision; a ``1.0d0`` literal is a double (:class:`DoubleFloat`), and an
operation with a double gives a double.  A plain Python ``float`` holds a single-float value."""

from __future__ import annotations

import math
import struct
from collections.abc import Callable
from fractions import Fraction

_SINGLE = struct.Struct("f")


class DoubleFloat(float):
    """A double-precision float (written with a d/l exponent marker)."""

    __slots__ = ()


def to_single(x: float | Fraction) -> float:
    """``x`` rounded to single precision; beyond its range an ArithmeticError."""
    try:
        rounded: float = _SINGLE.unpack(_SINGLE.pack(x))[0]
    except OverflowError:
        raise ArithmeticError("the result is beyond single-float range") from None
    if math.isinf(rounded) and not math.isinf(x):
        raise ArithmeticError("the result is beyond single-float range")
    return rounded


def float_result(op: Callable[[float, float], float | Fraction], a: float | Fraction, b: float | Fraction) -> float:
    """``op`` on two numbers of which at least one is a float, rounded as SHOP3 rounds."""
    double = isinstance(a, DoubleFloat) or isinstance(b, DoubleFloat)
    try:
        result = op(float(a), float(b))
    except OverflowError:
        raise ArithmeticError("the result is not a finite float") from None
    if isinstance(result, complex):   # (expt -8.0 1/3): CL's answer is a complex number
        raise ArithmeticError("the result is a complex number, which plev does not support")
    return DoubleFloat(result) if double else to_single(result)


def like(model: object, result: float) -> float:
    """``result`` in the float format of ``model`` (a one-argument function's float result)."""
    return DoubleFloat(result) if isinstance(model, DoubleFloat) else to_single(result)
