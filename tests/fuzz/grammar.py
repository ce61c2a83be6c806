"""Hypothesis strategies that *generate* SHOP2 domains (rather than mutate seeds): random facts,
operators with random preconditions, effects and cost expressions, methods with branches, and a
problem.  Well-formed by construction, so the search, the Lisp whitelist and the printers get
exercised past the reader.

``bounded=True`` keeps numbers inside ±10^6 and exponents small: the arithmetic rows of issue 11
(D7–D11: floats beyond single precision, overflow, huge integers) are left to the row tests until
they are fixed.  Recursion between methods is left out on purpose (left recursion is D13)."""

from __future__ import annotations

from fractions import Fraction

from hypothesis import strategies as st

PREDICATES = ("at", "on", "free", "door", "holds", "p", "q")
CONSTANTS = ("a", "b", "c", "hall", "room-1", "x_y", "nil", "t")
VARIABLES = ("?x", "?y", "?z")
ARITHMETIC = ("+", "-", "*", "max", "min")


def sexp(x) -> str:
    """Print a nested tuple/str/number as an s-expression."""
    if isinstance(x, tuple):
        return "(" + " ".join(sexp(e) for e in x) + ")"
    if isinstance(x, Fraction):
        return f"{x.numerator}/{x.denominator}"
    return repr(x) if isinstance(x, float) else str(x)


def numbers(bounded: bool = True) -> st.SearchStrategy:
    if bounded:
        return st.one_of(st.integers(-10**6, 10**6), st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False),
                         st.fractions(min_value=-1000, max_value=1000, max_denominator=50))
    return st.one_of(st.integers(), st.floats(allow_nan=False, allow_infinity=False), st.fractions())


def terms(bounded: bool = True) -> st.SearchStrategy:
    return st.one_of(st.sampled_from(CONSTANTS), st.sampled_from(VARIABLES), numbers(bounded))


def atoms(bounded: bool = True) -> st.SearchStrategy:
    return st.builds(lambda p, args: (p, *args), st.sampled_from(PREDICATES), st.lists(terms(bounded), max_size=3))


def ground_atoms(bounded: bool = True) -> st.SearchStrategy:
    ground = st.one_of(st.sampled_from(CONSTANTS), numbers(bounded))
    return st.builds(lambda p, args: (p, *args), st.sampled_from(PREDICATES), st.lists(ground, max_size=3))


def expressions(bounded: bool = True) -> st.SearchStrategy:
    """Cost and ``assign``/``call`` expressions over the whitelist."""
    leaf = st.one_of(numbers(bounded), st.sampled_from(VARIABLES))
    small_power = st.builds(lambda b, e: ("expt", b, e), st.integers(-10, 10), st.integers(0, 6))
    return st.recursive(st.one_of(leaf, small_power), lambda inner: st.one_of(
        st.builds(lambda op, args: (op, *args), st.sampled_from(ARITHMETIC), st.lists(inner, min_size=1, max_size=3)),
        st.builds(lambda x: ("abs", x), inner),
        st.builds(lambda x, y: ("/", x, y), inner, inner),
    ), max_leaves=6)


def conditions(bounded: bool = True) -> st.SearchStrategy:
    """A precondition literal: an atom, its negation, a comparison, an assignment, or and/or of them."""
    literal = st.one_of(
        atoms(bounded),
        st.builds(lambda a: ("not", a), atoms(bounded)),
        st.builds(lambda op, x, y: ("call", op, x, y), st.sampled_from(("<", ">=", "=")), expressions(bounded),
                  expressions(bounded)),
        st.builds(lambda v, e: ("assign", v, e), st.sampled_from(VARIABLES), expressions(bounded)),
    )
    return st.recursive(literal, lambda inner: st.builds(
        lambda op, args: (op, *args), st.sampled_from(("and", "or")), st.lists(inner, min_size=1, max_size=3)),
        max_leaves=4)


@st.composite
def operators(draw, index: int, bounded: bool = True) -> tuple:
    params = tuple(draw(st.lists(st.sampled_from(VARIABLES), max_size=2, unique=True)))
    pre = tuple(draw(st.lists(conditions(bounded), max_size=3)))
    dels = tuple(draw(st.lists(atoms(bounded), max_size=2)))
    adds = tuple(draw(st.lists(atoms(bounded), max_size=2)))
    cost = draw(st.one_of(st.just(()), st.tuples(expressions(bounded))))
    return (":operator", (f"!op{index}", *params), pre, dels, adds, *cost)


@st.composite
def domains(draw, bounded: bool = True) -> str:
    """A domain and its problem as one file's text."""
    ops = [draw(operators(i, bounded)) for i in range(draw(st.integers(1, 3)))]

    def call(op: tuple):
        return (op[1][0], *draw(st.lists(terms(bounded), min_size=len(op[1]) - 1, max_size=len(op[1]) - 1)))

    def branch() -> tuple:
        return (tuple(draw(st.lists(conditions(bounded), max_size=2))),
                tuple(call(draw(st.sampled_from(ops))) for _ in range(draw(st.integers(0, 3)))))

    methods = []
    for task, extra in (("h", ()), ("g", (("h",),))):
        for _ in range(draw(st.integers(1, 2))):
            pre, tasks = branch()
            label = draw(st.sampled_from(("", "first", "second")))
            tasks = tasks + extra if draw(st.booleans()) else tasks
            methods.append((":method", (task,), *((label,) if label else ()), pre, tasks))
    facts = tuple(draw(st.lists(ground_atoms(bounded), max_size=8)))
    body = "\n  ".join(sexp(x) for x in ops + methods)
    return f"(defdomain generated (\n  {body}))\n(defproblem problem generated {sexp(facts)} ((g)))\n"
