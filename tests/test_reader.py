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
    ("(a (b c)", "f.lisp:1:1", "this ( is never closed (the file ends while it is open)"),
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


# One ')' missing inside a deeply nested form: the '(' whose column a later line contradicts is named,
# not the outermost form (which is what the end of the file finds open, since every later ')' pairs up
# one level too high).  Lines and columns counted by hand in the texts below.
MISSING_METHOD_CLOSE = """(defdomain d
  ((:operator (!a) () () ())
   (:method (m)
     ()
     ((!a))
   (:operator (!b) () () ())))
"""
# line 3 col 4 is "(:method"; line 6 col 4 "(:operator" starts at its column while it is open

MISSING_FORM_CLOSE_BEFORE_TOP_LEVEL = """(defdomain d
  ((:operator (!a) () () ())
   (:method (m)
     ()
     ((!a)))
  )
(defproblem p d () ((m)))
"""
# line 1 col 1 "(defdomain" is never closed: line 7's top-level "(defproblem" starts at column 1 while it is open


@pytest.mark.parametrize("text, where, contradicted", [
    (MISSING_METHOD_CLOSE, "f.lisp:3:4", "6:4"),
    (MISSING_FORM_CLOSE_BEFORE_TOP_LEVEL, "f.lisp:1:1", "7:1"),
])
def test_unclosed_paren_is_the_one_indentation_contradicts(text, where, contradicted):
    with pytest.raises(ReadError) as e:
        read_string(text, "f.lisp")
    assert str(e.value) == (f"{where}: this ( is never closed (the form at {contradicted} starts while it "
                            "is open)")


def test_a_form_read_whole_leaves_no_suspect_behind():
    # the first form is oddly indented ("b" at column 1 inside "(a") but balanced; the second is
    # unclosed and indented consistently, so the end of the file names its own '(' (line 3, column 1)
    with pytest.raises(ReadError) as e:
        read_string("(a\nb)\n(c (d)\n   (e)\n", "f.lisp")
    assert str(e.value) == "f.lisp:3:1: this ( is never closed (the file ends while it is open)"


def test_backquote_comma_and_splice():
    (form,) = read_string("`(a ,b ,@c)")
    assert form[0] == "QUASIQUOTE"
    assert [list(x) if isinstance(x, list) else x for x in form[1]] == ["A", ["UNQUOTE", "B"], ["UNQUOTE-SPLICING", "C"]]


def test_float_literals_are_single_floats_unless_written_double():
    # SEMANTICS 17: 0.1 is read as the single float nearest 0.1 (0.100000001490116...); 0.1d0 is a double
    (single, double) = read_string("(0.1 0.1d0)")[0]
    assert single == pytest.approx(0.10000000149011612, rel=0, abs=1e-17) and double == 0.1


def test_nesting_up_to_the_limit_reads_without_recursion():
    # the reader uses an explicit stack: MAX_NESTING levels read under Python's default recursion limit
    from plev_cli.shop2.reader import MAX_NESTING
    (form,) = read_string("(" * MAX_NESTING + ")" * MAX_NESTING)
    depth = 0
    while form:
        form, depth = form[0], depth + 1
    assert depth == MAX_NESTING - 1


@pytest.mark.parametrize("text, where, what", [
    # D1: deeper than the documented limit is one positioned error, at the first list too deep
    ("(" * 201 + ")" * 201, "f.lisp:1:201", "nested deeper than 200 levels"),
    ("'" * 300 + "x", "f.lisp:1:201", "nested deeper than 200 levels"),
    ("(" * 100_000, "f.lisp:1:201", "nested deeper than 200 levels"),
    # read-time evaluation never runs
    ('(a #.(run-program "/bin/sh"))', "f.lisp:1:4", "read-time evaluation (#.) is not allowed"),
    # D7, D9: numbers beyond their bounds
    ("(cost 1e39)", "f.lisp:1:7", "beyond single precision's range"),
    ("(cost 1d400)", "f.lisp:1:7", "beyond double precision's range"),
    ("(n " + "9" * 5000 + ")", "f.lisp:1:4", "more than 1000 digits"),
])
def test_limits_are_positioned_read_errors(text, where, what):
    with pytest.raises(ReadError) as e:
        read_string(text, "f.lisp")
    assert str(e.value).startswith(where + ": ") and what in str(e.value)


@pytest.mark.parametrize("text, expected", [
    # CLHS 2.4.8.17/18: #+ keeps the next form when the feature is present, #- when it is absent; plev
    # is not a Lisp image: its only feature is :plev
    ("(a #+sbcl b c)", ["A", "C"]),
    ("(a #-sbcl b c)", ["A", "B", "C"]),
    ("(a #+plev b c)", ["A", "B", "C"]),
    ("(a #+(or sbcl plev) b #+(and sbcl plev) c)", ["A", "B"]),
    ("(a #+(:not plev) b)", ["A"]),
])
def test_feature_conditionals(text, expected):
    (form,) = read_string(text)
    assert list(form) == expected


def test_prefixes_of_shop3_and_common_lisp_packages_are_dropped_others_kept():
    # SHOP3 4.3.1's packages and nicknames (shop3, shop, shop2, shop3-user, ...) and Common
    # Lisp's name the symbols a file in SHOP-USER means; a prefix after an escape is part of a name
    (form,) = read_string("(shop3:defdomain shop::x shop2::|Foo| cl:car common-lisp-user::y ql:quickload "
                          ":key #:pkg |a:b| asdf:load-system)")
    assert list(form) == ["DEFDOMAIN", "X", "Foo", "CAR", "Y", "QL:QUICKLOAD", ":KEY", "#:PKG", "a:b",
                          "ASDF:LOAD-SYSTEM"]
