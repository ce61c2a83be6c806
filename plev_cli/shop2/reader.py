"""A small Common Lisp reader for SHOP2 files, with positions.

Why not sexpdata (the design card's first choice): sexpdata 1.0.2 gives no positions, reads
``#|c|#`` as a symbol and a dotted pair as a ``.`` symbol.  SHOP2 needs all three, so this is
our own ~200-line reader.

What it reads: lists ``( … )`` with dotted tails ``(a . b)``, symbols (folded to upper case and
interned, as the Lisp reader does; ``|Foo|`` keeps case; a prefix naming a SHOP3 or Common Lisp
package is dropped, ``shop3:defdomain`` is DEFDOMAIN), keywords ``:foo`` (``":FOO"``),
strings ``"…"`` (kept as :class:`LispString`), integers, floats (``1.5``, ``1e3``, ``1.0d0``),
ratios (``1/3``), characters (hash-backslash: ``a``, ``Space``, ``Newline``) (:class:`LispChar`, CLHS 2.4.8.1 with the names of
13.1.7), ``'x`` → ``(QUOTE x)``, ``#'f`` → ``(FUNCTION f)``, backquote/comma →
``(QUASIQUOTE x)``/``(UNQUOTE x)``/``(UNQUOTE-SPLICING x)``, ``;`` and nested ``#| … |#`` comments.

Every list is an :class:`SList` that knows its own location and the location of each item.
Reading uses an explicit stack; forms may nest at most :data:`MAX_NESTING` levels (a deeper
form is a positioned error), so that every later stage can walk them without running out of
Python's stack.  ``#.form`` (read-time evaluation, CLHS 2.4.8.6) is evaluated by the caller's
``read_eval`` (the loader gives plev's own Lisp: :mod:`plev_cli.shop2.lisp.readeval`, its whitelist and
budgets); without one it is refused.  In ``#+feature``/``#-feature`` the only feature present is
``:plev``.
"""

from __future__ import annotations

import re
import sys
from bisect import bisect_right
from collections.abc import Callable, Iterable
from itertools import accumulate
from pathlib import Path
from typing import Any, NoReturn

from plev_cli import clock
from plev_cli.errors import Loc, ReadError
from plev_cli.records import Frozen, setfield
from plev_cli.shop2.inputs import InputRefused, read_input_text
from plev_cli.shop2.lisp.numbersyntax import parse_number

QUOTE = sys.intern("QUOTE")
FUNCTION = sys.intern("FUNCTION")
QUASIQUOTE = sys.intern("QUASIQUOTE")
UNQUOTE = sys.intern("UNQUOTE")
UNQUOTE_SPLICING = sys.intern("UNQUOTE-SPLICING")
NIL = sys.intern("NIL")

_DELIMS = set("()'`,\";")

# SHOP3 4.3.1's packages and their nicknames, and Common Lisp's: a prefix naming one of them is
# dropped, since plev has one namespace and these packages share the symbols a domain uses.
LISP_PACKAGES = frozenset((
    "SHOP3", "SHOP", "SHOP2", "SHOP3-USER", "SHOP-USER", "SHOP2-USER",
    "SHOP3.THEOREM-PROVER", "SHOPTHPR", "SHOP.THEOREM-PROVER", "SHOP3.UNIFIER", "SHOPUNIF", "SHOP2.UNIFIER",
    "SHOP.UNIFIER", "SHOP3.COMMON", "SHOP3CMN", "SHOP.COMMON", "SHOP2.COMMON",
    "COMMON-LISP", "CL", "COMMON-LISP-USER", "CL-USER"))
_WS = set(" \t\r\n\f\v")
# The reader scans with these (a character at a time only inside |symbols| and non-ASCII tokens):
# a run of whitespace, a ; comment up to its newline, a token's run of ordinary characters (up to
# whitespace, a delimiter or |), a string's run up to " or \, and the next #| or |# of a block comment.
_WS_RUN = re.compile(r"[ \t\r\n\f\v]+")
_PLAIN_RUN = re.compile(r"[^ \t\r\n\f\v()'`,\";|]*")
_STRING_RUN = re.compile(r'[^"\\]*')
_COMMENT_MARK = re.compile(r"\|#|#\|")
_ASCII_DIGIT = re.compile(r"[0-9]")


class LispString(str):
    """A string literal (symbols are plain interned ``str``)."""

    __slots__ = ()


