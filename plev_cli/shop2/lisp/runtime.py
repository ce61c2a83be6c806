"""Run-time pieces of the safe Lisp evaluator: budgets, lexical frames, function values.

The evaluator (:mod:`plev_cli.shop2.lisp.compile`) turns Lisp forms into closures
``node(env, frame, run) -> value``: ``env`` is the clause environment of the operator, method
or axiom (the cells of its ``?variables``), ``frame`` the innermost lexical frame of a ``let``
or a function call (a list ``[parent, value, value, ...]``), ``run`` the :class:`Run` that
counts steps and call depth for one evaluation started by the planner (``None`` while no
budgeted construct has run yet).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypeAlias

from plev_cli import clock
from plev_cli.errors import Loc
from plev_cli.records import Frozen, Record, setfield
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.output import Output, printers, state_text

# Budgets of one evaluation started by the planner (one assign, eval, cost, :sort-by, ...).
# A step is one call of a function defined in the domain file, one loop iteration, or the work of a
# built-in call: one step per WORK_PER_STEP list elements or characters it takes or returns, so
# that appending, printing or sorting long data costs in proportion.  The depth is the number of
# nested calls of such functions (and of ``eval``s).  Each nested call costs the Python interpreter
# a handful of frames, so the depth limit stays far below what the planner leaves.  A value a
# built-in call, a backquote or a loop's accumulation makes may hold at most SIZE_LIMIT conses,
# symbols, numbers and string characters (counted as printed: shared structure counts every time it
# prints) and nest at most NESTING_LIMIT lists deep, the reader's nesting limit: every printer and
# comparison then meets only data it can walk.  The search's ``--time-limit`` is read every
# CLOCK_EVERY steps inside an evaluation.
STEP_LIMIT = 100_000
DEPTH_LIMIT = 1_000
FRAMES_PER_CALL = 12     # Python frames one nested call may take (measured: 5 to 8 for common bodies)
WORK_PER_STEP = 100
SIZE_LIMIT = 1_000_000
NESTING_LIMIT = 200
CLOCK_EVERY = 1024

Value: TypeAlias = object
"""A Lisp value at run time (:mod:`plev_cli.shop2.lisp.values` says which Python types)."""
Env: TypeAlias = list[object]
"""A clause environment: the cells of the clause's ``?variables`` (:mod:`plev_cli.shop2.terms`)."""
Frame: TypeAlias = list[Any]
"""A lexical frame: slot 0 the parent frame (None at the outermost one), then the values of its
variables and local functions.  Its items differ in type by position, which a list type cannot
say, hence ``Any``."""
Node: TypeAlias = Callable[[Env, Frame, "Run | None"], Value]
"""A compiled form: ``node(env, frame, run)`` evaluates it."""


def root_frame() -> Frame:
    """The frame an evaluation starts in: no parent, no variables."""
    return [None]


class EvalError(Exception):
    """Raised by compiled expressions at run time; the prover adds the goal's location."""


class TimeLimitReached(Exception):
    """The search's deadline passed during a proof or a Lisp evaluation."""


def expired() -> None:
    """A deadline read inside an evaluation or a proof has passed: the command's ``--time-limit``
    (:func:`plev_cli.clock.check` raises its LimitReached) or else the search's own (TimeLimitReached,
    which ends the search with the plans found so far)."""
    clock.check()
    raise TimeLimitReached()


class _FromClock:
    """The default of :class:`Run`'s ``deadline``: the running command's (``clock.deadline()``)."""


FROM_CLOCK = _FromClock()


class Run(Record):
    """Steps taken and the current call depth of one evaluation (its budget); ``deadline`` the
    search's (``time.perf_counter()``), None without a time limit; ``sizes`` the size and nesting of
    the lists this evaluation has measured, by ``id`` (each kept alive beside its figures)."""

    __slots__ = ("steps", "depth", "deadline", "sizes")
    steps: int
    depth: int
    deadline: float | None
    sizes: dict[int, tuple[object, int, int]]

    def __init__(self, steps: int = 0, depth: int = 0, deadline: float | None | _FromClock = FROM_CLOCK,
                 sizes: dict[int, tuple[object, int, int]] | None = None) -> None:
        self.steps = steps
        self.depth = depth
        self.deadline = clock.deadline() if isinstance(deadline, _FromClock) else deadline
        self.sizes = dict() if sizes is None else sizes

    def step(self, where: str) -> None:
        """Count one step; past :data:`STEP_LIMIT` the evaluation stops with an error."""
        self.steps += 1
        if self.steps > STEP_LIMIT:
            raise EvalError(f"Lisp evaluation took more than {STEP_LIMIT:,} steps in {where} "
                            f"(a helper that loops forever?)")
        if self.deadline is not None and not self.steps % CLOCK_EVERY and time.perf_counter() > self.deadline:
            expired()

    def charge(self, work: int, where: str) -> None:
        """Count the steps of a built-in call that took or made ``work`` elements or characters."""
        if work < WORK_PER_STEP:
            return
        before = self.steps
        self.steps += work // WORK_PER_STEP
        if self.steps > STEP_LIMIT:
            raise EvalError(f"Lisp evaluation took more than {STEP_LIMIT:,} steps in {where} "
                            f"(its data grows without end?)")
        if self.deadline is not None and before // CLOCK_EVERY != self.steps // CLOCK_EVERY \
                and time.perf_counter() > self.deadline:
            expired()

    def enter(self, where: str) -> None:
        """One call deeper; past :data:`DEPTH_LIMIT` the evaluation stops with an error."""
        self.depth += 1
        if self.depth > DEPTH_LIMIT:
            raise EvalError(f"Lisp calls nested deeper than {DEPTH_LIMIT} in {where} "
                            f"(a helper that recurses without end?)")


