"""String functions of CLHS 16 beyond those in :mod:`plev_cli.shop2.lisp.library`: the
ordering comparisons (which return the index where the strings first differ, or NIL), the
trims, ``string-capitalize``, ``search``.  A symbol stands for its name, as a string designator
does, and so does a character; a character bag is a string or a list of characters."""

from __future__ import annotations

import os
from collections.abc import Callable

from plev_cli.shop2.lisp.library import as_list, string_of
from plev_cli.shop2.lisp.values import NIL, eql, fmt_readably
from plev_cli.shop2.reader import LispChar, LispString


def _text(x: object, name: str) -> str:
    if type(x) is LispChar:   # a character designates the string of itself (CLHS glossary: string designator)
        return x.char
    if isinstance(x, LispString) or (isinstance(x, str) or x == NIL):
        return str(string_of(x))
    raise TypeError(f"{name}: {fmt_readably(x)} is not a string designator")


def ordering(name: str, fold: bool, accept: Callable[[int], bool]) -> Callable[[object, object], object]:
    """``string<`` and kin: the mismatch index if ``accept(sign)`` holds for the comparison's
    sign (-1, 0, 1), else NIL (CLHS 16.2 string=: "the mismatch-index")."""
    def compared(a: object, b: object) -> object:
        x, y = _text(a, name), _text(b, name)
        if fold:
            x, y = x.lower(), y.lower()
        index = len(os.path.commonprefix([x, y]))
        sign = (x > y) - (x < y)
        return index if accept(sign) else NIL
    return compared


def trim(name: str, left: bool, right: bool) -> Callable[[object, object], LispString]:
    """``string-trim``/``-left-trim``/``-right-trim`` with the bag as a string."""
    def trimmed(bag: object, text: object) -> LispString:
        chars = _text(bag, name) if not isinstance(bag, tuple) else "".join(_text(c, name) for c in as_list(bag, name))
        s = _text(text, name)
        if left:
            s = s.lstrip(chars)
        if right:
            s = s.rstrip(chars)
        return LispString(s)
    return trimmed


def capitalize(x: object) -> LispString:
    """``string-capitalize``: each word (a run of letters and digits) with a capital first letter."""
    out, in_word = [], False
    for c in _text(x, "STRING-CAPITALIZE"):
        out.append((c.lower() if in_word else c.upper()) if c.isalnum() else c)
        in_word = c.isalnum()
    return LispString("".join(out))


def search(needle: object, haystack: object) -> object:
    """``search`` (eql): the index of the first occurrence of ``needle`` in ``haystack``, or NIL."""
    if isinstance(needle, LispString) and isinstance(haystack, LispString):
        found = str(haystack).find(str(needle))
        return found if found >= 0 else NIL
    small, big = as_list(needle, "SEARCH"), as_list(haystack, "SEARCH")
    for i in range(len(big) - len(small) + 1):
        if all(eql(a, b) for a, b in zip(small, big[i:])):
            return i
    return NIL


FUNCTIONS: dict[str, Callable[..., object]] = {
    "STRING<": ordering("STRING<", False, lambda s: s < 0), "STRING>": ordering("STRING>", False, lambda s: s > 0),
    "STRING<=": ordering("STRING<=", False, lambda s: s <= 0), "STRING>=": ordering("STRING>=", False, lambda s: s >= 0),
    "STRING/=": ordering("STRING/=", False, lambda s: s != 0),
    "STRING-LESSP": ordering("STRING-LESSP", True, lambda s: s < 0),
    "STRING-GREATERP": ordering("STRING-GREATERP", True, lambda s: s > 0),
    "STRING-NOT-EQUAL": ordering("STRING-NOT-EQUAL", True, lambda s: s != 0),
    "STRING-TRIM": trim("STRING-TRIM", True, True), "STRING-LEFT-TRIM": trim("STRING-LEFT-TRIM", True, False),
    "STRING-RIGHT-TRIM": trim("STRING-RIGHT-TRIM", False, True), "STRING-CAPITALIZE": capitalize,
    "SEARCH": search, "WRITE-TO-STRING": lambda x: LispString(fmt_readably(x)),
}
