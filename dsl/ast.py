"""The task language's abstract syntax: frozen dataclasses, each with a source ``Span``.

No lark type appears here or leaves ``dsl``. Numbers keep their unit as written
(``Quantity``); the semantic check converts them and rejects wrong units.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Span:
    """Where a node stands in its file (1-based line and column; end exclusive)."""

    file: str
    line: int
    column: int
    end_line: int
    end_column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


NO_SPAN = Span("<none>", 0, 0, 0, 0)


@dataclass(frozen=True)
class Node:
    span: Span = field(default=NO_SPAN, compare=False, kw_only=True)


# -- values ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Quantity(Node):
    value: float
    unit: str | None  # as written: m, cm, mm, deg, rad, s, ms, or None
    text: str  # the number as written (the formatter keeps it)


@dataclass(frozen=True)
class PoseLiteral(Node):
    x: Quantity
    y: Quantity
    z: Quantity
    yaw: Quantity | None = None


@dataclass(frozen=True)
class XY(Node):
    x: Quantity
    y: Quantity


# -- expressions -----------------------------------------------------------------------
@dataclass(frozen=True)
class Name(Node):
    id: str


@dataclass(frozen=True)
class ListExpr(Node):
    items: tuple[Expr, ...]


@dataclass(frozen=True)
class Zip(Node):
    """Lists side by side: zip(a, b, ...) -> tuples, as long as the shortest."""

    items: tuple[Expr, ...]


@dataclass(frozen=True)
class ObjectsOn(Node):
    """Objects resting on a support at the start (of one type, if ``of_type``), nearest first
    to ``nearest``'s centre (never ``nearest`` itself)."""

    support: str
    nearest: str | None = None
    of_type: str | None = None


@dataclass(frozen=True)
class SlotsMatching(Node):
    """Slots whose names match a glob pattern, in natural name order."""

    pattern: str


@dataclass(frozen=True)
class Slice(Node):
    name: str
    start: int | None
    stop: int | None


Expr = Name | ListExpr | Zip | ObjectsOn | SlotsMatching | Slice


# -- operations ------------------------------------------------------------------------
@dataclass(frozen=True)
class Grab(Node):
    arm: str | None
    object: Expr
    within: Quantity | None = None


@dataclass(frozen=True)
class Place(Node):
    arm: str | None
    object: Expr
    target: Expr | PoseLiteral
    within: Quantity | None = None


@dataclass(frozen=True)
class PlaceOn(Node):
    arm: str | None
    object: Expr
    support: str
    at: XY
    within: Quantity | None = None


@dataclass(frozen=True)
class Move(Node):
    arm: str | None
    to: str | PoseLiteral  # a named configuration or a TCP pose (hand pointing down)
    within: Quantity | None = None


@dataclass(frozen=True)
class Home(Node):
    arm: str | None
    within: Quantity | None = None


@dataclass(frozen=True)
class Hand(Node):
    action: str  # open | close
    arm: str | None


@dataclass(frozen=True)
class Retreat(Node):
    arm: str | None
    within: Quantity | None = None


Op = Grab | Place | PlaceOn | Move | Home | Hand | Retreat


@dataclass(frozen=True)
class Handover(Node):
    """``handover OBJECT from ARM to ARM [at (x, y, z)]``: hand to hand, where ``at`` says
    (the object's centre) or where the executor finds both arms can meet."""

    object: Expr
    giver: str
    receiver: str
    at: PoseLiteral | None = None
    within: Quantity | None = None


@dataclass(frozen=True)
class GrabBoth(Node):
    """``grab_both OBJECT``: both hands take a two-handed object (a tray)."""

    object: Expr
    within: Quantity | None = None


@dataclass(frozen=True)
class PlaceBoth(Node):
    """``place_both OBJECT at SLOT|(x, y, z[, yaw])``: carry it there with both hands, put it down."""

    object: Expr
    target: Expr | PoseLiteral
    within: Quantity | None = None


TwoHand = Handover | GrabBoth | PlaceBoth


@dataclass(frozen=True)
class MoveBoth(Node):
    left: Op
    right: Op
    using: str | None = None  # parallel | joint | sequential
    within: Quantity | None = None
    labels: tuple[str, str] = ("left", "right")  # the arm labels as written, in order


@dataclass(frozen=True)
class Let(Node):
    name: str
    value: Expr


@dataclass(frozen=True)
class For(Node):
    names: tuple[str, ...]
    iterable: Expr
    body: tuple[Stmt, ...]


@dataclass(frozen=True)
class Include(Node):
    path: str


@dataclass(frozen=True)
class LateHeader(Node):
    """A header line (scene, robot, start) written after the first statement: an error."""

    kind: str
    value: str


Stmt = Op | TwoHand | MoveBoth | Let | For | Include | LateHeader


@dataclass(frozen=True)
class Header(Node):
    scene: str | None = None
    robot: str | None = None
    start: str | None = None
    scene_span: Span | None = field(default=None, compare=False)
    robot_span: Span | None = field(default=None, compare=False)
    start_span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Program(Node):
    header: Header
    body: tuple[Stmt, ...]
