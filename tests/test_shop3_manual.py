"""Conformance-style cases of our own, one per construct of SHOP3's manual
(shop-planner/shop3, shop3/docs/shop3-manual.texinfo, chapter "The SHOP3 Formalism").  Each
expectation is the value or plan the manual states, or follows from its text as the comment
shows; none is taken from plev's output."""

from __future__ import annotations

import pytest

from plev_cli.errors import DomainError
from plev_cli.shop2.compiler import compile_domain
from plev_cli.shop2.model import load_source
from plev_cli.shop2.search import SearchOptions, find_plans


def plans(text: str, tmp_path, problem: str | None = None, which: str = "all"):
    path = tmp_path / "manual.lisp"
    path.write_text(text)
    src = load_source(path)
    program = compile_domain(src.domains[0])
    chosen = src.problems[0] if problem is None else next(p for p in src.problems if p.name == problem.upper())
    return [[list(s) for s in p.steps] for p in find_plans(program, chosen, SearchOptions(which=which))], program


def bound(expression: str, facts: str, tmp_path, extra_pre: str = ""):
    """The value an ``(assign ?r expression)`` gives, in a state of ``facts``."""
    text = f"""(defdomain m ((:operator (!r ?r) ({extra_pre} (assign ?r {expression})) () () 0)))
(defproblem p m ({facts}) ((!r ?r)))"""
    (steps,), _ = plans(text, tmp_path)
    return steps[0][1]


# "Eval Terms": the value of (eval e) is e's value after the variables are substituted; assign
# substitutes the same way ("Assignments": "literal substitutions, as with eval terms"), so
# (assign ?r e) binds ?r to the eval term's value.  ((assign ?r (eval e)) would evaluate twice:
# inside assign's expression, eval is Lisp's eval of e's value.)

def test_eval_term_with_lambda_and_backquote(tmp_path):
    # with ?foo bound to 3, (eval (mapcar #'(lambda (x) (+ x ?foo)) `(1 2 ,(* ?foo ?foo))))
    # "will have as its value a list containing the numbers 4, 5, and 12"
    value = bound("(mapcar #'(lambda (x) (+ x ?foo)) `(1 2 ,(* ?foo ?foo)))", "(foo 3)", tmp_path, "(foo ?foo)")
    assert value == (4, 5, 12)


def test_quoted_variable_stays_a_symbol(tmp_path):
    # "if the variable ?foo is bound to the symbol bar, the following eval term has the value (bar baz):
    # (eval (list '?foo 'baz))"
    assert bound("(list '?foo 'baz)", "(foo bar)", tmp_path, "(foo ?foo)") == ("BAR", "BAZ")


def test_eval_inside_an_expression_evaluates_the_value_again(tmp_path):
    # Lisp's eval: (eval (list '+ 1 2)) evaluates (+ 1 2) → 3; a number evaluates to itself
    assert bound("(eval (list '+ 1 ?two))", "(two 2)", tmp_path, "(two ?two)") == 3


@pytest.mark.parametrize("foo, bar, expected", [
    # "if ?foo is bound to the symbol if and ?bar is bound to the number 0 then the following expression
    # will bind the variable ?baz to the list (if fish)": (if (< 0 3) (list 'if 'fish) (/ 8 0))
    ("if", 0, ("IF", "FISH")),
    # "if ?foo is bound to list and ?bar is bound to 4 then the expression above will bind ?baz to the
    # list (nil (list fish) 2)": (list (< 4 3) (list 'list 'fish) (/ 8 4))
    ("list", 4, ((), ("LIST", "FISH"), 2)),
])
def test_assign_substitutes_variables_before_evaluating(tmp_path, foo, bar, expected):
    value = bound("(?foo (< ?bar 3) (list '?foo 'fish) (/ 8 ?bar))", f"(foo {foo}) (bar {bar})", tmp_path,
                  "(foo ?foo) (bar ?bar)")
    assert value == expected


def test_call_terms_nest(tmp_path):
    # "Call terms": "the following call term would have the value 6: (call + (call + 1 2) 3)"
    assert bound("(call + (call + 1 2) 3)", "", tmp_path) == 6