class _Unplaced(Loc):
    """The location of a form built in code rather than read: false, so ``form.loc or default``
    picks the default, as for a form without a location."""

    __slots__ = ()

    def __bool__(self) -> bool:
        return False


UNPLACED: Loc = _Unplaced("<unplaced>")


class SList(list[Any]):
    """A Lisp list with positions: ``loc`` of the opening parenthesis, ``locs`` of each item,
    and ``tail`` for a dotted list ``(a b . tail)`` (``None`` for a proper list).  A list built
    in code without a location has :data:`UNPLACED` (false) instead.  Its items are any Lisp
    data (``Any``: each reader of a form tests what it needs)."""

    __slots__ = ("loc", "locs", "tail")

    def __init__(self, items: Iterable[object] = (), loc: Loc | None = None,
                 locs: Iterable[Loc | None] | None = None, tail: object = None):
        super().__init__(items)
        self.loc: Loc = loc if loc is not None else UNPLACED
        self.locs: list[Loc] = [x if x is not None else UNPLACED for x in locs] if locs is not None \
            else [self.loc] * len(self)
        self.tail = tail

    def item_loc(self, i: int) -> Loc:
        return self.locs[i] if 0 <= i < len(self.locs) else self.loc


MAX_NESTING = 200
CLOCK_EVERY = 4096   # tokens read between two looks at the --time-limit
_SKIPPED = object()
_NOTHING = object()
_MORE = object()


class _Open:
    """A form being read: a list (``head`` None) or a prefix such as ``'`` waiting for its form."""

    __slots__ = ("bearing", "has_tail", "head", "inner_loc", "item_loc", "items", "locs", "start", "tail",
                 "want_tail")

    def __init__(self, start: Loc, opener: str, inner_loc: Loc | None):
        self.start = start
        self.head = opener or None
        self.inner_loc = inner_loc
        self.items: list[object] = []
        self.locs: list[Loc | None] = []
        self.tail: object = None
        self.want_tail = False
        self.has_tail = False
        self.item_loc = start
        # whether the list's first item is on the line of its '(' (so its column says where the list
        # stands and a later line starting left of it, or at it, contradicts it being still open)
        self.bearing: bool | None = None


class LispChar(Frozen):
    """A Lisp character (read as hash, backslash, the character): equal, and eql, to the same character (CLHS 13.1.1)."""

    __slots__ = ("char",)
    char: str

    def __init__(self, char: str) -> None:
        setfield(self, "char", char)


# CLHS 13.1.7's names (Newline and Space standard, the others semi-standard), as SBCL reads them
CHAR_NAMES = {"NEWLINE": "\n", "SPACE": " ", "TAB": "\t", "PAGE": "\f", "RUBOUT": "\x7f", "LINEFEED": "\n",
              "RETURN": "\r", "BACKSPACE": "\b", "NUL": "\x00", "NULL": "\x00"}


ReadEval = Callable[[object, Loc], object]
"""``#.``'s evaluator: (the form read after ``#.``, its position) → the object read in its place."""


class _Evaluated(Frozen):
    """The object a ``#.form`` reads as."""

    __slots__ = ("value",)
    value: object

    def __init__(self, value: object) -> None:
        setfield(self, "value", value)


