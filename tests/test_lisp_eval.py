"""The safe Lisp evaluator, one special form and one lambda-list kind at a time.

Each expectation is Common Lisp's meaning of the form (CLHS), worked out by hand in the
comment; a domain file defines the helpers and an operator ``(!r ?r)`` binds the value with
``assign``, so every case also goes through the planner as a domain uses it."""

from __future__ import annotations

import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest

from plev_cli.errors import DomainError, PlanningError
from plev_cli.shop2.compiler import compile_domain
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.compile import LispCompiler
from plev_cli.shop2.lisp.defs import build_library
from plev_cli.shop2.lisp.runtime import Run, guarded, root_frame
from plev_cli.shop2.model import load_source
from plev_cli.shop2.reader import LispString, read_string
from plev_cli.shop2.search import SearchOptions, find_plans


def source_of(text: str, tmp_path):
    path = tmp_path / "domain.lisp"
    path.write_text(text)
    return load_source(path)


def value_of(helpers: str, expression: str, tmp_path):
    """The value of ``expression`` as an assign in an operator's precondition."""
    text = f"""{helpers}
(defdomain d ((:operator (!r ?r) ((assign ?r {expression})) () () 0)))
(defproblem p d () ((!r ?r)))"""
    src = source_of(text, tmp_path)
    (plan,) = list(find_plans(compile_domain(src.domains[0]), src.problems[0]))
    return plan.steps[0][1]


def direct(helpers: str, expression: str):
    """The value of ``expression`` evaluated outside any clause (as a defparameter would be)."""
    library = build_library(tuple(read_string(helpers)))
    form = read_string(expression)[0]
    node = LispCompiler(library, None, "test").compile(form, None, form.loc)
    return guarded(lambda: node([], root_frame(), Run()))


# -- special forms ------------------------------------------------------------------------------

@pytest.mark.parametrize("expression, expected", [
    ("(if (> 2 1) 'yes 'no)", "YES"),
    ("(if nil 'yes)", ()),                                   # no else: NIL
    ("(when (> 2 1) 1 2 3)", 3),                             # the last body form
    ("(unless (> 2 1) 1)", ()),
    ("(cond ((= 1 2) 'a) ((+ 1 1)) (t 'c))", 2),           # a clause without body gives its test
    ("(case 3 (1 'one) ((2 3) 'two-or-three) (otherwise 'other))", "TWO-OR-THREE"),
    ("(case 'z (a 1) (t 9))", 9),
    ("(and 1 2 3)", 3), ("(and 1 nil 3)", ()), ("(or nil 2 3)", 2), ("(or nil nil)", ()),
    ("(not nil)", "T"), ("(progn 1 2)", 2), ("(quote (a b))", ("A", "B")),
    ("(let ((a 1) (b 2)) (+ a b))", 3),
    ("(let ((a 1)) (let ((a 2) (b a)) b))", 1),              # let: inits see the outer a
    ("(let* ((a 1) (b (+ a 1))) b)", 2),                     # let*: sequential
    ("(flet ((sq (x) (* x x))) (sq 5))", 25),
    ("(labels ((fact (n) (if (< n 2) 1 (* n (fact (- n 1)))))) (fact 5))", 120),
    ("(destructuring-bind (a (b c) &optional (d 4)) '(1 (2 3)) (list a b c d))", (1, 2, 3, 4)),
    ("(let ((s 0)) (dolist (x '(1 2 3) s) (incf s x)))", 6),
    ("(let ((s nil)) (dotimes (i 3 s) (push i s)))", (2, 1, 0)),
    ("(funcall #'+ 1 2)", 3), ("(funcall (lambda (x) (* 2 x)) 4)", 8),
    ("(apply #'+ 1 '(2 3))", 6), ("(funcall 'max 1 5 2)", 5),
    ("(mapcar #'1+ '(1 2 3))", (2, 3, 4)),
    ("(reduce #'+ '(1 2 3 4))", 10),
    ("(sort '(3 1 2) #'<)", (1, 2, 3)),
    ("(remove-if-not #'evenp '(1 2 3 4))", (2, 4)),
    ("(intern \"ROBOT-1\")", "ROBOT-1"),
    ("(intern (format nil \"~a-~d\" 'on 3))", "ON-3"),        # the thesis's new_constant, by hand
    ("(block b (return-from b 7) 8)", 7),
    ("(dolist (x '(1 2 3)) (when (= x 2) (return x)))", 2),
    ("(eval '(+ 1 2))", 3),                                  # eval evaluates the value again
    ("(eval 5)", 5),
    ("(call + 1 (call * 2 3))", 7),
    ("(/ 1 3)", Fraction(1, 3)),
    # flet functions do not see themselves: the inner f is the outer one (CLHS flet)
    ("(flet ((f (x) (* x 10))) (flet ((f (x) (+ 1 (f x)))) (f 2)))", 21),
    ("(labels ((ev (n) (if (= n 0) t (od (- n 1)))) (od (n) (if (= n 0) nil (ev (- n 1))))) (ev 7))", ()),
    ("(let ((x 1)) (setq x (+ x 41)) x)", 42),
    ("(let ((n 5)) (decf n 2) n)", 3),
    ("(apply (lambda (a &rest r) (list a r)) 1 '(2 3))", (1, (2, 3))),
    ("(destructuring-bind (a &key (b 7) c) '(1 :c 3) (list a b c))", (1, 7, 3)),
    ("(every #'numberp '(1 2 x))", ()), ("(some #'symbolp '(1 x))", "T"),
    ("(count-if #'oddp '(1 2 3))", 2), ("(find-if #'evenp '(1 4 5 6))", 4),
    ("(string-upcase \"ab\")", "AB"), ("(symbol-name 'abc)", "ABC"),
    ("(concatenate 'string \"a\" \"b\")", "ab"), ("(length \"abc\")", 3),
    ("(reduce #'+ '() :initial-value 5)", 5),
    ("(sort '((b 2) (a 1)) #'< :key #'second)", (("A", 1), ("B", 2))),
    ("`(a ,@(list 1 2) b)", ("A", 1, 2, "B")),
    ("(remove-duplicates '(a b a c))", ("B", "A", "C")),   # the later occurrence is kept
])
def test_special_forms(expression, expected):
    assert direct("", expression) == expected


