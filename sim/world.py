"""The world description (``sim/world.json``): rooms, walls with doors, furniture, every area symbol of the
domain with its pose, and the robot's geometry and speed limits.

The simulator builds its PyBullet scene from it; estimates for drives the robot has not experienced read
the same file.  Loading validates everything; a problem is a DataError at the file:line:col of its key.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.files import read_text

DEFAULT_WORLD = Path(__file__).resolve().parent / "world.json"
AREA_KINDS = ("manipulation", "premanipulation", "neardoor", "other")


@dataclass(frozen=True, slots=True)
class Pose:
    x: float
    y: float
    yaw: float


@dataclass(frozen=True, slots=True)
class Box:
    """An axis-aligned static box (a wall piece, a lintel, a piece of furniture)."""

    name: str
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Door:
    name: str
    wall: int
    center: tuple[float, float]
    width: float
    clear_height: float
    property: str


@dataclass(frozen=True, slots=True)
class Area:
    name: str
    pose: Pose
    room: str
    kind: str
    premanipulation: str | None = None  # for a manipulation area: where blind motions back out to
    door: str | None = None


@dataclass(frozen=True, slots=True)
class Speed:
    speed: float  # m/s
    accel: float  # m/s²


@dataclass(frozen=True, slots=True)
class Drive:
    modes: Mapping[str, Speed]  # SLOW, FAST, BLIND
    turn_speed: float
    turn_accel: float
    turn_min_path: float  # shorter paths are driven holonomically, without turning to face the path
    turn_blend: float  # over the last metres of a path the heading turns towards the goal's while driving
    door_speed: float  # speed cap inside a door zone
    door_zone: float  # half length of the zone on either side of a door's wall
    planning_time: float
    blind_settle: float
    clearance: float  # obstacle inflation of the path planner (the base's inscribed radius + margin)
    grid: float


@dataclass(frozen=True, slots=True)
class Torso:
    column: tuple[float, float, float]
    head: tuple[float, float, float]
    x: float
    postures: Mapping[str, float]
    speed_down: float
    speed_up: float
    accel: float
    latency: float


@dataclass(frozen=True, slots=True)
class Arms:
    shoulder: tuple[float, float, float]
    upper: float
    fore: float
    radius: float
    joint_speed: tuple[float, ...]
    joint_accel: tuple[float, ...]
    latency: float  # before a tuck (the tuck action needs no motion planning)
    planning_time: float  # before a planned arm motion (carry posture, to the side, pick, place)
    planned_speed: float  # velocity scaling of planned arm motions
    postures: Mapping[str, tuple[float, ...]]  # right arm; the left arm mirrors the pan joint
    gripper_time: float
    place_slowdown: float


@dataclass(frozen=True, slots=True)
class Noise:
    planning_time: float
    blind_settle: float
    speed: float
    joint_speed: float
    latency: float
    arm_planning_time: float


@dataclass(frozen=True, slots=True)
class RobotSpec:
    base: tuple[float, float]  # radius and height of the round base
    tray_size: tuple[float, float, float]
    tray_center: tuple[float, float, float]
    tray_areas: Mapping[str, tuple[float, float]]
    torso: Torso
    arms: Arms
    drive: Drive
    noise: Noise


@dataclass(frozen=True, slots=True)
class World:
    source: str
    wall_height: float
    wall_thickness: float
    rooms: Mapping[str, tuple[tuple[float, float], tuple[float, float]]]
    walls: tuple[tuple[tuple[float, float], tuple[float, float]], ...]
    doors: Mapping[str, Door]
    furniture: Mapping[str, Box]
    areas: Mapping[str, Area]
    robot: RobotSpec

    def area(self, name: str) -> Area:
        return self.areas[name]

    def bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        lo = (min(r[0][0] for r in self.rooms.values()), min(r[0][1] for r in self.rooms.values()))
        hi = (max(r[1][0] for r in self.rooms.values()), max(r[1][1] for r in self.rooms.values()))
        return lo, hi

    def static_boxes(self) -> list[Box]:
        """Wall pieces (doors cut out, a lintel above each door) and furniture."""
        boxes: list[Box] = []
        for i, wall in enumerate(self.walls):
            doors = sorted((d for d in self.doors.values() if d.wall == i), key=lambda d: d.center)
            boxes.extend(_wall_boxes(i, wall, doors, self.wall_thickness, self.wall_height))
        boxes.extend(self.furniture[k] for k in sorted(self.furniture))
        return boxes


def _wall_boxes(i: int, wall, doors: list[Door], t: float, h: float) -> list[Box]:
    (x0, y0), (x1, y1) = wall
    along_x = abs(y1 - y0) < 1e-9
    a0, a1 = (min(x0, x1), max(x0, x1)) if along_x else (min(y0, y1), max(y0, y1))
    c = y0 if along_x else x0
    pieces: list[tuple[str, float, float, float, float]] = []
    cursor = a0
    for d in doors:
        mid = d.center[0] if along_x else d.center[1]
        pieces.append((f"WALL{i}_{len(pieces)}", cursor, mid - d.width / 2, 0.0, h))
        pieces.append((f"LINTEL_{d.name}", mid - d.width / 2, mid + d.width / 2, d.clear_height, h))
        cursor = mid + d.width / 2
    pieces.append((f"WALL{i}_{len(pieces)}", cursor, a1, 0.0, h))
    out = []
    for name, s0, s1, z0, z1 in pieces:
        if s1 - s0 <= 1e-9 or z1 - z0 <= 1e-9:
            continue
        if along_x:
            out.append(Box(name, (s0, c - t / 2, z0), (s1, c + t / 2, z1)))
        else:
            out.append(Box(name, (c - t / 2, s0, z0), (c + t / 2, s1, z1)))
    return out


# --------------------------------------------------------------------------- loading


class _Where:
    """Finds the line and column of a key in the JSON text, so errors point at it."""

    def __init__(self, name: str, text: str):
        self.name, self.text = name, text

    def at(self, *keys) -> Loc:
        pos = 0
        for key in keys:
            if isinstance(key, int):
                continue
            found = self.text.find(f'"{key}"', pos)
            if found >= 0:
                pos = found
        line = self.text.count("\n", 0, pos) + 1
        col = pos - (self.text.rfind("\n", 0, pos) + 1) + 1
        return Loc(self.name, line, col)


def load_world(path=None) -> World:
    """Read and validate a world description (default ``sim/world.json``)."""
    path = Path(path) if path is not None else DEFAULT_WORLD
    text = read_text(path)   # the same checks and words as every input file (no such file, a device, ...)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise DataError(f"not JSON: {e.msg}", Loc(str(path), e.lineno, e.colno)) from None
    w = _Where(str(path), text)
    return _parse(data, w)


def _get(obj, key, w: _Where, *ctx, kind=None):
    if not isinstance(obj, dict) or key not in obj:
        raise DataError(f"missing key '{key}'" + (f" in {'/'.join(map(str, ctx))}" if ctx else ""), w.at(*ctx))
    value = obj[key]
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise DataError(f"'{key}' must be a number", w.at(*ctx, key))
        return float(value)
    if kind is not None and not isinstance(value, kind):
        raise DataError(f"'{key}' must be a {kind.__name__}", w.at(*ctx, key))
    return value


def _vec(obj, key, n, w: _Where, *ctx) -> tuple[float, ...]:
    value = _get(obj, key, w, *ctx, kind=list)
    if len(value) != n or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        raise DataError(f"'{key}' must be a list of {n} numbers", w.at(*ctx, key))
    return tuple(float(v) for v in value)


def _vec2(obj, key, w: _Where, *ctx) -> tuple[float, float]:
    x, y = _vec(obj, key, 2, w, *ctx)
    return x, y


def _vec3(obj, key, w: _Where, *ctx) -> tuple[float, float, float]:
    x, y, z = _vec(obj, key, 3, w, *ctx)
    return x, y, z


def _nonneg_or_positive(obj, key, w: _Where, *ctx) -> float:
    return _nonneg(obj, key, w, *ctx) if key == "turn_blend" else _positive(obj, key, w, *ctx)


def _positive(obj, key, w: _Where, *ctx) -> float:
    value = _get(obj, key, w, *ctx, kind=float)
    if value <= 0:
        raise DataError(f"'{key}' must be positive", w.at(*ctx, key))
    return value


def _nonneg(obj, key, w: _Where, *ctx) -> float:
    value = _get(obj, key, w, *ctx, kind=float)
    if value < 0:
        raise DataError(f"'{key}' must not be negative", w.at(*ctx, key))
    return value


def _parse(data, w: _Where) -> World:
    if not isinstance(data, dict):
        raise DataError("the world description must be a JSON object", w.at())
    rooms = {str(k).upper(): (_vec2(v, "min", w, "rooms", k), _vec2(v, "max", w, "rooms", k))
             for k, v in sorted(_get(data, "rooms", w, kind=dict).items())}
    walls = tuple((_vec2(v, "from", w, "walls"), _vec2(v, "to", w, "walls"))
                  for v in _get(data, "walls", w, kind=list))
    for i, (a, b) in enumerate(walls):
        if abs(a[0] - b[0]) > 1e-9 and abs(a[1] - b[1]) > 1e-9:
            raise DataError(f"wall {i} is not axis-aligned", w.at("walls"))
    doors = {str(k).upper(): _door(str(k).upper(), v, w, len(walls)) for k, v in
             sorted(_get(data, "doors", w, kind=dict).items())}
    furniture = {}
    for k, v in sorted(_get(data, "furniture", w, kind=dict).items()):
        lo, hi = _vec2(v, "min", w, "furniture", k), _vec2(v, "max", w, "furniture", k)
        h = _positive(v, "height", w, "furniture", k)
        furniture[str(k).upper()] = Box(str(k).upper(), (lo[0], lo[1], 0.0), (hi[0], hi[1], h))
    areas = {str(k).upper(): _area(str(k).upper(), v, w, rooms, doors) for k, v in
             sorted(_get(data, "areas", w, kind=dict).items())}
    for area in areas.values():
        if area.premanipulation is not None and area.premanipulation not in areas:
            raise DataError(f"{area.name}: unknown premanipulation area {area.premanipulation}",
                            w.at("areas", area.name))
    robot = _robot(_get(data, "robot", w, kind=dict), w)
    return World(w.name, _positive(data, "wall_height", w), _positive(data, "wall_thickness", w),
                 MappingProxyType(rooms), walls, MappingProxyType(doors), MappingProxyType(furniture),
                 MappingProxyType(areas), robot)


def _door(name: str, v, w: _Where, n_walls: int) -> Door:
    wall = _get(v, "wall", w, "doors", name, kind=int)
    if not 0 <= wall < n_walls:
        raise DataError(f"door {name}: wall {wall} does not exist", w.at("doors", name, "wall"))
    prop = str(_get(v, "property", w, "doors", name, kind=str)).upper()
    return Door(name, wall, _vec2(v, "center", w, "doors", name), _positive(v, "width", w, "doors", name),
                _positive(v, "clear_height", w, "doors", name), prop)


def _area(name: str, v, w: _Where, rooms, doors) -> Area:
    x, y, yaw = _vec3(v, "pose", w, "areas", name)
    room = str(_get(v, "room", w, "areas", name, kind=str)).upper()
    if room not in rooms:
        raise DataError(f"area {name}: unknown room {room}", w.at("areas", name, "room"))
    kind = str(v.get("kind", "other"))
    if kind not in AREA_KINDS:
        raise DataError(f"area {name}: kind must be one of {', '.join(AREA_KINDS)}", w.at("areas", name, "kind"))
    door = v.get("door")
    if door is not None and str(door).upper() not in doors:
        raise DataError(f"area {name}: unknown door {door}", w.at("areas", name, "door"))
    pre = v.get("premanipulation")
    return Area(name, Pose(x, y, yaw), room, kind, str(pre).upper() if pre else None,
                str(door).upper() if door else None)


def _robot(r, w: _Where) -> RobotSpec:
    tray = _get(r, "tray", w, "robot", kind=dict)
    trays = _get(tray, "areas", w, "robot", "tray", kind=dict)
    areas = {str(k).upper(): _vec2(trays, k, w, "robot", "tray", "areas") for k in sorted(trays)}
    t = _get(r, "torso", w, "robot", kind=dict)
    torso = Torso(_vec3(t, "column", w, "torso"), _vec3(t, "head", w, "torso"),
                  _get(t, "x", w, "torso", kind=float),
                  MappingProxyType({str(k).upper(): float(v) for k, v in
                                    sorted(_get(t, "postures", w, "torso", kind=dict).items())}),
                  _positive(t, "speed_down", w, "torso"), _positive(t, "speed_up", w, "torso"),
                  _positive(t, "accel", w, "torso"), _nonneg(t, "latency", w, "torso"))
    a = _get(r, "arms", w, "robot", kind=dict)
    postures = {}
    for k in sorted(_get(a, "postures", w, "arms", kind=dict)):
        postures[str(k).upper()] = _vec3(a["postures"], k, w, "arms", "postures")
    arms = Arms(_vec3(a, "shoulder", w, "arms"), _positive(a, "upper", w, "arms"), _positive(a, "fore", w, "arms"),
                _positive(a, "radius", w, "arms"), _vec3(a, "joint_speed", w, "arms"),
                _vec3(a, "joint_accel", w, "arms"), _nonneg(a, "latency", w, "arms"),
                _nonneg(a, "planning_time", w, "arms"), _positive(a, "planned_speed", w, "arms"),
                MappingProxyType(postures), _nonneg(a, "gripper_time", w, "arms"),
                _positive(a, "place_slowdown", w, "arms"))
    for needed in ("TUCKED", "TUCK_CLEAR", "SIDE", "CARRY", "TRAY_ABOVE", "TRAY_GRASP"):
        if needed not in postures:
            raise DataError(f"arm posture {needed} is missing", w.at("arms", "postures"))
    d = _get(r, "drive", w, "robot", kind=dict)
    modes = {}
    for mode in ("SLOW", "FAST", "BLIND"):
        m = _get(d, mode, w, "drive", kind=dict)
        modes[mode] = Speed(_positive(m, "speed", w, "drive", mode), _positive(m, "accel", w, "drive", mode))
    drive = Drive(MappingProxyType(modes), *(_nonneg_or_positive(d, k, w, "drive") for k in (
        "turn_speed", "turn_accel", "turn_min_path", "turn_blend", "door_speed", "door_zone", "planning_time",
        "blind_settle", "clearance", "grid")))
    n = _get(r, "noise", w, "robot", kind=dict)
    noise = Noise(*(_nonneg(n, k, w, "noise") for k in ("planning_time", "blind_settle", "speed", "joint_speed",
                                                          "latency", "arm_planning_time")))
    return RobotSpec((_positive(_get(r, "base", w, "robot", kind=dict), "radius", w, "base"),
                      _positive(r["base"], "height", w, "base")),
                     _vec3(tray, "size", w, "tray"), _vec3(tray, "center", w, "tray"),
                     MappingProxyType(areas), torso, arms, drive, noise)
