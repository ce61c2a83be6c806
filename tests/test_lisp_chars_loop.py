"""Characters (CLHS 2.4.8.1, 13) and loop's ``into``/``initially`` (CLHS 6.1.3, 6.1.7.2) in plev's Lisp.

Each expectation is the standard's meaning, and where SBCL chooses (printing a space with prin1, a
maximize that never ran), what SBCL 2.2.9 (SHOP3's Lisp here) printed for the same form."""

from __future__ import annotations

import pytest

from plev_cli.errors import ReadError
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.compile import LispCompiler
from plev_cli.shop2.lisp.defs import build_library
from plev_cli.shop2.lisp.runtime import Run, guarded, root_frame
from plev_cli.shop2.reader import LispChar, read_string


def printed(text: str) -> str:
    """prin1 of the value of the form ``text``."""
    (form,) = read_string(text)
    node = LispCompiler(build_library(()), None, "test").compile(form, None, form.loc)
    return lisp.fmt_readably(guarded(lambda: node([], root_frame(), Run())))


@pytest.mark.parametrize("text, chars", [
    (r"(#\a #\Z #\( #\; #\Space #\newline #\Tab)", ["a", "Z", "(", ";", " ", "\n", "\t"]),
])
def test_the_reader_reads_characters_and_their_names(text, chars):
    (form,) = read_string(text)
    assert list(form) == [LispChar(c) for c in chars]


def test_an_unknown_character_name_is_a_positioned_read_error():
    with pytest.raises(ReadError, match=r"f.lisp:1:4: #\\bogus: no character has that name"):
        read_string(r"(a #\bogus)", "f.lisp")


@pytest.mark.parametrize("form, value", [
    (r"(char-code #\a)", "97"), (r"(code-char 65)", r"#\A"), (r"(char-code #\Space)", "32"),
    (r"(char-code #\Newline)", "10"),
    (r"(char-upcase #\a)", r"#\A"), (r"(char-downcase #\B)", r"#\b"), (r"(char-upcase #\1)", r"#\1"),
    (r"(char= #\a #\a)", "T"), (r"(char= #\a #\A)", "NIL"), (r"(char< #\a #\b #\c)", "T"),
    (r"(char< #\a #\c #\b)", "NIL"), (r"(char/= #\a #\b #\a)", "NIL"), (r"(char/= #\a #\b #\c)", "T"),
    (r"(char-equal #\a #\A)", "T"), (r"(char>= #\b #\b #\a)", "T"),
    (r"(alpha-char-p #\1)", "NIL"), (r"(alpha-char-p #\x)", "T"), (r"(alphanumericp #\_)", "NIL"),
    (r"(upper-case-p #\A)", "T"), (r"(lower-case-p #\A)", "NIL"),
    (r"(digit-char-p #\7)", "7"), (r"(digit-char-p #\a 16)", "10"), (r"(digit-char-p #\z)", "NIL"),
    (r"(digit-char 11 16)", r"#\B"),
    (r"(characterp #\Space)", "T"), (r'(characterp "a")', "NIL"),
    (r'(char "abc" 1)', r"#\b"), (r'(schar "abc" 0)', r"#\a"),
    (r"(eql #\a #\a)", "T"), (r"(equal #\a #\A)", "NIL"), (r"(equalp #\a #\A)", "T"),
    (r"(string #\z)", '"z"'), (r"(princ-to-string #\a)", '"a"'),
    (r"(prin1-to-string #\Space)", r'"#\\ "'),   # SBCL prints a graphic character itself, space too
    (r"(prin1-to-string #\Newline)", r'"#\\Newline"'),
    (r"(list #\a #\Newline)", r"(#\a #\Newline)"),
])
def test_character_functions(form, value):
    assert printed(form) == value


@pytest.mark.parametrize("form, value", [
    # into: the variable is the loop's, seen by finally; the loop itself returns NIL (CLHS 6.1.3)
    ("(loop for x in (list 1 2 3) sum x into s collect x into c finally (return (list s c)))", "(6 (1 2 3))"),
    ("(loop for x in (list 1 2) sum x into s)", "NIL"),
    ("(loop for x in (list 1 2 3) collect x into c count (oddp x) into k finally (return (list c k)))",
     "((1 2 3) 2)"),
    ("(loop for x in (list 3 1 2) maximize x into m minimize x into lo finally (return (list m lo)))", "(3 1)"),
    ("(loop for x in (list 1 2 3) when (oddp x) collect x into odd finally (return odd))", "(1 3)"),
    ("(loop for x in nil maximize x into m finally (return m))", "0"),   # SBCL starts it at 0
    # initially: once, after with, before the first iteration (CLHS 6.1.7.2)
    ("(loop with n = 2 for x in (list 1 2) initially (setq n (* n 10)) sum x into s finally (return (list n s)))",
     "(20 3)"),
    ("(loop with seen = nil for x in (list 1 2) initially (push 0 seen) do (push x seen) finally (return seen))",
     "(2 1 0)"),
])
def test_loop_into_and_initially(form, value):
    assert printed(form) == value


@pytest.mark.parametrize("form, value", [
    # CLHS 6.1.2.1.1: without from (or downfrom), an arithmetic for counts up from 0
    ("(loop for i below 3 collect i)", "(0 1 2)"),
    ("(loop for i to 3 collect i)", "(0 1 2 3)"),
    ("(loop for i upto 4 by 2 collect i)", "(0 2 4)"),
])
def test_loop_for_without_from_counts_from_zero(form, value):
    assert printed(form) == value
