"""The reader: Common Lisp syntax SHOP2 files use, with positions for every error."""

from __future__ import annotations

from fractions import Fraction

import pytest

from plev_cli.errors import ReadError
from plev_cli.shop2.reader import LispString, read_string


def test_symbols_fold_to_upper_case_strings_keep_case():
    (form,) = read_string('(Foo ?bar "Mixed Case" :Key)')
    assert list(form) == ["FOO", "?BAR", "Mixed Case", ":KEY"]
    assert isinstance(form[2], LispString)


def test_numbers():
    (form,) = read_string("(1 -2 2.5 1.0d0 1e3 1/3 4/2 +5)")
    assert list(form) == [1, -2, 2.5, 1.0, 1000.0, Fraction(1, 3), 2, 5]


def test_comments_quote_function_and_dotted_lists():
    text = """; line comment
    #| block #| nested |# comment |#
    (a 'b #'< (?g . ?rest))"""
    (form,) = read_string(text)
    assert form[0] == "A"
    assert list(form[1]) == ["QUOTE", "B"]
    assert list(form[2]) == ["FUNCTION", "<"]
    assert list(form[3]) == ["?G"] and form[3].tail == "?REST"


def test_positions_of_lists_and_items():
    forms = read_string("(a\n  (b c))", "f.lisp")
    inner = forms[0][1]
    assert (inner.loc.line, inner.loc.col) == (2, 3)
    assert str(forms[0].item_loc(1)) == "f.lisp:2:3"


@pytest.mark.parametrize("text, where, what", [
    ("(a (b c)", "f.lisp:1:1", "unbalanced '('"),
    ("(a))", "f.lisp:1:4", "unbalanced ')'"),
    ('(a "open)', "f.lisp:1:4", "unterminated string"),
    ("#| never closed", "f.lisp:1:1", "unterminated #| comment"),
    ("(a . b c)", "f.lisp:1:8", "exactly one item after '.'"),
])
def test_errors_name_file_line_column(text, where, what):
    with pytest.raises(ReadError) as e:
        read_string(text, "f.lisp")
    assert str(e.value).startswith(where + ": ")
    assert what in str(e.value)