def test_format_nil_builds_strings():
    # ~a prints without escapes, ~s with them, ~d an integer, ~% a newline
    result = direct("", "(format nil \"~a|~s|~d~%\" \"x\" \"y\" 12)")
    assert isinstance(result, LispString) and result == 'x|"y"|12\n'


@pytest.mark.parametrize("expression, expected", [
    ("(loop for x in '(1 2 3) collect (* x x))", (1, 4, 9)),
    ("(loop for i from 1 to 4 sum i)", 10),
    ("(loop for i from 0 below 3 collect i)", (0, 1, 2)),
    ("(loop for i from 3 downto 1 collect i)", (3, 2, 1)),
    ("(loop for x in '(1 2 3 4) when (evenp x) collect x)", (2, 4)),
    ("(loop for x in '(a b) for i from 0 collect (list i x))", ((0, "A"), (1, "B"))),  # stops with the shorter
    ("(loop for x in '(3 9 2) maximize x)", 9),
    ("(loop for x in '(1 2 3) count (oddp x))", 2),
    ("(loop repeat 3 collect 'z)", ("Z", "Z", "Z")),
    ("(let ((i 0)) (loop while (< i 5) do (incf i)) i)", 5),
    ("(loop for x in '(1 2 3) thereis (and (> x 1) x))", 2),
    ("(loop for x in '(1 2 3) always (> x 0))", "T"),
    ("(loop for x in '(1 2 3) do (when (= x 2) (return 'found)))", "FOUND"),
    ("(loop for tail on '(1 2 3) collect (length tail))", (3, 2, 1)),
    ("(loop for x = 1 then (* x 2) repeat 4 collect x)", (1, 2, 4, 8)),
    ("(loop with k = 10 for x in '(1 2) collect (+ k x))", (11, 12)),
    ("(loop for x in '((a) (b c)) append x)", ("A", "B", "C")),
    ("(loop for i from 1 to 10 by 3 collect i)", (1, 4, 7, 10)),
    ("(loop for x in '(5 2 8) minimize x)", 2),
])
def test_simple_loop(expression, expected):
    assert direct("", expression) == expected


