"""A PR2-like robot of our own, generated as URDF from the world description's robot section.

Kinematic chain (fixed to the world; the omnidirectional base is two prismatic joints and a yaw joint):

    world -x-> base_x -y-> base_y -yaw-> base_link (round base + tray)
      base_link -torso (prismatic z)-> torso_link (column + head)
      torso_link -{r,l}_shoulder_pan (z)-> -{r,l}_shoulder_lift (y)-> upper arm -{r,l}_elbow (y)-> forearm
      forearm -fixed-> {r,l}_gripper (where a grasped object is attached)

Joint names are the keys the physics layer addresses; ``JOINTS`` lists them in a fixed order.
"""

from __future__ import annotations

from .world import RobotSpec

BASE_JOINTS = ("base_x", "base_y", "base_yaw")
TORSO_JOINT = "torso"
ARM_JOINTS = {side: (f"{side}_shoulder_pan", f"{side}_shoulder_lift", f"{side}_elbow") for side in ("r", "l")}
JOINTS = BASE_JOINTS + (TORSO_JOINT,) + ARM_JOINTS["r"] + ARM_JOINTS["l"]
GRIPPER_LINKS = {"r": "r_gripper", "l": "l_gripper"}

_INERTIA = '<inertial><mass value="{m}"/><inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial>'


def _f(*xs: float) -> str:
    return " ".join(f"{x:.6g}" for x in xs)


def _box(size, xyz, rgba="0.6 0.6 0.65 1", collide=True) -> str:
    geom = f'<geometry><box size="{_f(*size)}"/></geometry>'
    origin = f'<origin xyz="{_f(*xyz)}" rpy="0 0 0"/>'
    out = f'<visual>{origin}{geom}<material name="m{abs(hash(rgba)) % 997}"><color rgba="{rgba}"/></material></visual>'
    if collide:
        out += f"<collision>{origin}{geom}</collision>"
    return out


def _cylinder(radius, length, xyz, rgba) -> str:
    geom = f'<geometry><cylinder radius="{radius:.6g}" length="{length:.6g}"/></geometry>'
    origin = f'<origin xyz="{_f(*xyz)}" rpy="0 0 0"/>'
    return (f'<visual>{origin}{geom}<material name="base"><color rgba="{rgba}"/></material></visual>'
            f"<collision>{origin}{geom}</collision>")


def _link(name: str, body: str = "", mass: float = 1.0) -> str:
    return f'<link name="{name}">{_INERTIA.format(m=mass, i=0.02)}{body}</link>'


def _joint(name, kind, parent, child, xyz=(0, 0, 0), axis=(0, 0, 1), lower=None, upper=None) -> str:
    limit = ""
    if kind in ("prismatic", "revolute"):
        limit = f'<limit lower="{lower}" upper="{upper}" effort="10000" velocity="10"/>'
    elif kind == "continuous":
        limit = '<limit effort="10000" velocity="10"/>'
    ax = f'<axis xyz="{_f(*axis)}"/>' if kind != "fixed" else ""
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{_f(*xyz)}" rpy="0 0 0"/>{ax}{limit}</joint>')


def robot_urdf(spec: RobotSpec, x_range=(-50, 50), y_range=(-50, 50)) -> str:
    """The URDF text of the robot described by ``spec``."""
    radius, bz = spec.base
    t = spec.torso
    a = spec.arms
    travel = max(t.postures.values())
    parts = ['<?xml version="1.0"?>', '<robot name="trixi1">', '<link name="world"/>']
    parts.append(_link("base_x_link", mass=1.0))
    parts.append(_joint("base_x", "prismatic", "world", "base_x_link", axis=(1, 0, 0),
                        lower=x_range[0], upper=x_range[1]))
    parts.append(_link("base_y_link", mass=1.0))
    parts.append(_joint("base_y", "prismatic", "base_x_link", "base_y_link", axis=(0, 1, 0),
                        lower=y_range[0], upper=y_range[1]))
    base_body = _cylinder(radius, bz, (0, 0, bz / 2), "0.25 0.25 0.3 1")
    base_body += _box(spec.tray_size, spec.tray_center, "0.85 0.75 0.5 1")
    parts.append(_link("base_link", base_body, mass=20.0))
    parts.append(_joint("base_yaw", "continuous", "base_y_link", "base_link"))
    cx, cy, cz = t.column
    hx, hy, hz = t.head
    torso_body = _box((cx, cy, cz), (0, 0, cz / 2), "0.8 0.8 0.82 1")
    torso_body += _box((hx, hy, hz), (0.02, 0, cz + hz / 2), "0.3 0.3 0.35 1")
    parts.append(_link("torso_link", torso_body, mass=10.0))
    parts.append(_joint(TORSO_JOINT, "prismatic", "base_link", "torso_link", xyz=(t.x, 0, bz), axis=(0, 0, 1),
                        lower=0.0, upper=travel))
    sx, sy, sz = a.shoulder
    r = a.radius
    for side, sign in (("r", -1.0), ("l", 1.0)):
        pan, lift, elbow = ARM_JOINTS[side]
        parts.append(_link(f"{side}_shoulder_link", _box((0.12, 0.12, 0.12), (0, 0, 0), "0.5 0.5 0.55 1",
                                                         collide=False), mass=1.0))
        parts.append(_joint(pan, "revolute", "torso_link", f"{side}_shoulder_link",
                            xyz=(sx, sign * sy, sz), axis=(0, 0, 1), lower=-3.0, upper=3.0))
        parts.append(_link(f"{side}_upper_arm", _box((a.upper, 2 * r, 2 * r), (a.upper / 2, 0, 0),
                                                     "0.9 0.9 0.9 1"), mass=1.0))
        parts.append(_joint(lift, "revolute", f"{side}_shoulder_link", f"{side}_upper_arm", axis=(0, 1, 0),
                            lower=-3.0, upper=3.0))
        parts.append(_link(f"{side}_forearm", _box((a.fore, 1.6 * r, 1.6 * r), (a.fore / 2, 0, 0),
                                                   "0.9 0.9 0.9 1"), mass=1.0))
        parts.append(_joint(elbow, "revolute", f"{side}_upper_arm", f"{side}_forearm", xyz=(a.upper, 0, 0),
                            axis=(0, 1, 0), lower=-3.0, upper=3.0))
        parts.append(_link(GRIPPER_LINKS[side], _box((0.08, 0.09, 0.04), (0.04, 0, 0), "0.2 0.2 0.2 1"), mass=0.3))
        parts.append(_joint(f"{side}_gripper_fixed", "fixed", f"{side}_forearm", GRIPPER_LINKS[side],
                            xyz=(a.fore, 0, 0)))
    parts.append("</robot>")
    return "\n".join(parts)
