"""Characters (CLHS 13): the comparisons ``char=`` ... (any number of arguments; ``char-equal`` and kin
ignore case), ``char-upcase``/``char-downcase``, ``char-code``/``code-char`` (codes are Unicode code
points, as in SBCL), the predicates ``characterp``, ``alpha-char-p``, ``alphanumericp``,
``upper-case-p``, ``lower-case-p``, ``graphic-char-p``, ``digit-char-p`` (the digit's weight in a
radix, default 10, or NIL), ``digit-char``, and ``char``/``schar`` of a string (a character of it)."""

from __future__ import annotations

from collections.abc import Callable

from plev_cli.shop2.lisp.values import NIL, fmt_readably
from plev_cli.shop2.reader import LispChar, LispString


def _char(x: object, name: str) -> str:
    if type(x) is LispChar:
        return x.char
    raise TypeError(f"{name}: {fmt_readably(x)} is not a character")


def _truth(b: bool) -> object:
    return "T" if b else NIL


def comparison(name: str, test: Callable[[str, str], bool], fold: bool) -> Callable[..., object]:
    """``char=`` and kin: true when every adjacent pair passes (``char/=``: every pair differs)."""
    def compared(*chars: object) -> object:
        if not chars:
            raise TypeError(f"{name}: needs at least one character")
        codes = [_char(c, name) for c in chars]
        if fold:
            codes = [c.lower() for c in codes]
        if name in ("CHAR/=", "CHAR-NOT-EQUAL"):
            return _truth(len(set(codes)) == len(codes))
        return _truth(all(test(a, b) for a, b in zip(codes, codes[1:])))
    return compared


def char_code(c: object) -> int:
    return ord(_char(c, "CHAR-CODE"))


def code_char(code: object) -> object:
    if not isinstance(code, int) or isinstance(code, bool) or not 0 <= code < 0x110000:
        raise TypeError(f"code-char: {fmt_readably(code)} is not a character code")
    return LispChar(chr(code))


def digit_char_p(c: object, radix: object = 10) -> object:
    """The weight of the digit in ``radix`` (2–36), or NIL (CLHS digit-char-p)."""
    if not isinstance(radix, int) or isinstance(radix, bool) or not 2 <= radix <= 36:
        raise TypeError(f"digit-char-p: radix {fmt_readably(radix)} is not an integer from 2 to 36")
    ch = _char(c, "DIGIT-CHAR-P")
    weight = int(ch) if ch.isascii() and ch.isdigit() else \
        ord(ch.upper()) - ord("A") + 10 if ch.isascii() and ch.isalpha() else 99
    return weight if weight < radix else NIL


def digit_char(weight: object, radix: object = 10) -> object:
    """The character of a digit's weight in ``radix``, upper case, or NIL (CLHS digit-char)."""
    if not isinstance(weight, int) or isinstance(weight, bool) or not isinstance(radix, int) \
            or isinstance(radix, bool) or not 2 <= radix <= 36 or weight < 0:
        raise TypeError(f"digit-char: {fmt_readably(weight)} in radix {fmt_readably(radix)}")
    return LispChar("0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ"[weight]) if weight < radix else NIL


def char_of(text: object, index: object) -> object:
    """``(char string index)``: the character at ``index`` (CLHS char)."""
    if not isinstance(text, LispString):
        raise TypeError(f"char: {fmt_readably(text)} is not a string")
    if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(text):
        raise TypeError(f"char: index {fmt_readably(index)} is outside the string {fmt_readably(text)}")
    return LispChar(text[index])


def _predicate(name: str, test: Callable[[str], bool]) -> Callable[[object], object]:
    return lambda c: _truth(test(_char(c, name)))


FUNCTIONS: dict[str, Callable[..., object]] = {
    "CHAR=": comparison("CHAR=", lambda a, b: a == b, False),
    "CHAR/=": comparison("CHAR/=", lambda a, b: a != b, False),
    "CHAR<": comparison("CHAR<", lambda a, b: a < b, False),
    "CHAR>": comparison("CHAR>", lambda a, b: a > b, False),
    "CHAR<=": comparison("CHAR<=", lambda a, b: a <= b, False),
    "CHAR>=": comparison("CHAR>=", lambda a, b: a >= b, False),
    "CHAR-EQUAL": comparison("CHAR-EQUAL", lambda a, b: a == b, True),
    "CHAR-NOT-EQUAL": comparison("CHAR-NOT-EQUAL", lambda a, b: a != b, True),
    "CHAR-LESSP": comparison("CHAR-LESSP", lambda a, b: a < b, True),
    "CHAR-GREATERP": comparison("CHAR-GREATERP", lambda a, b: a > b, True),
    "CHAR-UPCASE": lambda c: LispChar(_char(c, "CHAR-UPCASE").upper()[:1]),
    "CHAR-DOWNCASE": lambda c: LispChar(_char(c, "CHAR-DOWNCASE").lower()[:1]),
    "CHAR-CODE": char_code, "CHAR-INT": char_code, "CODE-CHAR": code_char,
    "CHARACTERP": lambda x: _truth(type(x) is LispChar),
    "ALPHA-CHAR-P": _predicate("ALPHA-CHAR-P", str.isalpha),
    "ALPHANUMERICP": _predicate("ALPHANUMERICP", str.isalnum),
    "UPPER-CASE-P": _predicate("UPPER-CASE-P", str.isupper),
    "LOWER-CASE-P": _predicate("LOWER-CASE-P", str.islower),
    "GRAPHIC-CHAR-P": _predicate("GRAPHIC-CHAR-P", str.isprintable),
    "DIGIT-CHAR-P": digit_char_p, "DIGIT-CHAR": digit_char,
    "CHAR": char_of, "SCHAR": char_of,
}
