"""PDDL items in a SHOP3 pddl-domain (SEMANTICS 21; issue 17 item 6): read into the model's
operators and axioms.  What SHOP3 4.3.1 plans with them is pinned by the recorded cases in
tests/data/shop3/pddl-*.lisp (test_shop3_recorded); these tests check the model and that every
refusal is one positioned line."""

from __future__ import annotations

import pytest

from plev_cli.errors import DomainError
from plev_cli.shop2.model import load_source


def _domain(tmp_path, text: str):
    path = tmp_path / "d.lisp"
    path.write_text(text)
    return load_source(path).domains[0]


ACTION = """(defdomain (d :type pddl-domain)
  ((:requirements :strips :typing)
   (:action move :parameters (?a ?b - room ?c) :precondition (at ?a) :effect (and (not (at ?a)) (at ?b)))
   (:types room - place place)
   (:constants hall - room door)))
"""


def test_an_action_is_the_operator_its_name_with_a_bang_names(tmp_path):
    d = _domain(tmp_path, ACTION)
    op = d.operators["!MOVE"]
    assert list(op.head) == ["!MOVE", "?A", "?B", "?C"]
    assert [list(x) for x in op.dels] == [["AT", "?A"]] and [list(x) for x in op.adds] == [["AT", "?B"]]
    assert op.in_order and op.cost is None
    # the typed parameters are checked (untyped ?c is an object) before the precondition
    checks, pre = op.pre[1], op.pre[2]
    assert [list(c[1]) for c in checks[1:]] == [["ROOM", "?A"], ["ROOM", "?B"], ["OBJECT", "?C"]]
    assert list(pre) == ["AT", "?A"]


def test_types_are_axioms_and_constants_facts_even_when_types_come_last(tmp_path):
    d = _domain(tmp_path, ACTION)
    heads = {pred: [list(a.head) for a in axs] for pred, axs in d.axioms.items()}
    assert heads == {"=": [["=", "?X", "?X"]], "PLACE": [["PLACE", "?X"]], "OBJECT": [["OBJECT", "?X"]]}
    assert [list(f) for f in d.constants] == [["ROOM", "HALL"], ["OBJECT", "DOOR"]]


def test_forall_and_when_effects_become_shop_forall_effects(tmp_path):
    d = _domain(tmp_path, """(defdomain (d :type pddl-domain)
      ((:types box)
       (:action carry :parameters (?to)
        :effect (forall (?b - box) (when (holding ?b) (and (not (at ?b)) (at ?b ?to)))))))""")
    op = d.operators["!CARRY"]

    def plain(x):
        return [plain(e) for e in x] if isinstance(x, list) else x
    assert plain(op.dels) == [["FORALL", ["?B"], [["BOX", "?B"], ["HOLDING", "?B"]], [["AT", "?B"]]]]
    assert plain(op.adds) == [["FORALL", ["?B"], [["BOX", "?B"], ["HOLDING", "?B"]], [["AT", "?B", "?TO"]]]]


@pytest.mark.parametrize("items, where, what", [
    ("(:types a) (:action x :parameters (?p - (either a b))))", "2:43", "(either ...) types are not supported"),
    ("(:types a b - (either c d)))", "2:17", "refuses (either ...) here"),
    ("(:types a) (:action x :parameters (?p - b)))", "2:14", "undefined PDDL type B"),
    ("(:action x :parameters (p)))", "2:3", "parameter 'P' is not a variable"),
    ("(:action x :parameters () :duration 3))", "2:29", "expected one of :parameters"),
])
def test_what_shop3_refuses_is_one_positioned_line(tmp_path, items, where, what):
    path = tmp_path / "d.lisp"
    path.write_text(f"(defdomain (d :type pddl-domain)\n ({items})")
    with pytest.raises(DomainError) as e:
        load_source(path)
    assert str(e.value).startswith(f"{path}:{where}: ") and what in str(e.value)


def test_pddl_items_need_a_pddl_domain_and_unknown_domain_types_are_refused(tmp_path):
    path = tmp_path / "d.lisp"
    path.write_text("(defdomain d\n ((:action x :parameters ())))")
    with pytest.raises(DomainError, match=r"d.lisp:2:3: \(:action \.\.\.\) belongs to a PDDL domain"):
        load_source(path)
    path.write_text("(defdomain (d :type metric-pddl-domain) ())")
    with pytest.raises(DomainError, match="domain type metric-pddl-domain is not supported"):
        load_source(path)


@pytest.mark.parametrize("text, where, what", [
    # a class built from a class plev does not read (SHOP3's fluents), named with the class that uses it
    ("(defclass m (fluents-mixin pddl-domain) ())\n(defdomain (d :type m) ())", "2:21",
     "domain type fluents-mixin (a superclass of m) is not supported"),
    # a class of mixins only is not a domain (SHOP3: the type must be a subtype of DOMAIN)
    ("(defclass m (pure-logic-domain-mixin) ())\n(defdomain (d :type m) ())", "2:21", "is not a subclass of domain"),
    # a pure-logic domain takes no if-then-else method, as SHOP3 refuses it
    ("(defclass m (pure-logic-domain-mixin pddl-domain) ())\n(defdomain (d :type m)\n ((:method (t1) a () () b () ())))",
     "3:3", "does not take methods with if-then-else branches"),
    ("(defdomain (d :type pddl-domain)\n ((:pddl-method (t1) n () ((a) (b)))))", "2:27",
     "a list of tasks needs (:ordered ...)"),
    ("(defdomain (d :unique-method-names t)\n ((:method (t1) n () ()) (:method (t2) n () ())))", "2:26",
     "method name n is not unique"),
    ("(defdomain d\n ((:pddl-method (t1) n () ())))", "2:3", "(:pddl-method ...) belongs to a PDDL domain"),
])
def test_domain_classes_and_pddl_methods_refuse_as_shop3_does_in_one_line(tmp_path, text, where, what):
    path = tmp_path / "d.lisp"
    path.write_text(text)
    with pytest.raises(DomainError) as e:
        load_source(path)
    assert str(e.value).startswith(f"{path}:{where}: ") and what in str(e.value) and "\n" not in str(e.value)


def test_a_pddl_method_is_one_branch_with_a_pddl_precondition(tmp_path):
    d = _domain(tmp_path, """(defclass pure (pure-logic-domain-mixin pddl-domain) ())
(defdomain (d :type pure)
  ((:types box)
   (:pddl-method (done) all-placed (forall (?b - box) (placed ?b)) ())))""")
    (m,) = d.methods["DONE"]
    (b,) = m.branches

    def plain(x):
        return [plain(e) for e in x] if isinstance(x, list) else x
    assert b.label == "ALL-PLACED" and plain(b.pre) == ["FORALL", ["?B"], ["BOX", "?B"], ["PLACED", "?B"]]
    assert plain(b.tail) == []
