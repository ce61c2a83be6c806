"""The ``--time-limit`` of the command that runs: one deadline that cooperative checks read.

A command that plans runs inside :func:`time_limit`.  Nothing interrupts the code it runs: the search
loop, the prover, the Lisp evaluator (every ``CLOCK_EVERY`` steps), reading an input (per chunk),
reading and loading a domain (per form, per fact) and evaluating plans (per plan) call :func:`check`
or compare :func:`deadline` with ``time.perf_counter()``, and past it :func:`check` raises
:class:`LimitReached` — from Python code, positioned, one line.  (The limit used to be a SIGALRM
handler that raised wherever the interpreter was, inside C code too: "returned a result with an
exception set", a SystemError traceback.)

A watchdog thread is the backstop for code that no check reaches: once the process has used
:data:`BACKSTOP` seconds of CPU past the deadline (CPU, so that a loaded machine's queue does not end a
run whose checks are merely late), or :data:`BACKSTOP_WALL` seconds have passed (a read that blocks),
it writes the same line to stderr and ends the process with ``os._exit`` and the same status (2), so
even then there is no traceback; it raises nothing in the main thread.

The deadline lives in a :class:`contextvars.ContextVar` (scoped to the ``with`` block, not a module
global that stays set), so a library caller outside any command sees no limit.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass

from plev_cli.errors import LimitReached, Loc

BACKSTOP = 1.0        # CPU seconds past the deadline after which the watchdog ends the process
BACKSTOP_WALL = 10.0  # wall-clock seconds past the deadline after which it does so anyway
WATCH_EVERY = 0.05    # seconds between the watchdog's looks at the CPU clock past the deadline
EXIT_STATUS = 2     # the status of every error a user can cause (cli.USAGE_ERROR)


@dataclass(frozen=True, slots=True)
class Limit:
    """A time limit of ``seconds``, ending at ``deadline`` (``time.perf_counter()``)."""

    seconds: float
    deadline: float

    def error(self) -> LimitReached:
        return LimitReached(f"stopped at the time limit of {self.seconds:g} s (--time-limit): no result", Loc("plev"))


_LIMIT: ContextVar[Limit | None] = ContextVar("plev_time_limit", default=None)


def deadline() -> float | None:
    """The running command's deadline (``time.perf_counter()``), or None without a limit."""
    limit = _LIMIT.get()
    return None if limit is None else limit.deadline


def sooner(own: float | None) -> float | None:
    """The sooner of ``own`` (a caller's deadline, or None) and the command's."""
    limit = _LIMIT.get()
    if limit is None:
        return own
    return limit.deadline if own is None else min(own, limit.deadline)


def check() -> None:
    """Raise the command's :class:`LimitReached` if its deadline has passed; else nothing."""
    limit = _LIMIT.get()
    if limit is not None and time.perf_counter() > limit.deadline:
        raise limit.error()


def message(limit: Limit) -> str:
    """The line the CLI prints for the limit's error (``plev: error: ...``)."""
    return f"plev: error: {limit.error().message}"


def _backstop(limit: Limit, done: threading.Event) -> None:
    """The watchdog: from the deadline on, unless the block ends first, wait for ``BACKSTOP`` s of
    the process's CPU time (or ``BACKSTOP_WALL`` s), then say the line and end the process (no Python
    code of the main thread runs again)."""
    if done.wait(max(limit.deadline - time.perf_counter(), 0.0)):
        return
    cpu = time.process_time()
    while time.process_time() - cpu < BACKSTOP and time.perf_counter() - limit.deadline < BACKSTOP_WALL:
        if done.wait(WATCH_EVERY):
            return
    try:
        os.write(2, (message(limit) + "\n").encode())
    finally:
        os._exit(EXIT_STATUS)


@contextmanager
def time_limit(seconds: float | None, grace: float = 0.0, backstop: bool = True) -> Iterator[None]:
    """Run the block under a limit of ``seconds`` (+ ``grace`` before the checks stop it); a no-op for
    None.  A limit inside another keeps the sooner deadline.  ``backstop``: start the watchdog."""
    if seconds is None:
        yield
        return
    limit = Limit(seconds, time.perf_counter() + seconds + grace)
    outer = _LIMIT.get()
    if outer is not None and outer.deadline <= limit.deadline:
        limit = outer
    token = _LIMIT.set(limit)
    done = threading.Event()
    if backstop:
        threading.Thread(target=_backstop, args=(limit, done), name="plev-time-limit", daemon=True).start()
    try:
        yield
    finally:
        done.set()
        _LIMIT.reset(token)