def shallow_work(values: Sequence[object], result: object) -> int:
    """The elements and characters a built-in call took and returned, one level deep."""
    work = len(result) if isinstance(result, (tuple, str)) else 0
    for value in values:
        if type(value) is tuple or isinstance(value, str):
            work += len(value)
    return work


def check_value(value: object, run: Run | None, where: str) -> object:
    """``value`` itself, or an :class:`EvalError` when it is larger than :data:`SIZE_LIMIT` or nests
    deeper than :data:`NESTING_LIMIT` (measured without recursion; lists met before are not walked
    again, so a list built from shared parts costs its distinct parts)."""
    if isinstance(value, str):
        if len(value) > SIZE_LIMIT:
            raise EvalError(f"{where} made a string of {len(value):,} characters, more than plev's limit of "
                            f"{SIZE_LIMIT:,}")
        return value
    if not isinstance(value, tuple) or not value:
        return value
    size, nesting = measure(value, run.sizes if run is not None else {})
    if size > SIZE_LIMIT:
        raise EvalError(f"{where} made a value of more than {SIZE_LIMIT:,} elements as printed "
                        f"(data that doubles without end?)")
    if nesting > NESTING_LIMIT:
        raise EvalError(f"{where} made a list nested more than {NESTING_LIMIT} levels deep, plev's limit")
    return value


def _atom_size(x: object) -> int:
    return len(x) if isinstance(x, str) else 1


def measure(value: tuple[object, ...], known: dict[int, tuple[object, int, int]]) -> tuple[int, int]:
    """The printed size (capped a little past :data:`SIZE_LIMIT`) and nesting of a list, by an explicit
    stack; every list measured is remembered in ``known``."""
    if id(value) in known:
        _, size, nesting = known[id(value)]
        return size, nesting
    stack: list[tuple[tuple[object, ...], bool]] = [(value, False)]
    while stack:
        item, ready = stack.pop()
        if id(item) in known:
            continue
        if ready:
            size, nesting = 1, 1
            for e in item:
                if isinstance(e, tuple) and e:
                    _, inner_size, inner = known[id(e)]
                    size += inner_size
                    nesting = max(nesting, inner + 1)
                else:
                    size += _atom_size(e)
            known[id(item)] = (item, min(size, SIZE_LIMIT + 1), nesting)
            continue
        stack.append((item, True))
        for e in item:
            if isinstance(e, tuple) and e and id(e) not in known:
                stack.append((e, False))
    _, size, nesting = known[id(value)]
    return size, nesting


class FuncRef:
    """A function used as a value (``#'f``): ``name`` for messages and for the :sort-by fast
    path, ``fn`` a plain Python callable taking the Lisp arguments."""

    __slots__ = ("name", "fn")

    def __init__(self, name: str, fn: Callable[..., object]):
        self.name, self.fn = name, fn

    def __repr__(self) -> str:
        return f"#'{self.name}"


class Closure(FuncRef):
    """A function of the domain file (a ``defun``, ``lambda``, ``flet`` or ``labels`` function)
    with the lexical frame (and clause environment) it closes over.  ``fn`` runs it under a fresh budget (for callers
    outside the evaluator, such as the :sort-by comparator); :meth:`invoke` inside one."""

    __slots__ = ("lambda_", "frame", "env")

    def __init__(self, name: str, lambda_: Lambda, frame: Frame | None, env: Env):
        super().__init__(name, self._call_fresh)
        self.lambda_, self.frame, self.env = lambda_, frame, env

    def _call_fresh(self, *args: object) -> object:
        return guarded(lambda: self.invoke(list(args), Run()))

    def invoke(self, args: list[Value], run: Run) -> Value:
        """Bind the arguments in a new frame and run the body, counting a step and a level."""
        lam = self.lambda_
        run.step(self.name)
        run.enter(self.name)
        frame: Frame = [self.frame] + [None] * lam.size
        lam.bind(self.env, frame, args, run)
        value: object = ()
        env = self.env
        for node in lam.body:
            value = node(env, frame, run)
        run.depth -= 1
        return value


class Lambda(Frozen):
    """A compiled lambda: ``bind(env, frame, args, run)`` fills the frame's parameter slots (or
    raises :class:`EvalError` on a wrong argument count), ``body`` is the list of forms,
    ``size`` the number of slots its frame needs."""

    __slots__ = ("name", "size", "bind", "body")
    name: str
    size: int
    bind: Callable[[Env, Frame, list[Value], Run], None]
    body: Sequence[Node]

    def __init__(self, name: str, size: int, bind: Callable[[Env, Frame, list[Value], Run], None],
                 body: Sequence[Node] | None = None) -> None:
        setfield(self, "name", name)
        setfield(self, "size", size)
        setfield(self, "bind", bind)
        setfield(self, "body", tuple() if body is None else body)


