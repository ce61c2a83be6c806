"""Parallel schedules as nested sequential / parallel lists (thesis eq. 5.2–5.3).

A node is an ``int`` (index of an action in its plan), a ``Seq`` (children run one after
another, durations add) or a ``Par`` (children run together, the longest counts).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Union


@dataclass(frozen=True, slots=True)
class Seq:
    children: tuple["Node", ...]


@dataclass(frozen=True, slots=True)
class Par:
    children: tuple["Node", ...]


Node = Union[int, Seq, Par]


def fold(node: Node, leaf: Callable[[int], float], seq=sum, par=max) -> float:
    """Evaluate a schedule bottom-up: ``leaf(i)`` per action, ``seq``/``par`` per list."""
    if isinstance(node, int):
        return leaf(node)
    values = [fold(c, leaf, seq, par) for c in node.children]
    if isinstance(node, Seq):
        return seq(values) if values else 0.0
    return par(values) if values else 0.0


def leaves(node: Node) -> list[int]:
    if isinstance(node, int):
        return [node]
    out: list[int] = []
    for c in node.children:
        out.extend(leaves(c))
    return out


def to_json(node: Node):
    """``{"seq": [...]}``, ``{"par": [...]}`` or an action index (the documented JSON shape)."""
    if isinstance(node, int):
        return node
    key = "seq" if isinstance(node, Seq) else "par"
    return {key: [to_json(c) for c in node.children]}


def from_json(data) -> Node:
    if isinstance(data, int):
        return data
    if "seq" in data:
        return Seq(tuple(from_json(c) for c in data["seq"]))
    return Par(tuple(from_json(c) for c in data["par"]))