def test_sort_by_with_a_comparator(tmp_path):
    # "Sorted Precondition": (:sort-by ?d #'> ...) considers bindings "in decreasing (high to low)
    # order of the value of ?d"; without the comparator the order is increasing
    text = """(defdomain m ((:operator (!go ?there) () () () 0)
  (:method (far) (:sort-by ?d #'> (and (at ?here) (distance ?here ?there ?d))) ((!go ?there)))
  (:method (near) (:sort-by ?d (and (at ?here) (distance ?here ?there ?d))) ((!go ?there)))))
(defproblem far m ((at home) (distance home a 5) (distance home b 9) (distance home c 1)) ((far)))
(defproblem near m ((at home) (distance home a 5) (distance home b 9) (distance home c 1)) ((near)))"""
    far, _ = plans(text, tmp_path, "far")
    near, _ = plans(text, tmp_path, "near")
    assert [p[0][1] for p in far] == ["B", "A", "C"] and [p[0][1] for p in near] == ["C", "A", "B"]


def test_axiom_branches_with_call(tmp_path):
    # "Axioms": walking-distance holds with good weather within 2 miles, else within 1 mile
    text = """(defdomain m ((:operator (!walk ?x) () () () 0)
  (:- (walking-distance ?x)
      good (and (weather-is good) (distance home ?x ?d) (call <= ?d 2))
      bad (and (distance home ?x ?d) (call <= ?d 1)))
  (:method (walk) ((walking-distance ?x)) ((!walk ?x)))))
(defproblem good m ((weather-is good) (distance home shop 2) (distance home park 1)) ((walk)))
(defproblem bad m ((weather-is rainy) (distance home shop 2) (distance home park 1)) ((walk)))"""
    good, _ = plans(text, tmp_path, "good")
    bad, _ = plans(text, tmp_path, "bad")
    # the order of answers through axioms is not a simple rule in SHOP3 (SEMANTICS 5): compare sets
    assert sorted(p[0][1] for p in good) == ["PARK", "SHOP"] and [p[0][1] for p in bad] == ["PARK"]


def test_method_branches_are_if_then_else(tmp_path):
    # "Methods": with a fork and a spoon, (eat ?food) with the fork branch first eats with the fork only
    text = """(defdomain m ((:operator (!eat-with-fork ?f ?k) () () ()) (:operator (!eat-with-spoon ?f ?s) () () ())
  (:method (eat ?food) (have-fork ?fork) ((!eat-with-fork ?food ?fork))
                       (have-spoon ?spoon) ((!eat-with-spoon ?food ?spoon)))))
(defproblem both m ((have-fork fork1) (have-spoon spoon1)) ((eat soup)))
(defproblem spoon m ((have-spoon spoon1)) ((eat soup)))"""
    both, _ = plans(text, tmp_path, "both")
    spoon, _ = plans(text, tmp_path, "spoon")
    assert both == [[["!EAT-WITH-FORK", "SOUP", "FORK1"]]] and spoon == [[["!EAT-WITH-SPOON", "SOUP", "SPOON1"]]]


def test_the_manuals_simple_example_with_op_syntax(tmp_path):
    # "Simple example": (have banjo), task (swap banjo kiwi): dec0 needs both, dec1 holds:
    # drop banjo, pick up kiwi, each of cost 1 (the default cost)
    text = """(defdomain simple
    ((:op (!pickup ?a) :add ((have ?a)))
     (:op (!drop ?a) :precond (and (have ?a)) :delete ((have ?a)))
     (:method (swap ?x ?y)
       dec0 (and (have ?x) (have ?y)) ()
       dec1 ((have ?x)) ((!drop ?x) (!pickup ?y))
       dec2 ((have ?y)) ((!drop ?y) (!pickup ?x)))))
(defproblem p1 simple ((have banjo)) ((swap banjo kiwi)))"""
    steps, _ = plans(text, tmp_path)
    assert steps == [[["!DROP", "BANJO"], ["!PICKUP", "KIWI"]]]