def guarded(thunk: Callable[[], Value]) -> Value:
    """Run an evaluation with room on Python's stack for :data:`DEPTH_LIMIT` nested calls (the
    interpreter's recursion limit is raised for the evaluation and restored after it); should
    Python's limit still be reached, it becomes an :class:`EvalError` like the budgets."""
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(limit + DEPTH_LIMIT * FRAMES_PER_CALL)
    try:
        return thunk()
    except RecursionError:
        raise EvalError("Lisp evaluation nested deeper than plev's interpreter allows") from None
    finally:
        sys.setrecursionlimit(limit)


class Library(Record):
    """The Lisp definitions of one domain file and the extensions the user registered.

    ``function_names``/``global_names`` are known before any body is compiled (so functions may
    call each other in any order); ``functions`` and ``globals`` are filled while loading."""

    __slots__ = ("function_names", "global_names", "functions", "globals", "extensions", "warnings", "output",
                 "refused", "state_view", "deadline", "notes")
    function_names: set[str]
    global_names: set[str]
    functions: dict[str, Closure]
    globals: dict[str, object]
    extensions: Mapping[str, Callable[..., object]]
    warnings: list[str] | None      # collects load-time warnings; None: they are errors
    output: Output   # where helpers' printing goes
    refused: dict[tuple[Loc | None, str], str]   # calls refused if reached: (where, what): why
    state_view: Callable[[], Sequence[object]] | None     # the planner's current facts (print-current-state)
    deadline: float | None   # the running search's time limit (time.perf_counter()), read inside evaluations
    notes: dict[Loc, str]   # what planning met and took as SHOP3 does (-v): where: what

    def __init__(self, function_names: set[str] | None = None, global_names: set[str] | None = None,
                 functions: dict[str, Closure] | None = None, globals: dict[str, object] | None = None,
                 extensions: Mapping[str, Callable[..., object]] | None = None, warnings: list[str] | None = None,
                 output: Output | None = None, refused: dict[tuple[Loc | None, str], str] | None = None,
                 state_view: Callable[[], Sequence[object]] | None = None, deadline: float | None = None,
                 notes: dict[Loc, str] | None = None) -> None:
        self.function_names = set() if function_names is None else function_names
        self.global_names = set() if global_names is None else global_names
        self.functions = dict() if functions is None else functions
        self.globals = dict() if globals is None else globals
        self.extensions = dict() if extensions is None else extensions
        self.warnings = warnings
        self.output = Output() if output is None else output
        self.refused = dict() if refused is None else refused
        self.state_view = state_view
        self.deadline = deadline
        self.notes = dict() if notes is None else notes

    def new_run(self) -> Run:
        """The budget of one evaluation that starts outside any, under the search's deadline."""
        return Run(deadline=clock.sooner(self.deadline))

    def function_value(self, name: str) -> FuncRef | None:
        """The function a symbol names (for ``funcall``/``apply``/``#'f``), or None."""
        if name in self.functions:
            return self.functions[name]
        higher = lisp.HIGHER_ORDER.get(name) if name not in self.extensions else None
        if higher is not None:   # #'member as a value takes the keyword arguments too
            return HigherRef(name, higher)
        plain = self.extensions.get(name) or lisp.FUNCTIONS.get(name) or self.printer(name)
        return FuncRef(name, plain) if plain is not None else None


    def printer(self, name: str) -> Callable[..., object] | None:
        """A printing function writing to this library's output, or None."""
        if name == "PRINT-CURRENT-STATE":
            return self.print_state
        return printers(self.output).get(name)

    def print_state(self, *options: object) -> object:
        """SHOP3's ``(print-current-state [:sorted t])``: the planner's facts on the output, T."""
        if self.state_view is None:
            raise EvalError("print-current-state: there is no current state (it is called outside planning)")
        atoms: Sequence[object] = self.state_view()
        if len(options) >= 2 and options[0] == ":SORTED" and lisp.truthy(options[1]):
            atoms = sorted(atoms, key=lisp.fmt)
        self.output.write(state_text(atoms))
        return "T"


class HigherRef(FuncRef):
    """A whitelisted function that calls function arguments, used as a value (``#'member``):
    ``higher(apply, *args)``; ``fn`` runs it under a fresh budget for callers outside the
    evaluator."""

    __slots__ = ("higher",)

    def __init__(self, name: str, higher: Callable[..., object]):
        super().__init__(name, self._call_fresh)
        self.higher = higher

    def _call_fresh(self, *args: object) -> object:
        run = Run()

        def apply(function: object, call_args: list[object]) -> object:
            if isinstance(function, Closure):
                return function.invoke(call_args, run)
            if isinstance(function, FuncRef):
                return function.fn(*call_args)
            raise EvalError(f"{lisp.fmt(function)} is not a function")
        return guarded(lambda: self.higher(apply, *args))
