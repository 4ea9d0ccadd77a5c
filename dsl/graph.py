"""The operation graph: concrete operations, the steps they form, and their edges.

Produced by ``dsl.lower.lower``; consumed by the executor. Plain data only.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

from dsl.ast import Span


class OpKind(enum.Enum):
    GRAB = "grab"  #: transit to the object, then attach (thesis 2.1.2)
    PLACE = "place"  #: transfer to the target, then release
    MOVE = "move"  #: to a named configuration or a TCP pose
    HOME = "home"  #: back to the start configuration
    OPEN = "open"
    CLOSE = "close"
    RETREAT = "retreat"  #: leave the shared band (fig. 5.8)

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class Target:
    """Where a place puts its object: a slot, a pose, or a point on a support."""

    slot: str | None = None
    pose: tuple[float, float, float, float] | None = None  # x, y, z [m], yaw [rad]
    support: str | None = None  # with pose: the support it stands on

    def describe(self) -> str:
        if self.slot:
            return self.slot
        x, y, z, yaw = self.pose  # type: ignore[misc]
        on = f" on {self.support}" if self.support else ""
        return f"({x:.3f}, {y:.3f}, {z:.3f} m, {yaw * 57.29577951308232:.0f} deg){on}"


@dataclass(frozen=True)
class Op:
    index: int
    kind: OpKind
    arm: str
    span: Span
    object: str | None = None
    target: Target | None = None
    configuration: str | None = None
    pose: tuple[float, float, float, float] | None = None  # move to a TCP pose
    deadline_s: float | None = None

    def describe(self) -> str:
        if self.kind is OpKind.GRAB:
            return f"grab {self.arm} {self.object}"
        if self.kind is OpKind.PLACE:
            return f"place {self.arm} {self.object} at {self.target.describe()}"  # type: ignore[union-attr]
        if self.kind is OpKind.MOVE:
            dest = self.configuration or "({:.3f}, {:.3f}, {:.3f} m, {:.0f} deg)".format(*self.pose[:3], math.degrees(self.pose[3]))  # type: ignore[index]
            return f"move {self.arm} to {dest}"
        return f"{self.kind} {self.arm}"


@dataclass(frozen=True)
class Step:
    """One or two operations executed together: a two-arm step is classified later."""

    index: int
    ops: tuple[Op, ...]
    span: Span
    hint: str | None = None  # parallel | joint | sequential, as written
    deadline_s: float | None = None

    @property
    def two_arm(self) -> bool:
        return len(self.ops) == 2

    def op(self, arm: str) -> Op | None:
        for o in self.ops:
            if o.arm == arm:
                return o
        return None

    def describe(self) -> str:
        return " | ".join(o.describe() for o in self.ops)


@dataclass(frozen=True)
class Edge:
    src: int  # op index
    dst: int
    kind: str  # "arm" (same arm, in order) | "object" (the object passes on)


@dataclass(frozen=True)
class OpGraph:
    file: str
    scene: str  # scene file path (resolved)
    robot: str
    start: str | None  # named start configuration (None: the scene's)
    ops: tuple[Op, ...]
    steps: tuple[Step, ...]
    edges: tuple[Edge, ...] = field(default=())