def test_protection_in_op_syntax(tmp_path):
    # "Protection conditions": after !drive-to protects (at truck loc), a later drive away fails until
    # !pick-up deletes the protection
    text = """(defdomain m
    ((:op (!drive-to ?truck ?old-loc ?location)
       :precond ((at ?truck ?old-loc))
       :delete ((at ?truck ?old-loc))
       :add ((at ?truck ?location) (:protection (at ?truck ?location))))
     (:op (!pick-up ?truck ?package ?location)
       :delete ((at ?package ?location) (:protection (at ?truck ?location)))
       :add ((in ?package ?truck)))))
(defproblem early m ((at t1 depot) (at p1 shop)) ((!drive-to t1 depot shop) (!drive-to t1 shop home)))
(defproblem after m ((at t1 depot) (at p1 shop))
  ((!drive-to t1 depot shop) (!pick-up t1 p1 shop) (!drive-to t1 shop home)))"""
    early, _ = plans(text, tmp_path, "early")
    after, _ = plans(text, tmp_path, "after")
    assert early == [] and len(after) == 1 and after[0][-1] == ["!DRIVE-TO", "T1", "SHOP", "HOME"]


def test_method_with_a_name_before_its_head(tmp_path):
    # "Methods": (:method [nm] T C1 T1 ...): the optional name nm comes before the head
    text = """(defdomain m ((:operator (!a) () () ()) (:method named-one (go) () ((!a)))))
(defproblem p m () ((go)))"""
    steps, _ = plans(text, tmp_path)
    assert steps == [[["!A"]]]


def test_anonymous_variables_do_not_corefer(tmp_path):
    # "Symbols": ?_ "will unify with any value, and need not co-refer"; (pair ?_ ?_) matches (pair a b)
    text = """(defdomain m ((:operator (!ok) () () ()) (:method (go) ((pair ?_ ?_)) ((!ok)))))
(defproblem p m ((pair a b)) ((go)))"""
    steps, _ = plans(text, tmp_path)
    assert steps == [[["!OK"]]]


def test_include_is_refused_with_a_reason(tmp_path):
    with pytest.raises(DomainError, match="never makes plev read another file"):
        plans("(defdomain m ((:include other \"other.lisp\")))\n(defproblem p m () ())", tmp_path)


def test_last_branch_without_task_list_warns(tmp_path):
    # SEMANTICS 16 (f23): SHOP3 reads the missing task list as empty; plev says so
    text = """(defdomain m ((:operator (!a) () () ()) (:method (go) ((p)) ((!a)) ((q)))))
(defproblem p m ((q)) ((go)))"""
    steps, program = plans(text, tmp_path)
    # the last precondition ((q)) follows "(defdomain m ((:operator (!a) () () ()) (:method (go) ((p)) ((!a)) ",
    # 67 characters: column 68
    assert steps == [[]] and any(":1:68: warning:" in w and "no task list" in w for w in program.warnings)


def test_malformed_effects_only_fail_when_applied(tmp_path):
    # SEMANTICS 16: an add list that is one atom instead of a list of atoms loads; a problem that never
    # applies the operator plans; one that applies it fails with the operator's position
    text = """(defdomain m ((:operator (!bad ?x) () () (on ?x)) (:operator (!good) () () ())))
(defproblem fine m () ((!good)))
(defproblem uses m () ((!bad a)))"""
    fine, program = plans(text, tmp_path, "fine")
    assert fine == [[["!GOOD"]]] and any("warning: an effect must be an atom" in w for w in program.warnings)
    with pytest.raises(Exception, match=r"manual.lisp:1:\d+: an effect must be an atom"):
        plans(text, tmp_path, "uses")


def test_call_terms_in_a_methods_task_list_are_evaluated(tmp_path):
    # "Methods": "The task atoms in the list can contain call terms"; "Call terms": SHOP3 "should
    # replace the call term with the result of applying the function": (call + ?n 1) with ?n = 2 is 3
    text = """(defdomain m ((:operator (!count ?n) () () ())
  (:method (next) ((counter ?n)) ((!count (call + ?n 1))))))
(defproblem p m ((counter 2)) ((next)))"""
    steps, _ = plans(text, tmp_path)
    assert steps == [[["!COUNT", 3]]]