class _Reader:
    """Reads by position ``pos`` alone; a location's line and column come from where the lines
    start (a column counts characters, the first of a line is 1)."""

    def __init__(self, text: str, filename: str, read_eval: ReadEval | None = None):
        self.text = text
        self.filename = filename
        self.read_eval = read_eval
        self.pos = 0
        # where each line starts, in C loops (a generator over re.finditer took a second for 400,000 lines)
        self._line_starts = [0, *accumulate(map((1).__add__, map(len, text.split("\n")[:-1])))]
        self._last_loc = (-1, Loc(filename))
        self._token_line = 0
        self._ticks = CLOCK_EVERY
        # the first open '(' that a later line's indentation contradicted, and where: the likely culprit
        # when the file ends with a '(' never closed
        self._suspect: tuple[Loc, Loc] | None = None

    # -- low level -------------------------------------------------------------------
    def loc(self) -> Loc:
        pos = self.pos
        if self._last_loc[0] != pos:
            line = bisect_right(self._line_starts, pos)
            self._last_loc = (pos, Loc(self.filename, line, pos - self._line_starts[line - 1] + 1))
        return self._last_loc[1]

    def error(self, msg: str, loc: Loc | None = None) -> NoReturn:
        raise ReadError(msg, loc or self.loc())

    def peek(self) -> str:
        return self.text[self.pos] if self.pos < len(self.text) else ""

    def advance(self, n: int = 1) -> None:
        self.pos += n

    def skip_ws(self) -> None:
        text = self.text
        while self.pos < len(text):
            c = text[self.pos]
            if c in _WS:
                self.pos = _WS_RUN.match(text, self.pos).end()  # type: ignore[union-attr]  # c matches
            elif c == ";":
                newline = text.find("\n", self.pos)
                self.pos = len(text) if newline < 0 else newline
            elif c == "#" and text.startswith("#|", self.pos):
                self.block_comment()
            else:
                return

    def block_comment(self) -> None:
        start = self.loc()
        self.advance(2)
        depth = 1
        while depth:
            mark = _COMMENT_MARK.search(self.text, self.pos)
            if mark is None:
                self.pos = len(self.text)
                self.error("unterminated #| comment", start)
            depth += 1 if mark.group() == "#|" else -1
            self.pos = mark.end()

    # -- forms -----------------------------------------------------------------------
    def read_all(self) -> SList:
        forms, locs = [], []
        self.skip_ws()
        while self.pos < len(self.text):
            loc = self.loc()
            self._suspect = None  # a form that was read whole left nothing open, whatever its indentation
            form = self.read_form()
            if form is not _NOTHING:
                locs.append(loc)
                forms.append(form)
            self.skip_ws()
        return SList(forms, Loc(self.filename, 1, 1), locs)

    def read_form(self) -> object:
        """One form, read with an explicit stack (no recursion on the input's nesting)."""
        stack: list[_Open] = []
        while True:
            self.skip_ws()
            if stack and stack[-1].head is None:
                done = self.list_event(stack[-1])
                if done is not None:
                    stack.pop()
                    result = self.deliver(stack, done)
                    if result is not _MORE:
                        return result
                    continue
            start = self.loc()
            if start.line != self._token_line:
                self._token_line = start.line
                if stack and self._suspect is None:
                    self.check_indentation(stack, start)
            self._ticks -= 1
            if not self._ticks:   # the --time-limit covers reading a file of a million facts
                self._ticks = CLOCK_EVERY
                clock.check()
            opener = self.opener()
            if type(opener) is _Evaluated:
                result = self.deliver(stack, opener.value)
                if result is not _MORE:
                    return result
                continue
            if opener is _SKIPPED:
                self.skip_ws()
                if not stack and self.pos >= len(self.text):
                    return _NOTHING
                continue
            if opener is not None:
                if len(stack) >= MAX_NESTING:
                    self.error(f"forms nested deeper than {MAX_NESTING} levels (plev's documented limit)", start)
                stack.append(_Open(start, str(opener), self.loc() if opener else None))
                continue
            result = self.deliver(stack, self.read_atom_or_string())
            if result is not _MORE:
                return result

    def check_indentation(self, stack: list[_Open], start: Loc) -> None:
        """A line whose first form starts at or left of a still-open list's '(' (a list whose first item
        is on its own line) contradicts that list being open: remember the innermost such list."""
        for frame in reversed(stack):
            if frame.head is None and frame.bearing and frame.start.col >= start.col:
                self._suspect = (frame.start, start)
                return

    def unclosed(self, frame: _Open) -> NoReturn:
        """The end of the file with ``frame`` open: name the '(' the indentation says was left open."""
        if self._suspect is not None:
            opened, contradicted = self._suspect
            self.error(f"this ( is never closed (the form at {contradicted.line}:{contradicted.col} starts "
                       "while it is open)", opened)
        self.error("this ( is never closed (the file ends while it is open)", frame.start)

    def opener(self) -> object:
        """Consume ``(`` (gives "") or a prefix (gives QUOTE, FUNCTION, ...); None for an atom."""
        pos, text = self.pos, self.text
        c = text[pos] if pos < len(text) else ""
        if c == "":
            self.error("unexpected end of file")
        if c == "(":
            self.advance()
            return ""
        if c == ")":
            self.error("unbalanced ')'")
        if c in "'`,":
            self.advance()
            if c == "," and self.peek() == "@":
                self.advance()
                return UNQUOTE_SPLICING
            return {"'": QUOTE, "`": QUASIQUOTE, ",": UNQUOTE}[c]
        if c != "#":   # every other prefix starts with '#': an atom (most forms)
            return None
        if self.text.startswith("#'", self.pos):
            self.advance(2)
            return FUNCTION
        if self.text.startswith("#.", self.pos):
            return self.read_time_evaluation()
        if self.text.startswith("#\\", self.pos):
            return self.read_character()
        if self.text.startswith(("#+", "#-"), self.pos):
            return self.feature_conditional()
        return None

    def read_character(self) -> _Evaluated:
        """Hash-backslash x: the character x, whatever it is; a longer token names one (CLHS 2.4.8.1)."""
        start = self.loc()
        text = self.text
        first = self.pos + 2
        if first >= len(text):
            self.error("#\\ at the end of the file: it needs a character", start)
        end = first + 1
        while end < len(text) and text[end] not in _WS and text[end] not in _DELIMS:
            end += 1
        token = text[first:end]
        self.pos = end
        if len(token) == 1:
            return _Evaluated(LispChar(token))
        named = CHAR_NAMES.get(token.upper())
        if named is None:
            self.error(f"#\\{token}: no character has that name", start)
        return _Evaluated(LispChar(named))

    def read_time_evaluation(self) -> _Evaluated:
        """``#.form``: the form is read, then evaluated by ``read_eval``; its value is what is read."""
        if self.read_eval is None:
            self.error("read-time evaluation (#.) is not allowed here: plev evaluates it only in domain and "
                       "problem files, with its own Lisp")
        self.advance(2)
        self.skip_ws()
        start = self.loc()
        form = self.read_form()
        if form is _NOTHING:
            self.error("#. at the end of the file: it needs a form to evaluate", start)
        return _Evaluated(self.read_eval(form, start))

    def feature_conditional(self) -> object:
        """``#+feature form`` / ``#-feature form``: plev is not a Lisp image, so the only feature
        present is ``:plev``; a form that is skipped is read (it must be well formed) and dropped."""
        wanted = self.peek_at(1) == "+"
        self.advance(2)
        start = self.loc()
        present = self.feature_present(self.read_form(), start)
        if present != wanted:
            self.skip_ws()
            self.read_form()
        return _SKIPPED

    def peek_at(self, offset: int) -> str:
        index = self.pos + offset
        return self.text[index] if index < len(self.text) else ""

    def feature_present(self, expression: object, loc: Loc) -> bool:
        """A feature expression: a keyword, (:not x), (:and x...), (:or x...)."""
        if isinstance(expression, str) and not isinstance(expression, LispString):
            return expression.lstrip(":") == "PLEV"
        if isinstance(expression, SList) and expression and expression[0] in (":NOT", ":AND", ":OR", "NOT", "AND", "OR"):
            parts = [self.feature_present(e, loc) for e in expression[1:]]
            kind = expression[0].lstrip(":")
            return (not parts[0]) if kind == "NOT" and len(parts) == 1 else all(parts) if kind == "AND" else \
                any(parts) if kind == "OR" else self.error("(:not x) takes one feature expression", loc)
        self.error("a feature expression is a keyword, (:not x), (:and x ...) or (:or x ...)", loc)

    def read_atom_or_string(self) -> object:
        return self.read_string() if self.text.startswith('"', self.pos) else self.read_atom()

    def list_event(self, frame: _Open) -> SList | None:
        """At a list's next item: the finished list at ``)``, a dotted tail, or None to read an item."""
        pos, text = self.pos, self.text
        c = text[pos] if pos < len(text) else ""
        if c == "":
            self.unclosed(frame)
        if c == ")":
            self.advance()
            return SList(frame.items, frame.start, frame.locs, frame.tail)
        if frame.has_tail:
            self.error("a dotted list takes exactly one item after '.'")
        if c == "." and self._lone_dot():
            if not frame.items:
                self.error("a dotted list needs an item before '.'")
            self.advance()
            frame.want_tail = True
            self.skip_ws()
            if self.peek() == ")":
                self.error("a dotted list takes exactly one item after '.'")
        frame.item_loc = self.loc()
        if frame.bearing is None:
            frame.bearing = frame.item_loc.line == frame.start.line
        return None

    def deliver(self, stack: list[_Open], form: object) -> object:
        """Give a finished form to the frame below (wrapping prefixes); the form itself when the
        stack is empty, else _MORE."""
        while stack:
            top = stack[-1]
            if top.head is None:
                if top.want_tail:
                    top.tail, top.want_tail, top.has_tail = form, False, True
                else:
                    top.items.append(form)
                    top.locs.append(top.item_loc)
                return _MORE
            stack.pop()
            form = SList([top.head, form], top.start, [top.start, top.inner_loc])
        return form

    def _lone_dot(self) -> bool:
        nxt = self.text[self.pos + 1] if self.pos + 1 < len(self.text) else " "
        return nxt in _WS or nxt in _DELIMS

    def read_string(self) -> LispString:
        start = self.loc()
        text = self.text
        pos = self.pos + 1
        out: list[str] = []
        while True:
            run = _STRING_RUN.match(text, pos)
            out.append(run.group())  # type: ignore[union-attr]  # matches the empty string at least
            pos = run.end()  # type: ignore[union-attr]
            if pos >= len(text) or (text[pos] == "\\" and pos + 1 >= len(text)):
                self.pos = len(text)
                self.error("unterminated string", start)
            if text[pos] == '"':
                self.pos = pos + 1
                return LispString("".join(out))
            out.append(text[pos + 1])   # \x is x
            pos += 2

    def read_atom(self) -> object:
        start = self.loc()
        text = self.text
        end = _PLAIN_RUN.match(text, self.pos).end()  # type: ignore[union-attr]  # matches "" at least
        raw = text[self.pos:end]
        if raw and raw.isascii() and (end >= len(text) or text[end] != "|"):
            # the common token: no |escape|, ASCII (one upper-case character per character read)
            self.pos = end
            token = raw.upper()
            if _ASCII_DIGIT.search(token):   # without a digit no token is a number (parse_number)
                try:
                    number = parse_number(token)
                except ValueError as e:
                    self.error(str(e), start)
                if number is not None:
                    return number
            return sys.intern(_unqualified(token, token.find(":")))
        return self.read_escaped_atom(start)

    def read_escaped_atom(self, start: Loc) -> object:
        """A token with a ``|…|`` part or a non-ASCII character, a character at a time."""
        text = self.text
        chars: list[str] = []
        escaped = False
        marker = -1     # where an unescaped package marker ':' is in chars
        while self.pos < len(text):
            c = text[self.pos]
            if c == "|":
                escaped = True
                self.advance()
                while self.peek() != "|":
                    if self.peek() == "":
                        self.error("unterminated |symbol|", start)
                    chars.append(self.peek())
                    self.advance()
                self.advance()
                continue
            if c in _WS or c in _DELIMS:
                break
            if c == ":" and marker < 0:
                marker = len(chars)
            chars.append(c if escaped else c.upper())
            self.advance()
        token = "".join(chars)
        if not token:
            self.error(f"unexpected character {self.peek()!r}")
        if not escaped:
            try:
                number = parse_number(token)
            except ValueError as e:
                self.error(str(e), start)
            if number is not None:
                return number
        return sys.intern(_unqualified(token, marker))


