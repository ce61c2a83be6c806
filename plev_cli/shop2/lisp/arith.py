"""Arithmetic of the Lisp whitelist: integers, ratios (``Fraction``) and floats, with bounds.

Results are bounded so that no evaluation can exhaust memory or print ``inf``: an integer or
ratio may have at most :data:`MAX_DIGITS` decimal digits, a float must be finite.  Past either
bound the function raises ``ArithmeticError`` and the evaluator reports it, positioned.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from fractions import Fraction

from plev_cli.shop2.lisp.floats import float_result, like, to_single
from plev_cli.shop2.lisp.values import fmt, is_number, lbool

Number = int | float | Fraction
MAX_DIGITS = 1000
_MAX_INT = 10 ** MAX_DIGITS
_SMALL = 2 ** 64


def number(x: object, fname: str) -> Number:
    """``x`` if it is a number, else a TypeError naming the function."""
    if not is_number(x):
        raise TypeError(f"{fname}: {fmt(x)} is not a number")
    return x


def bounded(x: Number) -> Number:
    """``x`` normalised (a whole ratio becomes an integer) and checked against the bounds."""
    if isinstance(x, Fraction):
        if abs(x.numerator) >= _MAX_INT or x.denominator >= _MAX_INT:
            raise ArithmeticError(f"a ratio with more than {MAX_DIGITS} digits")
        if x.denominator == 1:
            return x.numerator
    elif isinstance(x, float):
        if math.isinf(x) or math.isnan(x):
            raise ArithmeticError("the result is not a finite float")
    elif abs(x) >= _MAX_INT:
        raise ArithmeticError(f"an integer with more than {MAX_DIGITS} digits")
    return x


def _float_op(op: Callable[[Number, Number], Number], a: Number, b: Number) -> Number:
    if isinstance(a, float) or isinstance(b, float):
        return float_result(op, a, b)
    return op(a, b)


def add(*args: object) -> Number:
    """``+``."""
    if len(args) == 2 and type(args[0]) is int and type(args[1]) is int:   # the common case, fast
        total = args[0] + args[1]
        if -_MAX_INT < total < _MAX_INT:
            return total
    result: Number = 0
    for x in args:
        result = bounded(_float_op(lambda p, q: p + q, result, number(x, "+")))
    return result


def sub(first: object, *args: object) -> Number:
    """``-``: negation with one argument."""
    if len(args) == 1 and type(first) is int and type(args[0]) is int:   # the common case, fast
        difference = first - args[0]
        if -_MAX_INT < difference < _MAX_INT:
            return difference
    result = number(first, "-")
    if not args:
        return bounded(like(result, -result) if isinstance(result, float) else -result)
    for x in args:
        result = bounded(_float_op(lambda p, q: p - q, result, number(x, "-")))
    return result


def mul(*args: object) -> Number:
    """``*``."""
    if len(args) == 2 and type(args[0]) is int and type(args[1]) is int and -_SMALL < args[0] < _SMALL \
            and -_SMALL < args[1] < _SMALL:   # the common case, fast: far within the bound
        return args[0] * args[1]
    product: Number = 1
    for x in args:
        factor = number(x, "*")
        if not isinstance(product, float) and not isinstance(factor, float) and product and factor:
            if _digits(product) + _digits(factor) > MAX_DIGITS + 2:
                raise ArithmeticError(f"an integer with more than {MAX_DIGITS} digits")
        product = bounded(_float_op(lambda p, q: p * q, product, factor))
    return product


def _digits(x: Number) -> int:
    if isinstance(x, Fraction):
        return max(_digits(x.numerator), _digits(x.denominator))
    return max(1, int(abs(x)).bit_length() * 30103 // 100000 + 1)


def div(first: object, *args: object) -> Number:
    """``/``: exact on integers and ratios; reciprocal with one argument."""
    result = number(first, "/")
    if not args:
        result, args = 1, (first,)
    for x in args:
        y = number(x, "/")
        if y == 0:
            raise ZeroDivisionError("/: division by zero")
        if isinstance(result, float) or isinstance(y, float):
            result = bounded(_float_op(lambda p, q: p / q, result, y))
        else:
            result = bounded(Fraction(result) / Fraction(y))
    return result


def compare(op: Callable[[Number, Number], bool], name: str) -> Callable[..., object]:
    """A comparison of all neighbouring pairs (``<``, ``=``, ...)."""
    def compared(*args: object) -> object:
        if len(args) == 2:
            a, b = args
            if (type(a) is int or type(a) is float) and (type(b) is int or type(b) is float):
                return "T" if op(a, b) else ()
        numbers = [number(x, name) for x in args]
        return lbool(all(op(numbers[i], numbers[i + 1]) for i in range(len(numbers) - 1)))
    return compared


def not_equal(*args: object) -> object:
    """``/=``: all different."""
    for x in args:
        number(x, "/=")
    return lbool(all(args[i] != args[j] for i in range(len(args)) for j in range(i + 1, len(args))))


def floor(dividend: object, by: object = 1) -> int:
    """``floor`` (first value only)."""
    x, divisor = number(dividend, "FLOOR"), number(by, "FLOOR")
    if divisor == 0:
        raise ZeroDivisionError("floor: division by zero")
    if isinstance(x, float) or isinstance(divisor, float):
        return math.floor(float_result(lambda p, q: p / q, x, divisor))
    return math.floor(Fraction(x) / Fraction(divisor))


def _log10(x: int | Fraction) -> float:
    """log10 of the larger of |numerator| and denominator: a power's digits are about power * this
    (10^600 has 601 digits; _digits(10) = 2 would say 1,200)."""
    fraction = Fraction(x)
    return math.log10(max(abs(fraction.numerator), fraction.denominator))


def expt(base_value: object, power_value: object) -> Number:
    """``expt``: exact for rational bases and integer powers, within the bounds."""
    base, power = number(base_value, "EXPT"), number(power_value, "EXPT")
    if isinstance(power, int) and not isinstance(base, float):
        if base not in (0, 1, -1) and abs(power) * _log10(base) > MAX_DIGITS + 1:   # digits of the result, bounded
            raise ArithmeticError(f"an integer with more than {MAX_DIGITS} digits")   # before it is computed
        if base == 0 and power < 0:
            raise ZeroDivisionError("expt: division by zero")
        return bounded(Fraction(base) ** power)
    try:
        result = float_result(lambda p, q: p ** q, base, power)
    except ZeroDivisionError:
        raise ArithmeticError("the result is not a finite float") from None
    return bounded(result)


def sqrt(value: object) -> Number:
    """``sqrt`` of a non-negative number."""
    x = number(value, "SQRT")
    if x < 0:
        raise ArithmeticError("sqrt of a negative number is complex, which plev does not support")
    try:
        return bounded(like(x, math.sqrt(x)))
    except OverflowError:
        raise ArithmeticError("the result is not a finite float") from None


def to_float(value: object) -> Number:
    """``float``."""
    x = number(value, "FLOAT")
    if isinstance(x, float):
        return x
    try:
        return bounded(to_single(float(x)))
    except OverflowError:
        raise ArithmeticError("the result is not a finite float") from None


def rem(dividend: object, divisor: object) -> Number:
    """``rem``: the remainder with the sign of the dividend."""
    a, b = number(dividend, "REM"), number(divisor, "REM")
    if b == 0:
        raise ZeroDivisionError("rem: division by zero")
    if isinstance(a, float) or isinstance(b, float):
        return float_result(math.fmod, a, b)
    remainder = (a if a >= 0 else -a) % (b if b >= 0 else -b)   # abs() of a union types as object
    return bounded(remainder if a >= 0 else -remainder)


def mod(dividend: object, divisor: object) -> Number:
    """``mod``: the remainder with the sign of the divisor."""
    a, b = number(dividend, "MOD"), number(divisor, "MOD")
    if b == 0:
        raise ZeroDivisionError("mod: division by zero")
    if isinstance(a, float) or isinstance(b, float):
        return bounded(float_result(lambda p, q: p % q, a, b))
    return bounded(a % b)
