"""What helpers print: ``print``, ``prin1``, ``princ``, ``pprint``, ``terpri``, ``fresh-line``,
``write-string``, ``write-line``, ``format t`` and SHOP3's ``print-current-state``.

SHOP3 prints them on its standard output; plev's standard output carries the plans, so they go
to an :class:`Output` (standard error by default, nothing under ``-q``).  Each returns what
CLHS 22.3/22.4 says: ``print``/``prin1``/``princ`` their object, ``pprint`` no value (NIL here),
``terpri`` NIL, ``fresh-line`` whether it wrote a newline, ``write-string``/``write-line`` the
string.  A stream argument may be omitted, ``t``, ``nil`` or one of the standard stream
variables (:data:`STREAMS`); every one of them is the same output.  Nothing here opens, reads
or writes a file."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable

from plev_cli.shop2.lisp.silence import silent
from plev_cli.shop2.lisp.values import NIL, T, fmt, fmt_readably
from plev_cli.shop2.reader import LispString


class Stream:
    """A standard stream variable's value: a name and nothing else (it writes to the Output)."""

    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name

    def __repr__(self) -> str:
        return f"#<STREAM {self.name}>"


STREAMS = {name: Stream(name) for name in ("*STANDARD-OUTPUT*", "*ERROR-OUTPUT*", "*TRACE-OUTPUT*",
                                           "*TERMINAL-IO*", "*DEBUG-IO*", "*QUERY-IO*")}


class Output:
    """Where a domain's printing goes: ``write`` (standard error when None, looked up at each
    write so that a redirected stream is honoured), nothing while ``silent`` or while the command
    line silences every domain's output (``plev -q``, :mod:`silence`); ``at_line_start``
    for ``fresh-line`` and ``~&``."""

    __slots__ = ("sink", "silent", "at_line_start")

    def __init__(self, sink: Callable[[str], object] | None = None, silent: bool = False):
        self.sink, self.silent, self.at_line_start = sink, silent, True

    def write(self, text: str) -> None:
        if not text:
            return
        self.at_line_start = text.endswith("\n")
        if self.silent or silent():
            return
        if self.sink is not None:
            self.sink(text)
        else:
            sys.stderr.write(text)
            sys.stderr.flush()

    def fresh_line(self) -> bool:
        """A newline unless at the start of a line; whether one was written."""
        if self.at_line_start:
            return False
        self.write("\n")
        return True


def check_stream(stream: object, name: str) -> None:
    """A TypeError unless ``stream`` is one plev writes to (t, nil, a standard stream)."""
    if stream not in ("T", NIL) and not isinstance(stream, Stream):
        raise TypeError(f"{name}: {fmt(stream)} is not an output stream (plev writes only to t, nil and the "
                        f"standard streams; a domain file cannot open files)")


def printers(output: Output) -> dict[str, Callable[..., object]]:
    """The printing functions, writing to ``output``."""
    def print_(x: object, stream: object = NIL) -> object:
        check_stream(stream, "PRINT")
        output.write("\n" + fmt_readably(x) + " ")
        return x

    def prin1(x: object, stream: object = NIL) -> object:
        check_stream(stream, "PRIN1")
        output.write(fmt_readably(x))
        return x

    def princ(x: object, stream: object = NIL) -> object:
        check_stream(stream, "PRINC")
        output.write(fmt(x))
        return x

    def pprint(x: object, stream: object = NIL) -> object:
        check_stream(stream, "PPRINT")
        output.write("\n" + fmt_readably(x))
        return NIL

    def terpri(stream: object = NIL) -> object:
        check_stream(stream, "TERPRI")
        output.write("\n")
        return NIL

    def fresh_line(stream: object = NIL) -> object:
        check_stream(stream, "FRESH-LINE")
        return T if output.fresh_line() else NIL

    def write_string(text: object, stream: object = NIL, *bounds: object) -> object:
        check_stream(stream, "WRITE-STRING")
        output.write(_string(text, "WRITE-STRING"))
        return text

    def write_line(text: object, stream: object = NIL, *bounds: object) -> object:
        check_stream(stream, "WRITE-LINE")
        output.write(_string(text, "WRITE-LINE") + "\n")
        return text

    return {"PRINT": print_, "PRIN1": prin1, "PRINC": princ, "PPRINT": pprint, "TERPRI": terpri,
            "FRESH-LINE": fresh_line, "WRITE-STRING": write_string, "WRITE-LINE": write_line}


def _string(text: object, name: str) -> str:
    if not isinstance(text, LispString):
        raise TypeError(f"{name}: {fmt_readably(text)} is not a string")
    return str(text)


def format_to(output: Output, text: str) -> None:
    """What ``(format t ...)`` wrote (``format_nil``'s string): a leading ``~&`` was turned into a
    newline there, here it is one only when not at the start of a line."""
    output.write(text)


def state_text(atoms: Iterable[object]) -> str:
    """SHOP3's ``print-current-state`` layout: a newline, each atom on a tab-indented line, a
    blank line."""
    return "\n" + "".join("\t" + fmt(atom) + "\n" for atom in atoms) + "\n"
