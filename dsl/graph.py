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
    # two hands on one object (issue 12): a step of two such operations, one per arm
    GIVE = "give"  #: hand-over: bring the object to the meeting pose, let go once the other holds it
    TAKE = "take"  #: hand-over: grasp the object the other hand brings
    GRAB_BOTH = "grab_both"  #: both hands take a two-handed object
    PLACE_BOTH = "place_both"  #: both hands carry it (a closed chain) and put it down

    def __str__(self) -> str:
        return self.value


COUPLED = frozenset({OpKind.GIVE, OpKind.TAKE, OpKind.GRAB_BOTH, OpKind.PLACE_BOTH})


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
    pose: tuple[float, float, float, float] | None = None  # move to a TCP pose; a hand-over's meeting point (object centre)
    deadline_s: float | None = None

    def describe(self) -> str:
        if self.kind is OpKind.GRAB:
            return f"grab {self.arm} {self.object}"
        if self.kind is OpKind.PLACE:
            return f"place {self.arm} {self.object} at {self.target.describe()}"  # type: ignore[union-attr]
        if self.kind is OpKind.MOVE:
            dest = self.configuration or "({:.3f}, {:.3f}, {:.3f} m, {:.0f} deg)".format(*self.pose[:3], math.degrees(self.pose[3]))  # type: ignore[index]
            return f"move {self.arm} to {dest}"
        if self.kind is OpKind.GIVE:
            at = " at ({:.3f}, {:.3f}, {:.3f} m)".format(*self.pose[:3]) if self.pose else ""
            return f"handover {self.object} from {self.arm}{at}"
        if self.kind is OpKind.TAKE:
            return f"{self.arm} takes {self.object}"
        if self.kind is OpKind.GRAB_BOTH:
            return f"grab_both {self.arm} {self.object}"
        if self.kind is OpKind.PLACE_BOTH:
            return f"place_both {self.arm} {self.object} at {self.target.describe()}"  # type: ignore[union-attr]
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

    @property
    def coupled(self) -> bool:
        """Both arms act on one object (a hand-over, a two-handed grab or carry)."""
        return any(o.kind in COUPLED for o in self.ops)

    def op(self, arm: str) -> Op | None:
        for o in self.ops:
            if o.arm == arm:
                return o
        return None

    def describe(self) -> str:
        kinds = {o.kind for o in self.ops}
        if kinds == {OpKind.GIVE, OpKind.TAKE}:
            give = next(o for o in self.ops if o.kind is OpKind.GIVE)
            take = next(o for o in self.ops if o.kind is OpKind.TAKE)
            at = " at ({:.3f}, {:.3f}, {:.3f} m)".format(*give.pose[:3]) if give.pose else ""
            return f"handover {give.object} from {give.arm} to {take.arm}{at}"
        if kinds == {OpKind.GRAB_BOTH}:
            return f"grab_both {self.ops[0].object}"
        if kinds == {OpKind.PLACE_BOTH}:
            return f"place_both {self.ops[0].object} at {self.ops[0].target.describe()}"  # type: ignore[union-attr]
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
    start_span: Span | None = field(default=None, compare=False)  # the `start` line (else the `scene` line)