def _unqualified(token: str, marker: int) -> str:
    """A symbol of a SHOP or Common Lisp package without its package prefix (``shop3:defdomain``
    and ``shop::x`` are DEFDOMAIN and X, the symbols a file in package SHOP-USER means); a symbol
    of any other package keeps its prefix (``ql:quickload`` stays QL:QUICKLOAD)."""
    if marker <= 0 or token[:marker] not in LISP_PACKAGES:
        return token
    name = token[marker + 2:] if token.startswith("::", marker) else token[marker + 1:]
    return name or token


def read_string(text: str, filename: str = "<string>", read_eval: ReadEval | None = None) -> SList:
    """All top-level forms of ``text`` as an SList (with their locations); ``read_eval`` evaluates
    ``#.`` forms (without it they are refused)."""
    return _Reader(text, filename, read_eval).read_all()


def read_file(path: str | Path, read_eval: ReadEval | None = None) -> SList:
    """All top-level forms of a file (``read_eval``: see ``read_string``).  A missing or
    unreadable file is a ReadError."""
    try:
        text = read_input_text(path, universal_newlines=True)
    except InputRefused as e:
        raise ReadError(str(e), Loc(str(path))) from None
    except FileNotFoundError:
        raise ReadError("no such file", Loc(str(path))) from None
    except IsADirectoryError:
        raise ReadError("is a directory, not a file", Loc(str(path))) from None
    except (OSError, UnicodeDecodeError) as e:
        raise ReadError(f"cannot read file: {e}", Loc(str(path))) from None
    return read_string(text, str(path), read_eval)