# -- lambda lists ---------------------------------------------------------------------------------

HELPERS = """
(defun req (a b) (list a b))
(defun opt (a &optional (b 10) (c (+ a b) c-p)) (list a b c c-p))
(defun rst (a &rest more) (cons a more))
(defun kw (&key (x 1) ((:why y) 2) (z nil z-p)) (list x y z z-p))
(defun doc (a) "a docstring" (declare (ignore a)) 'ok)
"""


@pytest.mark.parametrize("expression, expected", [
    ("(req 1 2)", (1, 2)),
    ("(opt 1)", (1, 10, 11, ())),                 # c's default uses a and b; c-p is NIL
    ("(opt 1 2 3)", (1, 2, 3, "T")),
    ("(rst 1)", (1,)), ("(rst 1 2 3)", (1, 2, 3)),
    ("(kw)", (1, 2, (), ())), ("(kw :z 5 :why 4)", (1, 4, 5, "T")),
    ("(doc 1)", "OK"),
])
def test_lambda_lists(expression, expected):
    assert direct(HELPERS, expression) == expected


@pytest.mark.parametrize("expression, message", [
    ("(req 1)", "takes 2 argument(s), got 1"),
    ("(opt 1 2 3 4)", "takes 1 to 3 argument(s), got 4"),
    ("(kw :nope 1)", "unknown keyword argument :NOPE"),
])
def test_wrong_arguments_are_positioned_errors(expression, message, tmp_path):
    with pytest.raises(PlanningError) as e:
        value_of(HELPERS, expression, tmp_path)
    # the assign goal: HELPERS has 7 lines, so the defdomain is line 8, and "(assign" follows the
    # 34 characters "(defdomain d ((:operator (!r ?r) (": column 35
    assert str(e.value).startswith(f"{tmp_path / 'domain.lisp'}:8:35: ") and message in str(e.value)


def test_recursion_and_mutual_recursion(tmp_path):
    helpers = """(defun ev (n) (if (= n 0) t (od (- n 1))))
                 (defun od (n) (if (= n 0) nil (ev (- n 1))))
                 (defun sum (xs) (if (null xs) 0 (+ (car xs) (sum (cdr xs)))))"""
    assert value_of(helpers, "(ev 10)", tmp_path) == "T"
    assert value_of(helpers, "(sum '(1 2 3 4))", tmp_path) == 10


def test_constants_are_evaluated_once_in_file_order(tmp_path):
    helpers = """(defparameter *base* 10) (defconstant +twice+ (* 2 *base*)) (defvar *v* 1) (defvar *v* 2)"""
    # defvar does not change a variable that already has a value
    assert value_of(helpers, "(list *base* +twice+ *v*)", tmp_path) == (10, 20, 1)


def test_clause_variables_are_substituted_and_quoted(tmp_path):
    text = """(defun tag (s n) (intern (format nil "~a-~a" s n)))
(defdomain d ((:operator (!r ?x ?r) ((assign ?r (tag '?x 2))) () () 0)))
(defproblem p d () ((!r robot ?r)))"""
    src = source_of(text, tmp_path)
    (plan,) = list(find_plans(compile_domain(src.domains[0]), src.problems[0]))
    assert plan.steps[0] == ("!R", "ROBOT", "ROBOT-2")


def test_a_defun_as_sort_by_comparator_orders_candidates(tmp_path):
    # :sort-by with #'far-p (a > b) sorts descending: 7, 4, 2
    text = """(defun far-p (a b) (> a b))
(defdomain d ((:operator (!go ?p) () () () 0)
              (:method (go) (:sort-by ?d #'far-p ((dist ?p ?d))) ((!go ?p)))))
(defproblem p d ((dist a 2) (dist b 7) (dist c 4)) ((go)))"""
    src = source_of(text, tmp_path)
    plans = list(find_plans(compile_domain(src.domains[0]), src.problems[0], SearchOptions(which="all")))
    assert [p.steps[0][1] for p in plans] == ["B", "C", "A"]


