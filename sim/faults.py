"""Faults in the simulator: a seeded spec of what goes wrong, and the simulator as a step executor that
suffers them (the ``plev_cli.evaluator.protocol.StepExecutor`` the replanning loop drives).

The spec (``--faults SPEC``: a JSON file, or the JSON text itself; docs/replanning.md)::

    {"failures":  [{"operator": "!PICK_FROM_TRAY", "p": 0.3, "at": [0.2, 0.8], "drop": "tray"}],
     "slowdowns": [{"operator": "*", "p": 0.2, "factor": 2.5}],
     "events":    [{"at": 25.0, "close": "DOOR1"}, {"at": 3.0, "move": "PEPPERMILL", "to": "floor"}]}

- a *failure* stops an attempt of the operator (``"*"``: any) with probability ``p`` at a fraction of its
  motion drawn uniformly from ``at``; the joints stop where they are — except a pick or place, whose object
  slips out (``drop``: back onto its tray area, or to the ``floor``: lost) while the arm completes its
  motion and comes back without it;
- a *slowdown* makes an attempt take ``factor`` times as long (every motion sample held ``factor`` times);
- an *event* changes the world at a time of the run's clock: a door closes (``close``) or opens
  (``open``), an object on the tray moves to another tray area or to the ``floor``.

Draws depend only on (seed, run, attempt), the attempt being the executor's count of Start requests, so a
run is reproducible and never depends on timing.  Nothing tells the planner about a fault: it sees only
what the robot observes (:func:`observe`), in the facts of a Done — the robot's area, torso, arms, the
objects, and the state of a door beside it (or in the way of a drive).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.protocol import Fact, Outcome, Start

from .behaviour import Behaviour, Phase, Status
from .behaviours import make_behaviour, validate_step
from .executor import Simulator
from .state import ARM_SYMBOLS, InitialState, RunContext, arm_posture, near
from .stepper import SimStepper
from .urdf import ARM_JOINTS, BASE_JOINTS, TORSO_JOINT

POSTURE_TOLERANCE = 0.05  # rad or m: a joint this close to a named posture is in it
DRIVES = ("!MOVE_BASE_PARAM", "!MOVE_BASE_BLIND")
GRASPS = ("!PICK_FROM_TRAY", "!PLACE_ON_TRAY")  # their failure: the object slips, the arm comes back without it


@dataclass(frozen=True, slots=True)
class Failure:
    operator: str  # upper case, "*" for any
    p: float
    at: tuple[float, float] = (0.0, 1.0)
    drop: str = "tray"  # tray | floor


@dataclass(frozen=True, slots=True)
class Slowdown:
    operator: str
    p: float
    factor: float


@dataclass(frozen=True, slots=True)
class Event:
    at: float
    kind: str  # close | open | move
    what: str  # the door or object
    to: str = ""  # move: a tray area or "FLOOR"


@dataclass(frozen=True, slots=True)
class AttemptFault:
    """What the spec drew for one attempt: stop at this fraction of the motion (None: no failure)."""

    fail_at: float | None = None
    drop: str = "tray"
    factor: float = 1.0


@dataclass(frozen=True, slots=True)
class FaultSpec:
    failures: tuple[Failure, ...] = ()
    slowdowns: tuple[Slowdown, ...] = ()
    events: tuple[Event, ...] = ()

    def draw(self, seed: int, run: int, attempt: int, operator: str) -> AttemptFault:
        """The fault of one attempt; the same (seed, run, attempt) always draws the same."""
        rng = np.random.default_rng([seed, run, attempt, 0xFA17])
        fail_at, drop, factor = None, "tray", 1.0
        for f in self.failures:
            u, where = rng.random(), rng.uniform(*f.at)  # drawn whether it applies or not: stable streams
            if fail_at is None and _applies(f.operator, operator) and u < f.p:
                fail_at, drop = float(where), f.drop
        for s in self.slowdowns:
            u = rng.random()
            if _applies(s.operator, operator) and u < s.p:
                factor *= s.factor
        return AttemptFault(fail_at, drop, factor)

    @property
    def empty(self) -> bool:
        return not (self.failures or self.slowdowns or self.events)


def _applies(pattern: str, operator: str) -> bool:
    return pattern == "*" or pattern == operator.upper()


# --------------------------------------------------------------------------- reading a spec


def load_spec(arg: str) -> FaultSpec:
    """``--faults``: a JSON file, or (starting with ``{``) the JSON text itself."""
    if arg.lstrip().startswith("{"):
        return parse_spec(arg, "--faults")
    try:
        text = Path(arg).read_text(encoding="utf-8")
    except OSError as e:
        raise DataError(f"cannot read the fault spec: {e.strerror or e}", Loc(arg)) from None
    return parse_spec(text, arg)


def parse_spec(text: str, source: str) -> FaultSpec:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise DataError(f"not JSON: {e.msg}", Loc(source, e.lineno, e.colno)) from None
    if not isinstance(data, dict):
        raise DataError("a fault spec is a JSON object", Loc(source))
    unknown = sorted(set(data) - {"failures", "slowdowns", "events", "comment"})
    if unknown:
        raise DataError(f"unknown key(s) {', '.join(unknown)} (failures, slowdowns, events)", Loc(source))
    where = _Where(source)
    return FaultSpec(tuple(_failure(x, where.at("failures", i)) for i, x in enumerate(_list(data, "failures", where))),
                     tuple(_slowdown(x, where.at("slowdowns", i)) for i, x in enumerate(_list(data, "slowdowns",
                                                                                                where))),
                     tuple(sorted((_event(x, where.at("events", i)) for i, x in enumerate(_list(data, "events",
                                                                                                  where))),
                                  key=lambda e: e.at)))


@dataclass(frozen=True, slots=True)
class _Where:
    source: str
    path: str = ""

    def at(self, *keys: object) -> _Where:
        path = self.path
        for k in keys:
            path += f"[{k}]" if isinstance(k, int) else (f".{k}" if path else str(k))
        return _Where(self.source, path)

    def error(self, what: str) -> DataError:
        return DataError(f"{self.path or 'the spec'}: {what}", Loc(self.source))


def _list(data: Mapping, key: str, where: _Where) -> list:
    value = data.get(key, [])
    if not isinstance(value, list):
        raise where.at(key).error("must be a list")
    return value


def _obj(x: object, where: _Where, allowed: set[str]) -> dict:
    if not isinstance(x, dict):
        raise where.error("must be an object")
    extra = sorted(set(x) - allowed - {"comment"})
    if extra:
        raise where.error(f"unknown key(s) {', '.join(extra)} ({', '.join(sorted(allowed))})")
    return x


def _prob(x: dict, where: _Where) -> float:
    p = x.get("p")
    if not isinstance(p, (int, float)) or isinstance(p, bool) or not 0 <= p <= 1:
        raise where.at("p").error("must be a probability between 0 and 1")
    return float(p)


def _operator(x: dict, where: _Where) -> str:
    op = x.get("operator", "*")
    if not isinstance(op, str) or not op:
        raise where.at("operator").error("must be an operator name or \"*\"")
    return op.upper()


def _failure(x: object, where: _Where) -> Failure:
    d = _obj(x, where, {"operator", "p", "at", "drop"})
    at = d.get("at", [0.0, 1.0])
    if not (isinstance(at, list) and len(at) == 2 and all(isinstance(a, (int, float)) for a in at)
            and 0 <= at[0] <= at[1] <= 1):
        raise where.at("at").error("must be [lo, hi] with 0 <= lo <= hi <= 1")
    drop = d.get("drop", "tray")
    if drop not in ("tray", "floor"):
        raise where.at("drop").error("must be \"tray\" or \"floor\"")
    return Failure(_operator(d, where), _prob(d, where), (float(at[0]), float(at[1])), drop)


def _slowdown(x: object, where: _Where) -> Slowdown:
    d = _obj(x, where, {"operator", "p", "factor"})
    k = d.get("factor")
    if not isinstance(k, (int, float)) or isinstance(k, bool) or not 1 <= k <= 100:
        raise where.at("factor").error("must be a number from 1 to 100")
    return Slowdown(_operator(d, where), _prob(d, where), float(k))


def _event(x: object, where: _Where) -> Event:
    d = _obj(x, where, {"at", "close", "open", "move", "to"})
    t = d.get("at")
    if not isinstance(t, (int, float)) or isinstance(t, bool) or t < 0:
        raise where.at("at").error("must be a time in seconds, not negative")
    kinds = [k for k in ("close", "open", "move") if k in d]
    if len(kinds) != 1 or not isinstance(d[kinds[0]], str):
        raise where.error("needs exactly one of close, open (a door) or move (an object)")
    kind = kinds[0]
    to = d.get("to", "")
    if kind == "move" and not (isinstance(to, str) and to):
        raise where.at("to").error("a move needs \"to\": a tray area or \"floor\"")
    return Event(float(t), kind, d[kind].upper(), str(to).upper())


# --------------------------------------------------------------------------- observing the world


def observe(ctx: RunContext, closed: set[str], seen_doors: Iterable[str] = ()) -> tuple[Fact, ...]:
    """What the robot sees of itself and of the doors in ``seen_doors``, in the executor's vocabulary
    (docs/replanning.md): its area (within 0.1 m of one, else NONE and the area it was last at), torso and arm postures (a named one
    within 0.05, else UNKNOWN), where each object is, and each seen door's state."""
    w, q = ctx.world, ctx.scene.positions()
    area = next((a for a in sorted(w.areas) if near(w, q[BASE_JOINTS[0]], q[BASE_JOINTS[1]], a)), "NONE")
    facts: list[Fact] = [("ROBOT-AT", area)]
    if area == "NONE" and ctx.state.left is not None:
        facts.append(("ROBOT-LEFT", ctx.state.left))  # between places: the one the base was last at
    torso = next((name for name, v in sorted(w.robot.torso.postures.items())
                  if abs(q[TORSO_JOINT] - v) <= POSTURE_TOLERANCE), "UNKNOWN")
    facts.append(("TORSO", torso))
    for arm, side in sorted(ARM_SYMBOLS.items()):
        facts.append(("ARM", arm, _arm_posture(ctx, side, q)))
    for obj in sorted(ctx.scene.objects):
        facts.append(("OBJECT", obj) + _where_object(ctx, obj))
    for door in sorted(seen_doors):
        facts.append(("DOOR", door, "CLOSED" if door in closed else "OPEN"))
    return tuple(facts)


def _arm_posture(ctx: RunContext, side: str, q: Mapping[str, float]) -> str:
    for name in ("SIDE", "TUCKED", "CARRY"):
        target = arm_posture(ctx.world, side, name)
        if all(abs(q[j] - v) <= POSTURE_TOLERANCE * 2 for j, v in zip(ARM_JOINTS[side], target)):
            return name
    return "UNKNOWN"


def _where_object(ctx: RunContext, obj: str) -> tuple[str, ...]:
    st = ctx.state
    for area, o in st.tray.items():
        if o == obj:
            return ("TRAY", area)
    for side, o in st.holding.items():
        if o == obj:
            return ("GRIPPER", next(a for a, s in ARM_SYMBOLS.items() if s == side))
    return ("LOST",)


# --------------------------------------------------------------------------- the faulty step executor


@dataclass(slots=True)
class _Attempt:
    """One started step's fault (as drawn), the behaviour's update count at which it fails (None: never)."""

    fault: AttemptFault
    fail_at: int | None = None
    updates: int = 0
    blocked: str | None = None  # the closed door a drive cannot pass


class FaultySim(SimStepper):
    """The simulator (``sim.stepper.SimStepper``, its one tick loop) from ``init`` with the faults of
    ``spec``: the stepper's hooks draw each Start's fault, make it strike, and report what the robot
    observes; the events happen after the physics steps.  A failed action fails alone (the replanning loop
    continues on the same executor)."""

    def __init__(self, simulator: Simulator, init: InitialState, spec: FaultSpec = FaultSpec(), seed: int = 0,
                 run: int = 0, noise: bool = True):
        state = simulator.reset(init)
        ctx = RunContext(simulator.world, simulator.scene, simulator.navigator, state, seed, run, simulator.dt,
                         noise)
        SimStepper.__init__(self, ctx, on_tick=self._events, stop_on_failure=False)
        self.spec, self.seed, self.run = spec, seed, run
        self.attempts = 0
        self.attempt: dict[int, _Attempt] = {}
        self.closed: set[str] = set()
        self.events: list[Event] = list(spec.events)
        self.faults: list[tuple[float, str]] = []  # (time, what happened): for the record

    def close(self) -> None:
        for step in sorted(self.running):
            self.end_step(step, "cancelled", "cancelled", "the executor was closed")

    # -- the stepper's hooks
    def behaviour(self, request: Start) -> Behaviour:
        step = (request.action.upper(),) + tuple(a.upper() for a in request.arguments)
        validate_step(self.ctx.world, step, Loc("start"))
        self.attempts += 1
        fault = self.spec.draw(self.seed, self.run, self.attempts, step[0])
        self.attempt[request.step] = _Attempt(fault)
        return make_behaviour(step, request.step, self.ctx)

    def initialise(self, b: Behaviour) -> Status:
        a = self.attempt[b.index]
        fault = a.fault
        a.blocked = self._blocked_door(b)
        if a.blocked:
            self.faults.append((self.now(), f"{a.blocked} is closed: {_show(b)} cannot pass"))
            b.abort("failure", f"{a.blocked} is closed")
            return Status.FAILURE
        if b.initialise() is Status.FAILURE:
            return Status.FAILURE
        if fault.factor != 1.0:
            b.phases = [_stretch(ph, fault.factor) for ph in b.phases]
            self.faults.append((self.now(), f"{_show(b)} runs {fault.factor:g}x slower"))
        total = sum(len(ph.samples) for ph in b.phases)
        a.fail_at = None if fault.fail_at is None else max(1, int(fault.fail_at * total))
        return Status.RUNNING

    def update(self, b: Behaviour) -> Status:
        a = self.attempt[b.index]
        a.updates += 1
        grasp = b.operator in GRASPS
        if a.fail_at is not None and a.updates >= a.fail_at and not grasp:
            return self._fail(b, a)
        status = b.update()
        if status is Status.SUCCESS and grasp and a.fail_at is not None:
            return self._fail(b, a)  # the object slipped: the arm came back without it
        return status

    def observed(self, b: Behaviour, outcome: Outcome) -> tuple[Fact, ...]:
        """After a failure: everything the robot sees; after a success beside a door: the door's state."""
        a = self.attempt.get(b.index)
        doors = self._doors_beside()
        if outcome != "succeeded":
            return observe(self.ctx, self.closed, doors | ({a.blocked} if a and a.blocked else set()))
        return tuple(("DOOR", d, "CLOSED" if d in self.closed else "OPEN") for d in sorted(doors))

    # -- the faults
    def _blocked_door(self, b: Behaviour) -> str | None:
        """A closed door between a drive's two near-door areas (the drive cannot pass it)."""
        if b.operator not in DRIVES:
            return None
        areas = self.ctx.world.areas
        a, c = areas.get(b.args[0]), areas.get(b.args[-1])
        if a is not None and c is not None and a.door and a.door == c.door and a.door in self.closed:
            return a.door
        return None

    def _fail(self, b: Behaviour, a: _Attempt) -> Status:
        what = _show(b)
        if b.operator in GRASPS:
            self._drop(b, a.fault.drop)
            what += f" dropped {b.args[0]}" + (" on the floor" if a.fault.drop == "floor" else " back onto the tray")
        self.faults.append((self.now(), f"{what}: failed"))
        b.abort("failure", "the action failed (injected fault)")
        return Status.FAILURE

    def _drop(self, b: Behaviour, where: str) -> None:
        """The object of a failing pick or place: back on the tray area it came from (or was headed to), or
        lost to the floor; the symbolic state follows what happened to it."""
        st, obj = self.ctx.state, b.args[0]
        side = ARM_SYMBOLS[b.args[1]]
        area = next((a for a, o in st.tray.items() if o == obj), b.args[2] if len(b.args) > 2 else None)
        st.holding.pop(side, None)
        st.tray = {a: o for a, o in st.tray.items() if o != obj}
        if where == "tray" and area is not None:
            st.tray[area] = obj
            self._put_on_tray(obj, area)
        else:
            self.ctx.scene.detach(obj)

    def _put_on_tray(self, obj: str, area: str) -> None:
        w = self.ctx.world
        x, y = w.robot.tray_areas[area]
        top = w.robot.tray_center[2] + w.robot.tray_size[2] / 2 + 0.09
        if obj in self.ctx.scene.objects:
            self.ctx.scene.attach(obj, "base_link", (x, y, top))

    def _doors_beside(self) -> set[str]:
        """The doors the robot can see: the door of the near-door area it is in."""
        area = self.ctx.state.area
        door = self.ctx.world.areas[area].door if area is not None and area in self.ctx.world.areas else None
        return {door} if door else set()

    def _events(self, now: float) -> None:
        """The stepper's on_tick: the events due by ``now``."""
        while self.events and self.events[0].at <= now + 1e-9:
            e = self.events.pop(0)
            if e.kind == "close":
                self.closed.add(e.what)
                self.faults.append((now, f"{e.what} closes"))
                self._stop_drives_through(e.what)
            elif e.kind == "open":
                self.closed.discard(e.what)
                self.faults.append((now, f"{e.what} opens"))
            else:
                self._move(e)

    def _stop_drives_through(self, door: str) -> None:
        for step in sorted(self.running):
            b = self.running[step][0]
            if self._blocked_door(b) == door:
                self.faults.append((self.now(), f"{_show(b)} stopped at {door}"))
                self.end_step(step, "failed", "failure", f"{door} closed in front of the robot")

    def _move(self, e: Event) -> None:
        st = self.ctx.state
        if e.what not in st.tray.values():
            return  # held or gone: nothing to move
        st.tray = {a: o for a, o in st.tray.items() if o != e.what}
        if e.to in self.ctx.world.robot.tray_areas and e.to not in st.tray:
            st.tray[e.to] = e.what
            self._put_on_tray(e.what, e.to)
            self.faults.append((self.now(), f"{e.what} moved to {e.to}"))
        else:
            self.ctx.scene.detach(e.what)
            self.faults.append((self.now(), f"{e.what} fell to the floor"))


def _show(b: Behaviour) -> str:
    return " ".join((b.operator,) + b.args)


def _stretch(ph: Phase, factor: float) -> Phase:
    """The phase ``factor`` times as long: every sample repeated (a slower motion through the same poses)."""
    n = len(ph.samples)
    if n == 0:
        return ph
    idx = np.minimum((np.arange(int(round(n * factor))) / factor).astype(int), n - 1)
    return Phase(ph.joints, ph.samples[idx], ph.then)


__all__ = ["AttemptFault", "Event", "Failure", "FaultSpec", "FaultySim", "Slowdown", "load_spec", "observe",
           "parse_spec"]
