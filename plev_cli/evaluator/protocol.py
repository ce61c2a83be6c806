"""The executor protocol: the messages plev and an executor exchange, one action at a time.

plev sends :class:`Start` (run this step now) and :class:`Cancel` (stop this step safely); the executor
answers :class:`Started`, :class:`Done` (outcome, measured duration, facts it observed) and may send
:class:`Log` lines at any time.  Every answer carries ``time``: the executor's clock in seconds since the
run began (wall time on a robot, simulated time in the simulator), so that plev's monitoring reads one
clock whatever executes.

On the wire (a subprocess's stdin/stdout) each message is one JSON object on one line with a ``"type"``
field; :func:`encode` and :func:`decode` are the codec.  In Python an executor is any object with the
:class:`StepExecutor` methods.  The version is :data:`PROTOCOL_VERSION`; docs/executor.md describes it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Literal, Protocol

PROTOCOL_VERSION = 1

Outcome = Literal["succeeded", "failed", "cancelled"]
Fact = tuple[str, ...]


@dataclass(frozen=True, slots=True)
class Start:
    """plev → executor: start step ``step`` (the plan's 0-based action index)."""

    step: int
    action: str  # the operator's name, e.g. "!MOVE_BASE"
    arguments: tuple[str, ...]
    planned_start: float  # when the schedule expected it to start, on the executor's clock


@dataclass(frozen=True, slots=True)
class Cancel:
    """plev → executor: stop step ``step`` safely; the executor answers with a ``cancelled`` Done."""

    step: int


@dataclass(frozen=True, slots=True)
class Started:
    step: int
    time: float


@dataclass(frozen=True, slots=True)
class Done:
    step: int
    time: float
    outcome: Outcome
    duration: float  # measured, in seconds
    facts: tuple[Fact, ...] = ()  # what the executor observed, as domain facts (optional)
    message: str = ""


@dataclass(frozen=True, slots=True)
class Log:
    time: float
    text: str
    step: int | None = None


Request = Start | Cancel
Answer = Started | Done | Log


class StepExecutor(Protocol):
    """What plev needs of an executor, in Python: send requests, receive answers, close."""

    def send(self, request: Request) -> None: ...

    def receive(self, until: float | None = None) -> Answer | None:
        """The next answer, or None when the executor's clock reaches ``until`` first."""
        ...

    def now(self) -> float: ...  # the executor's clock

    def close(self) -> None: ...


class ProtocolError(ValueError):
    """A line that is not a message of this protocol; the text says what is wrong with it."""


def encode(message: Request | Answer) -> str:
    """One message as one JSON line (without the newline)."""
    if isinstance(message, Start):
        body: dict[str, object] = {"type": "start", "step": message.step, "action": message.action,
                                   "arguments": list(message.arguments), "planned_start": message.planned_start}
    elif isinstance(message, Cancel):
        body = {"type": "cancel", "step": message.step}
    elif isinstance(message, Started):
        body = {"type": "started", "step": message.step, "time": message.time}
    elif isinstance(message, Done):
        body = {"type": "done", "step": message.step, "time": message.time, "outcome": message.outcome,
                "duration": message.duration, "facts": [list(f) for f in message.facts]}
        if message.message:
            body["message"] = message.message
    else:
        body = {"type": "log", "time": message.time, "text": message.text}
        if message.step is not None:
            body["step"] = message.step
    return json.dumps(body, separators=(",", ":"), allow_nan=False)


def decode(line: str) -> Request | Answer:
    """Parse one line; :class:`ProtocolError` names what is wrong."""
    try:
        body = json.loads(line)
    except json.JSONDecodeError as e:
        raise ProtocolError(f"not JSON: {e.msg}") from None
    except RecursionError:
        raise ProtocolError("nested too deeply") from None
    if not isinstance(body, dict):
        raise ProtocolError("not a JSON object")
    return _message(body)


def _message(body: dict[str, object]) -> Request | Answer:
    kind = body.get("type")
    try:
        if kind == "start":
            return Start(_int(body, "step"), _str(body, "action"), tuple(_strs(body, "arguments")),
                         _num(body, "planned_start"))
        if kind == "cancel":
            return Cancel(_int(body, "step"))
        if kind == "started":
            return Started(_int(body, "step"), _num(body, "time"))
        if kind == "done":
            outcome = body.get("outcome")
            if outcome not in ("succeeded", "failed", "cancelled"):
                raise ProtocolError(f"outcome must be succeeded, failed or cancelled, not {outcome!r}")
            facts = body.get("facts", [])
            if not isinstance(facts, list) or not all(isinstance(f, list) and f and all(isinstance(a, str) for a in f)
                                                      for f in facts):
                raise ProtocolError("facts must be a list of non-empty lists of strings")
            message = body.get("message", "")
            if not isinstance(message, str):
                raise ProtocolError("message must be a string")
            duration = _num(body, "duration")
            if duration < 0:
                raise ProtocolError("duration must not be negative")
            return Done(_int(body, "step"), _num(body, "time"), outcome, duration,
                        tuple(tuple(f) for f in facts), message)
        if kind == "log":
            step = body.get("step")
            if step is not None:
                step = _int(body, "step")
            return Log(_num(body, "time"), _str(body, "text"), step)
    except KeyError as e:
        raise ProtocolError(f"a {kind} message needs {e.args[0]!r}") from None
    raise ProtocolError(f"unknown message type {kind!r}")


def _int(body: dict[str, object], key: str) -> int:
    value = body[key]
    if not isinstance(value, int) or isinstance(value, bool) or value < 0:
        raise ProtocolError(f"{key} must be a non-negative integer")
    return value


def _num(body: dict[str, object], key: str) -> float:
    value = body[key]
    if not isinstance(value, (int, float)) or isinstance(value, bool) or value != value or value in (
            float("inf"), float("-inf")):
        raise ProtocolError(f"{key} must be a finite number")
    return float(value)


def _str(body: dict[str, object], key: str) -> str:
    value = body[key]
    if not isinstance(value, str):
        raise ProtocolError(f"{key} must be a string")
    return value


def _strs(body: dict[str, object], key: str) -> list[str]:
    value = body[key]
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ProtocolError(f"{key} must be a list of strings")
    return value