def test_unknown_variable_is_a_warning_at_load_and_an_error_when_evaluated(tmp_path):
    # SHOP3 (Lisp) loads a function that reads an undefined variable and fails when it runs
    program = compile_domain(source_of("(defun f (a) (+ a b))\n(defdomain d ())", tmp_path).domains[0])
    assert any(":1:19: warning: symbol B has no value here" in w for w in program.warnings)
    with pytest.raises(PlanningError, match="symbol B has no value here"):
        value_of("(defun f (a) (+ a b))", "(f 1)", tmp_path)


def test_recursion_as_deep_as_the_budget_allows():
    # DEPTH_LIMIT nested calls run (whatever Python's recursion limit); one more is the budget's error
    from plev_cli.shop2.lisp.runtime import DEPTH_LIMIT
    helpers = "(defun s (xs) (if (null xs) 0 (+ (car xs) (s (cdr xs)))))"
    assert direct(helpers, f"(s (loop repeat {DEPTH_LIMIT - 1} collect 1))") == DEPTH_LIMIT - 1
    with pytest.raises(Exception, match=f"nested deeper than {DEPTH_LIMIT}"):
        direct(helpers, f"(s (loop repeat {DEPTH_LIMIT + 1} collect 1))")


@pytest.mark.parametrize("expression, message", [
    ("(loop for x in '(1 2) collect x into)", "a variable expected"),
    ("(loop for x in '(1 2) collect x into s sum x into s)", "S is built by collect and by sum"),
    ("(loop for x in '(1 2) initially)", "initially needs at least one form"),
    ("(loop for x in '(1 2) collect x and collect x)", "the clause AND is not supported"),
    ("(loop for x in '(1 2) finally)", "finally needs at least one form"),
    ("(typecase 1 (hash-table 1))", "the type HASH-TABLE is not supported"),
    ("(typecase 1 ((integer 0 x) 1))", "a bound of a numeric type is ., a number or (number), got X"),
    ("(typecase 1 (otherwise 1) (t 2))", "the otherwise clause must be the last"),
    ("(pop (car '(1)))", "only a local variable can be assigned here"),
    ("(let ((1 2)) 1)", "a binding must be var or (var init)"),
    ("(format nil \"~w\" 1)", "the directive ~w is not supported"),
])
def test_malformed_forms_are_refused_at_load(expression, message):
    with pytest.raises(DomainError, match=message.replace("(", r"\(").replace(")", r"\)")):
        direct("", expression)


# -- typecase, pop, loop finally (expectations from CLHS) -------------------------------------

@pytest.mark.parametrize("expression, expected", [
    # CLHS typecase's example (what-is-it), the type-of clause left out: NIL is null before list
    ("(mapcar (lambda (x) (typecase x (float 'float) (null 'null) (list 'list) (t 'other))) '(nil (a b) 7.0 7 box))",
     ("NULL", "LIST", "FLOAT", "OTHER", "OTHER")),
    ("(typecase 5 (string 1))", ()),                                   # no clause matches: NIL
    ("(typecase 'a (number 1) (otherwise 2))", 2),
    ("(typecase :k (keyword 1) (symbol 2))", 1),                       # a keyword is a symbol too
    ("(typecase nil (symbol 1))", 1),                                  # NIL is a symbol (CLHS 4.2.3)
    ("(typecase 't (boolean 1))", 1),
    ("(typecase 1/2 (integer 1) (ratio 2))", 2),
    ("(typecase 1/2 (rational 1))", 1),
    ("(typecase 2.5 (single-float 1) (double-float 2))", 1),           # 2.5 reads as a single float
    ("(typecase 2.5d0 (single-float 1) (double-float 2))", 2),
    ("(typecase \"s\" (sequence 1))", 1), ("(typecase '(1) (atom 1) (cons 2))", 2),
    ("(typecase #'car (function 1))", 1),
    ("(mapcar (lambda (x) (typecase x ((member a b) 'ab) ((not number) 'other) ((integer 0 9) 'digit) "
     "((integer (9) *) 'big) (t 'negative))) '(a c 0 9 10 -1))", ("AB", "OTHER", "DIGIT", "DIGIT", "BIG", "NEGATIVE")),
    ("(typecase 3 ((or string (eql 3)) 1))", 1), ("(typecase 3 ((and integer (not (eql 3))) 1) (t 2))", 2),
    ("(etypecase 2 (string 1) (integer 2))", 2),
    # pop: CLHS's example (setq stack '(a b c)) (pop stack) => A, stack => (B C); NIL pops NIL
    ("(let ((stack '(a b c))) (list (pop stack) stack))", ("A", ("B", "C"))),
    ("(let ((s nil)) (list (pop s) s))", ((), ())),
    ("(let ((s '(1 2))) (push 0 s) (pop s) (pop s) s)", (2,)),
    # loop finally (CLHS 6.1.7.2): the epilogue runs when the loop ends normally, before the
    # accumulated value is returned; (return x) in it returns x; return/thereis skip it (6.1.4)
    ("(let ((seen nil)) (loop for i from 1 to 3 do (push i seen) finally (push 'done seen)) seen)",
     ("DONE", 3, 2, 1)),
    ("(loop for x in '(1 2 3) sum x finally (list 'ignored))", 6),
    ("(loop for x in '(1 2 3) sum x finally (return 'x))", "X"),
    ("(loop with s = 0 for x in '(1 2 3) do (setq s (+ s x)) finally (return s))", 6),
    ("(let ((n 0)) (list (loop for x in '(1 2 3) while (< x 2) collect x finally (setq n 9)) n))", ((1,), 9)),
    ("(let ((n 0)) (list (loop for x in '(1 2 3) thereis (and (> x 1) x) finally (setq n 9)) n))", (2, 0)),
    ("(let ((n 0)) (list (loop for x in '(1 2 3) when (= x 2) return 'r finally (setq n 9)) n))", ("R", 0)),
])
def test_typecase_pop_and_loop_finally(expression, expected):
    assert direct("", expression) == expected


def test_etypecase_and_pop_errors_when_evaluated():
    from plev_cli.shop2.lisp.runtime import EvalError
    with pytest.raises(EvalError, match="etypecase: A is of none of the clauses' types"):
        direct("", "(etypecase 'a (number 1))")
    with pytest.raises(EvalError, match="pop: CAR: 3 is not a list"):
        direct("", "(let ((s 3)) (pop s))")


def test_ecase_without_a_matching_clause_fails_when_evaluated():
    from plev_cli.shop2.lisp.runtime import EvalError
    with pytest.raises(EvalError, match="ecase: 3 matches no clause"):
        direct("", "(ecase 3 (1 'one) (2 'two))")


@pytest.mark.parametrize("value, printed", [
    (10.0, "10.0"), (100.0, "100.0"), (123456.0, "123456.0"), (0.001, "0.001"), (-30.0, "-30.0"),
    (1e7, "1.0e7"), (2.5e12, "2.5e12"), (0.0001, "1.0e-4"), (1.5e-5, "1.5e-5"), (0.1 + 0.2, "0.3"),
])
def test_floats_print_as_lisp_prints_them(value, printed):
    # CLHS 22.1.3.1.3: fixed-point from 10^-3 up to 10^7, else exponential (never Python's 1e+01);
    # SHOP3's single floats print as the shortest decimal that reads back (0.1 + 0.2 → 0.3)
    assert lisp.fmt(value) == printed


def test_the_evaluator_type_checks_strictly(tmp_path):
    """mypy --strict over the evaluator (plev_cli/shop2/lisp) and the extensions it loads: no error."""
    root = Path(__file__).resolve().parent.parent
    done = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--follow-imports=silent",
                           f"--cache-dir={tmp_path / 'cache'}", "plev_cli/shop2/lisp", "plev_cli/shop2/extensions.py"],
                          cwd=root, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr


def test_shop3_variablep(tmp_path):
    """SHOP3's VARIABLEP (its unify.lisp): T for a symbol whose name begins with ``?``, else NIL;
    SHOP3's apply-operator-bug example (tests/corpus) relies on 12 not being one: no plan."""
    assert value_of("", "(variablep (intern \"?X\"))", tmp_path) == "T"
    assert value_of("", "(list (variablep 'x) (variablep 12) (variablep nil) (variablep \"?x\"))",
                    tmp_path) == (lisp.NIL,) * 4
