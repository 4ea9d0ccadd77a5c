"""Semantic checks and lowering: AST + scene names -> operation graph, every error collected.

Loops, bindings and includes are expanded into concrete operations, and the hands
are followed symbolically so that grabbing with a full hand, placing what is not
held, filling a slot twice and the like are caught before anything is planned.
Knows nothing of planners; the scene arrives as plain names and positions.
"""

from __future__ import annotations

import dataclasses
import difflib
import fnmatch
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dsl import ast, hands
from dsl.confine import outside
from dsl.errors import Diagnostic, DSLError
from dsl.graph import Edge, Op, OpGraph, OpKind, Step, Target
from dsl.keywords import closest
from dsl.parser import parse_file
from robots.textio import read_text

ARMS = ("left", "right")
LENGTH = {"m": 1.0, "cm": 0.01, "mm": 0.001}
ANGLE = {"deg": math.pi / 180.0, "rad": 1.0}
TIME = {"s": 1.0, "ms": 0.001}
MAX_DEADLINE_S = 3600.0
WORKSPACE_M = 3.0  # |x|, |y| beyond this is absurd for a table-top robot
MAX_OPERATIONS = 100_000  # issue 10.16: a loop expanding past this is an error, not a hang
MAX_INCLUDE_DEPTH = 32


@dataclass(frozen=True)
class SceneInfo:
    """What the checks need to know of the scene and the robot, as plain data."""

    objects: dict[str, tuple[float, float, float]]  # name -> start position (bottom centre)
    supports: dict[str, tuple[float, float, float]]  # name -> top-face centre
    object_support: dict[str, str]  # object -> support it starts on
    slots: dict[str, tuple[float, float, float]]
    configurations: tuple[str, ...]
    default_start: str = ""
    object_types: dict[str, str] = field(default_factory=dict)  # object -> its type's name
    object_hands: dict[str, int] = field(default_factory=dict)  # object -> hands it takes (2: a tray; default 1)


@dataclass
class _Ctx:
    info: SceneInfo
    diagnostics: list[Diagnostic] = field(default_factory=list)
    ops: list[Op] = field(default_factory=list)
    steps: list[Step] = field(default_factory=list)
    held: dict[str, tuple[str, int] | None] = field(default_factory=lambda: {"left": None, "right": None})
    placed: dict[str, tuple[str, int]] = field(default_factory=dict)  # object -> (where, line)
    filled: dict[str, int] = field(default_factory=dict)  # slot -> line
    slot_of: dict[str, str] = field(default_factory=dict)  # object -> the slot it was placed in (freed when grabbed again)
    include_stack: list[str] = field(default_factory=list)
    sources: dict[str, list[str]] = field(default_factory=dict)
    root: Path | None = None  # includes must stay inside it (a server's --root)
    expanded: int = 0  # operations expanded so far, failed ones included (MAX_OPERATIONS)
    loop_span: ast.Span | None = None  # the outermost loop being expanded
    _seen: set = field(default_factory=set)
    cause: dict[str, int] = field(default_factory=dict)  # object -> the error it was involved in (issue 10.11)

    def error(self, span: ast.Span, message: str, hint: str = "", severity: str = "error") -> None:
        key = (span, message, severity)
        if key in self._seen:  # one diagnostic per place: a loop repeats its body, not its errors
            return
        self._seen.add(key)
        self.diagnostics.append(Diagnostic(span, message, hint, severity, self.source_line(span)))

    def fail(self, obj: str | None, span: ast.Span, message: str, hint: str = "", *also: str) -> None:
        """An error about ``obj`` (and ``also``); a later error about them is a note of this one."""
        n = len(self.diagnostics)
        self.error(span, message, hint)
        if len(self.diagnostics) > n:
            for o in (obj, *also):
                if o is not None:
                    self.cause.setdefault(o, n)

    def consequence(self, obj: str, span: ast.Span, message: str) -> bool:
        """Report ``message`` as a note of the error ``obj`` was involved in, if there was one."""
        k = self.cause.get(obj)
        if k is None:
            return False
        d = self.diagnostics[k]
        note = f"line {span.line}: {message} (follows from this error)"
        if note not in d.notes and len(d.notes) < 5:
            self.diagnostics[k] = dataclasses.replace(d, notes=(*d.notes, note))
        return True

    def warn(self, span: ast.Span, message: str, hint: str = "") -> None:
        self.error(span, message, hint, "warning")

    def source_line(self, span: ast.Span) -> str:
        if span.file not in self.sources:
            try:
                self.sources[span.file] = read_text(span.file).splitlines()
            except (OSError, ValueError):
                self.sources[span.file] = []
        lines = self.sources[span.file]
        return lines[span.line - 1] if 0 < span.line <= len(lines) else ""


def _did_you_mean(name: str, choices) -> str:
    choices = list(choices)
    close = difflib.get_close_matches(name, choices, n=1, cutoff=0.6)
    if close:
        return f"did you mean `{close[0]}`?"
    if len(choices) <= 12:
        return "valid: " + ", ".join(sorted(choices))
    return f"{len(choices)} are defined, e.g. " + ", ".join(sorted(choices)[:6])


_ARTICLE = {"object": "an object", "slot": "a slot", "support": "a support", "configuration": "a configuration", "arm": "an arm"}


def _unknown(ctx: _Ctx, span: ast.Span, what: str, name: str, choices) -> None:
    """'unknown X', or -- when the name is something else -- what it is (issue 10.12)."""
    info = ctx.info
    kinds = {"object": info.objects, "slot": info.slots, "support": info.supports, "configuration": info.configurations}
    for kind, names in kinds.items():
        if kind != what and name in names:
            ctx.error(span, f"{name} is {_ARTICLE[kind]}, not {_ARTICLE.get(what, 'a ' + what)}", _did_you_mean_kind(what, choices))
            return
    close_kw = closest(name)
    hint = f"did you mean `{close_kw}`?" if close_kw and not difflib.get_close_matches(name, list(choices), n=1, cutoff=0.6) else ""
    ctx.error(span, f"unknown {what} '{name}'", hint or _did_you_mean(name, choices))


def _did_you_mean_kind(what: str, choices) -> str:
    choices = sorted(choices)
    if not choices:
        return f"the scene has no {what}"
    return f"the {what}s are: " + ", ".join(choices[:8]) + (f", ... ({len(choices)} in all)" if len(choices) > 8 else "")


def _natural(s: str):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", s)]


# -- numbers ------------------------------------------------------------------------------
def _convert(ctx: _Ctx, q: ast.Quantity, kind: str) -> float | None:
    table = {"length": LENGTH, "angle": ANGLE, "time": TIME}[kind]
    default = {"length": "m", "angle": "deg", "time": "s"}[kind]
    if not math.isfinite(q.value):
        ctx.error(q.span, f"number {q.text} is not finite")
        return None
    unit = q.unit or default
    if unit not in table:
        ctx.error(q.span, f"wrong unit '{unit}' for a {kind}", f"use {', '.join(table)}")
        return None
    return q.value * table[unit]


def _deadline(ctx: _Ctx, q: ast.Quantity | None) -> float | None:
    if q is None:
        return None
    v = _convert(ctx, q, "time")
    if v is None:
        return None
    if v <= 0:
        ctx.error(q.span, f"deadline must be positive, got {q.text} {q.unit or 's'}")
        return None
    if v > MAX_DEADLINE_S:
        ctx.error(q.span, f"deadline of {v:g} s is absurd (at most {MAX_DEADLINE_S:g} s)")
        return None
    return v


def _pose(ctx: _Ctx, p: ast.PoseLiteral) -> tuple[float, float, float, float] | None:
    vals = [_convert(ctx, c, "length") for c in (p.x, p.y, p.z)]
    yaw = _convert(ctx, p.yaw, "angle") if p.yaw is not None else 0.0
    if any(v is None for v in vals) or yaw is None:
        return None
    x, y, z = vals  # type: ignore[misc]
    for v, q, axis in ((x, p.x, "x"), (y, p.y, "y")):
        if abs(v) > WORKSPACE_M:  # type: ignore[operator]
            ctx.error(q.span, f"{axis} = {v:g} m is absurd: the robot reaches about 1 m", f"did you mean {q.text} cm or mm?")
            return None
    if not -1.0 <= z <= WORKSPACE_M:  # type: ignore[operator]
        ctx.error(p.z.span, f"z = {z:g} m is absurd", "heights are metres above the robot's base")
        return None
    return (x, y, z, yaw)  # type: ignore[return-value]


# -- expressions ---------------------------------------------------------------------------
Value = str | tuple | list


FAILED: Any = type("Failed", (), {"__repr__": lambda self: "<failed binding>"})()  # a let whose value had an error


def _eval(ctx: _Ctx, e: ast.Expr, env: dict[str, Value]) -> Value | None:
    info = ctx.info
    if isinstance(e, ast.Name):
        v = env.get(e.id, e.id)
        return None if v is FAILED else v  # its binding failed (reported there): skip what uses it
    if isinstance(e, ast.ListExpr):
        out = [_eval(ctx, x, env) for x in e.items]
        return None if any(v is None for v in out) else out
    if isinstance(e, ast.Zip):
        lists = [_eval(ctx, x, env) for x in e.items]
        if any(v is None for v in lists):
            return None
        if not all(isinstance(v, list) for v in lists):
            ctx.error(e.span, "zip needs lists", 'e.g. zip(objects on side_table_left, slots "D*")')
            return None
        lengths = [len(v) for v in lists]  # type: ignore[arg-type]
        if len(set(lengths)) > 1:
            ctx.warn(
                e.span,
                f"zip of lists of different lengths ({', '.join(map(str, lengths))}): only the first {min(lengths)} of each are used",
            )
        return [tuple(p) for p in zip(*lists, strict=False)]  # type: ignore[arg-type]
    if isinstance(e, ast.ObjectsOn):
        if e.support not in info.supports:
            _unknown(ctx, e.span, "support", e.support, info.supports)
            return None
        objs = [o for o, s in info.object_support.items() if s == e.support]
        if e.of_type is not None:
            types = sorted(set(info.object_types.values()))
            if e.of_type not in types:
                ctx.error(e.span, f"unknown object type '{e.of_type}'; this scene has: {', '.join(types) or 'none'}",
                          _did_you_mean(e.of_type, types))  # fmt: skip
                return None
            objs = [o for o in objs if info.object_types.get(o) == e.of_type]
        if e.nearest is not None:
            ref = info.supports.get(e.nearest) or info.slots.get(e.nearest) or info.objects.get(e.nearest)
            if ref is None:
                ctx.error(
                    e.span,
                    f"unknown support, slot or object '{e.nearest}'",
                    _did_you_mean(e.nearest, [*info.supports, *info.slots, *info.objects]),
                )
                return None
            # thesis 5.2.1 fn. 5: the next cube is the one nearest the table's centre
            objs = [o for o in objs if o != e.nearest]  # nearest to a cube: the others
            objs.sort(key=lambda o: (math.hypot(info.objects[o][0] - ref[0], info.objects[o][1] - ref[1]), _natural(o)))
        else:
            objs.sort(key=_natural)
        if not objs:
            ctx.warn(e.span, f"no object {f'of type {e.of_type} ' if e.of_type else ''}stands on '{e.support}'")
        return objs
    if isinstance(e, ast.SlotsMatching):
        names = sorted((s for s in info.slots if fnmatch.fnmatchcase(s, e.pattern)), key=_natural)
        if not names:
            ctx.error(e.span, f'no slot matches "{e.pattern}"', _did_you_mean(e.pattern.replace("*", ""), info.slots))
            return None
        return names
    if isinstance(e, ast.Slice):
        v = env.get(e.name)
        if v is FAILED:
            return None
        if not isinstance(v, list):
            ctx.error(e.span, f"'{e.name}' is not a list", "bind one with: let NAME = [a, b, ...]" if e.name not in env else "")
            return None
        n = len(v)
        past = [b for b in (e.start, e.stop) if b is not None and b > n]
        if past:  # like zip of unequal lists: say that fewer items are used than written
            ctx.warn(
                e.span,
                f"{e.name}[{'' if e.start is None else e.start}:{'' if e.stop is None else e.stop}] goes past the end of '{e.name}' "
                f"({n} items): {len(v[e.start : e.stop])} are used",
            )
        return v[e.start : e.stop]
    raise AssertionError(f"unhandled expression {e!r}")  # pragma: no cover


def _as_name(ctx: _Ctx, e: ast.Expr, env, what: str, choices) -> str | None:
    v = _eval(ctx, e, env)
    if v is None:
        return None
    if not isinstance(v, str):
        ctx.error(e.span, f"expected one {what}, got a list", "loop over it with: for x in LIST:")
        return None
    if v not in choices:
        n = len(ctx.diagnostics)
        _unknown(ctx, e.span, what, v, choices)
        if what == "object" and len(ctx.diagnostics) > n:
            ctx.cause.setdefault(v, n)  # its place later is a consequence
        return None
    return v


# -- statements -----------------------------------------------------------------------------
def _arm(ctx: _Ctx, op: ast.Op, label: str | None) -> str | None:
    arm = op.arm or label
    if label is not None and op.arm is not None and op.arm != label:
        ctx.error(op.span, f"'{label}:' line names the {op.arm} arm", f"write just the operation after '{label}:'")
        return None
    if arm is None:
        word = getattr(getattr(op, "object", None), "id", None)
        typo = closest(word, ARMS) if word else None
        hint = f"did you mean `{typo}`? e.g. grab {typo} OBJECT" if typo else "left or right, e.g. grab left cube_1"
        ctx.error(op.span, f"'{type(op).__name__.lower()}' needs an arm", hint)
        return None
    return arm


def _lower_op(ctx: _Ctx, op: ast.Op, env, label: str | None, step_deadline: float | None) -> list[Op]:
    info = ctx.info
    deadline = _deadline(ctx, getattr(op, "within", None))
    deadline = deadline if deadline is not None else step_deadline
    line = op.span.line
    if isinstance(op, ast.Home) and op.arm is None and label is None:
        return [Op(len(ctx.ops) + k, OpKind.HOME, a, op.span, deadline_s=deadline) for k, a in enumerate(ARMS)]
    arm = _arm(ctx, op, label)
    if arm is None:
        return []
    idx = len(ctx.ops)
    if isinstance(op, ast.Grab):
        obj = _as_name(ctx, op.object, env, "object", info.objects)
        if obj is None:
            return []
        n_hands = info.object_hands.get(obj, 1)
        refusal = hands.grab(ctx.held, arm, obj, n_hands, info.object_types.get(obj, "object"))
        if refusal is not None:
            _refuse(ctx, obj, op.span, refusal)
            if n_hands == 1 and ctx.held[arm] is not None:  # a full hand: go on as if it had grabbed (what follows is judged on its own)
                ctx.held[arm] = (obj, line)
            return []
        # an object placed earlier may be grabbed again (issue 12.1): it is taken from where it
        # was put, and the slot it filled is free again
        _take_from_slot(ctx, obj)
        ctx.held[arm] = (obj, line)
        return [Op(idx, OpKind.GRAB, arm, op.span, object=obj, deadline_s=deadline)]
    if isinstance(op, (ast.Place, ast.PlaceOn)):
        v = _eval(ctx, op.object, env)
        if v is None:
            return []
        if not isinstance(v, str) or v not in info.objects:
            if not (isinstance(v, str) and ctx.consequence(v, op.object.span, f"unknown object '{v}'")):
                _unknown(ctx, op.object.span, "object", str(v), info.objects)
            return []
        obj = v
        refusal = hands.place(ctx.held, arm, obj)
        if refusal is not None:
            _refuse(ctx, obj, op.span, refusal)
            return []
        n0 = len(ctx.diagnostics)
        target: Target | None = None
        if isinstance(op, ast.PlaceOn):
            if op.support not in info.supports:
                _unknown(ctx, op.span, "support", op.support, info.supports)
                return _place_failed(ctx, arm, obj, n0)
            x, y = _convert(ctx, op.at.x, "length"), _convert(ctx, op.at.y, "length")
            if x is None or y is None:
                return _place_failed(ctx, arm, obj, n0)
            if abs(x) > WORKSPACE_M or abs(y) > WORKSPACE_M:
                ctx.error(op.at.span, f"({x:g}, {y:g}) m is absurd: the robot reaches about 1 m")
                return _place_failed(ctx, arm, obj, n0)
            target = Target(pose=(x, y, info.supports[op.support][2], 0.0), support=op.support)
        elif isinstance(op.target, ast.PoseLiteral):
            pose = _pose(ctx, op.target)
            if pose is None:
                return _place_failed(ctx, arm, obj, n0)
            target = Target(pose=pose)
        else:
            target = _target(ctx, op.target, env, obj, line)
            if target is None:
                return _place_failed(ctx, arm, obj, n0)
        ctx.held[arm] = None
        ctx.placed[obj] = (target.describe(), line)
        return [Op(idx, OpKind.PLACE, arm, op.span, object=obj, target=target, deadline_s=deadline)]
    if isinstance(op, ast.Move):
        if isinstance(op.to, str):
            if op.to not in info.configurations:
                _unknown(ctx, op.span, "configuration", op.to, info.configurations)
                return []
            return [Op(idx, OpKind.MOVE, arm, op.span, configuration=op.to, deadline_s=deadline)]
        pose = _pose(ctx, op.to)
        return [Op(idx, OpKind.MOVE, arm, op.span, pose=pose, deadline_s=deadline)] if pose else []
    if isinstance(op, ast.Home):
        return [Op(idx, OpKind.HOME, arm, op.span, deadline_s=deadline)]
    if isinstance(op, ast.Hand):
        held = ctx.held[arm]
        if op.action == "open" and held is not None:
            # 20.4: opening a hand that holds an object lets go of it where it stands; validation
            # then checks that it rests on a support ("would drop" otherwise)
            refusal = hands.let_go(ctx.held, arm)
            if refusal is not None:
                _refuse(ctx, held[0], op.span, refusal)
                return []
            ctx.held[arm] = None
            ctx.placed[held[0]] = ("where the hand let go of it", line)
            return [Op(idx, OpKind.OPEN, arm, op.span, object=held[0])]
        return [Op(idx, OpKind.OPEN if op.action == "open" else OpKind.CLOSE, arm, op.span)]
    if isinstance(op, ast.Retreat):
        return [Op(idx, OpKind.RETREAT, arm, op.span, deadline_s=deadline)]
    raise AssertionError(f"unhandled operation {op!r}")  # pragma: no cover


def _target(ctx: _Ctx, e: ast.Expr | ast.PoseLiteral, env, obj: str, line: int) -> Target | None:
    """A place's target: a pose, or a slot that is free (it is filled from here on)."""
    if isinstance(e, ast.PoseLiteral):
        pose = _pose(ctx, e)
        return Target(pose=pose) if pose is not None else None
    slot = _as_name(ctx, e, env, "slot", ctx.info.slots)
    if slot is None:
        return None
    if slot in ctx.filled:
        ctx.error(e.span, f"slot {slot} is filled twice (first on line {ctx.filled[slot]})", "choose another slot")
        return None
    ctx.filled[slot] = line
    ctx.slot_of[obj] = slot
    return Target(slot=slot)


def _take_from_slot(ctx: _Ctx, obj: str) -> None:
    """Grabbing an object frees the slot it was placed in."""
    slot = ctx.slot_of.pop(obj, None)
    if slot is not None:
        ctx.filled.pop(slot, None)


def _refuse(ctx: _Ctx, obj: str, span: ast.Span, refusal: hands.Refusal) -> None:
    """A rule of holding refused an operation on ``obj``: an error -- or, where a hand does not
    hold what it should because of an earlier error about obj, a note of that error."""
    if not (refusal.follows and ctx.consequence(obj, span, refusal.message)):
        ctx.fail(obj, span, refusal.message, refusal.hint, *refusal.also)


def _lower_two_hand(ctx: _Ctx, stmt: ast.TwoHand, env) -> None:
    """A hand-over, or a two-handed grab or carry: one step of two coupled operations (issue 12)."""
    info = ctx.info
    deadline = _deadline(ctx, stmt.within)
    span, line = stmt.span, stmt.span.line
    obj = _as_name(ctx, stmt.object, env, "object", info.objects)
    if obj is None:
        return
    n_hands = info.object_hands.get(obj, 1)
    kind = info.object_types.get(obj, "object")
    if isinstance(stmt, ast.Handover):
        a, b = stmt.giver, stmt.receiver
        if a == b:
            ctx.error(span, f"handover of {obj} from the {a} hand to itself", f"handover {obj} from {a} to {hands.other(a)}")
            return
        refusal = hands.handover(ctx.held, a, b, obj, n_hands, kind)
        if refusal is not None:
            _refuse(ctx, obj, span, refusal)
            return
        pose = None
        if stmt.at is not None:
            pose = _pose(ctx, stmt.at)
            if pose is None:
                return
        ctx.held[a], ctx.held[b] = None, (obj, line)
        ops = [Op(0, OpKind.GIVE, a, span, object=obj, pose=pose, deadline_s=deadline),
               Op(0, OpKind.TAKE, b, span, object=obj, pose=pose, deadline_s=deadline)]  # fmt: skip
    elif isinstance(stmt, ast.GrabBoth):
        refusal = hands.grab_both(ctx.held, obj, n_hands, kind)
        if refusal is not None:
            _refuse(ctx, obj, span, refusal)
            return
        _take_from_slot(ctx, obj)
        ctx.held["left"] = ctx.held["right"] = (obj, line)
        ops = [Op(0, OpKind.GRAB_BOTH, arm, span, object=obj, deadline_s=deadline) for arm in ARMS]
    else:
        refusal = hands.place_both(ctx.held, obj, n_hands, kind)
        if refusal is not None:
            _refuse(ctx, obj, span, refusal)
            return
        target = _target(ctx, stmt.target, env, obj, line)
        ctx.held["left"] = ctx.held["right"] = None
        if target is None:
            ctx.cause.setdefault(obj, len(ctx.diagnostics) - 1)
            return
        ctx.placed[obj] = (target.describe(), line)
        ops = [Op(0, OpKind.PLACE_BOTH, arm, span, object=obj, target=target, deadline_s=deadline) for arm in ARMS]
    ops.sort(key=lambda o: ARMS.index(o.arm))
    _add_step(ctx, ops, span, None, deadline)


def _place_failed(ctx: _Ctx, arm: str, obj: str, n0: int) -> list[Op]:
    """A place whose target is wrong: go on as if it had put the object down (issue 10.11)."""
    ctx.held[arm] = None
    if len(ctx.diagnostics) > n0:
        ctx.cause.setdefault(obj, n0)
    return []


def _add_step(ctx: _Ctx, ops: list[Op], span: ast.Span, hint: str | None = None, deadline: float | None = None) -> None:
    if not ops:
        return
    renumbered = []
    for o in ops:
        renumbered.append(Op(len(ctx.ops), o.kind, o.arm, o.span, o.object, o.target, o.configuration, o.pose, o.deadline_s))
        ctx.ops.append(renumbered[-1])
    ctx.steps.append(Step(len(ctx.steps), tuple(renumbered), span, hint, deadline))


class _TooLarge(Exception):
    """The script expands past a limit; lowering stops with one error."""

    def __init__(self, span: ast.Span, message: str, hint: str) -> None:
        super().__init__(message)
        self.span, self.message, self.hint = span, message, hint


def _count(ctx: _Ctx, stmt: ast.Stmt) -> None:
    ctx.expanded += 1
    if ctx.expanded > MAX_OPERATIONS:
        raise _TooLarge(
            ctx.loop_span or stmt.span,
            f"the script expands to more than {MAX_OPERATIONS:,} operations",
            "split the task into several scripts, or loop over shorter lists",
        )


def _lower_block(ctx: _Ctx, body: tuple[ast.Stmt, ...], env: dict[str, Value], base: Path) -> None:
    for stmt in body:
        if isinstance(stmt, ast.MoveBoth | ast.Op | ast.TwoHand):
            _count(ctx, stmt)
        if isinstance(stmt, ast.Let):
            v = _eval(ctx, stmt.value, env)
            if stmt.name in ARMS:
                ctx.error(stmt.span, f"'{stmt.name}' names an arm and cannot be bound")
            else:  # a value that failed is reported once, at its let; what uses it is skipped
                env[stmt.name] = FAILED if v is None else v
        elif isinstance(stmt, ast.For):
            it = _eval(ctx, stmt.iterable, env)
            if it is None:
                continue
            if not isinstance(it, list):
                ctx.error(
                    stmt.iterable.span,
                    f"cannot loop over the single name '{it}'",
                    'loop over a list: [a, b], objects on SUPPORT, slots "D*", zip(...)',
                )
                continue
            outermost = ctx.loop_span is None
            if outermost:
                ctx.loop_span = stmt.span
            for item in it:
                local = dict(env)
                if len(stmt.names) == 1:
                    local[stmt.names[0]] = item
                else:
                    if not isinstance(item, tuple) or len(item) != len(stmt.names):
                        ctx.error(stmt.span, f"cannot unpack {item!r} into {len(stmt.names)} names", "use zip(a, b) to pair two lists")
                        break
                    local.update(zip(stmt.names, item, strict=True))
                _lower_block(ctx, stmt.body, local, base)
            if outermost:
                ctx.loop_span = None
        elif isinstance(stmt, ast.MoveBoth):
            _lower_move_both(ctx, stmt, env)
        elif isinstance(stmt, ast.Handover | ast.GrabBoth | ast.PlaceBoth):
            _lower_two_hand(ctx, stmt, env)
        elif isinstance(stmt, ast.LateHeader):
            ctx.error(
                stmt.span,
                f"'{stmt.kind}' must come before the first operation",
                "the header (scene, robot, start) opens the script; move this line to the top",
            )
        elif isinstance(stmt, ast.Include):
            _include(ctx, stmt, env, base)
        else:
            ops = _lower_op(ctx, stmt, env, None, None)
            _add_step(ctx, ops, stmt.span, None, ops[0].deadline_s if ops else None)


def _lower_move_both(ctx: _Ctx, stmt: ast.MoveBoth, env) -> None:
    if len(stmt.labels) == 1:
        other = "right" if stmt.labels[0] == "left" else "left"
        ctx.error(
            stmt.span,
            f"move_both has a '{stmt.labels[0]}:' line but no '{other}:' line",
            f"add '    {other}: OPERATION' under it, or write the {stmt.labels[0]} arm's operation alone, without move_both",
        )
        return
    if sorted(stmt.labels) != ["left", "right"]:
        ctx.error(stmt.span, f"move_both needs one 'left:' and one 'right:' line, got {' and '.join(repr(x + ':') for x in stmt.labels)}")
        return
    deadline = _deadline(ctx, stmt.within)
    same = _same_object_or_slot(ctx, stmt, env)
    if same:
        ctx.error(stmt.span, same[0], same[1])
        return
    # both hands' operations see the world as it was before the step
    before_held, before_placed, before_filled, before_slot_of = dict(ctx.held), dict(ctx.placed), dict(ctx.filled), dict(ctx.slot_of)
    left = _lower_op(ctx, stmt.left, env, "left", deadline)
    right = _lower_op(ctx, stmt.right, env, "right", deadline)
    if left and right:
        a, b = left[0], right[0]
        if a.object and a.object == b.object and a.kind is b.kind:
            ctx.error(stmt.span, f"both hands take {a.object} in one move_both", "give each hand its own object")
            ctx.held, ctx.placed, ctx.filled, ctx.slot_of = before_held, before_placed, before_filled, before_slot_of
            return
        if a.object and a.object == b.object:  # one hand puts it down while the other takes it
            ctx.error(stmt.span, f"{a.object} is put down and taken in one move_both", "place it in one step, grab it in the next")
            ctx.held, ctx.placed, ctx.filled, ctx.slot_of = before_held, before_placed, before_filled, before_slot_of
            return
        if a.target and b.target and a.target.slot and a.target.slot == b.target.slot:
            ctx.error(stmt.span, f"both hands place into slot {a.target.slot} in one move_both", "give each hand its own slot")
            return
    _add_step(ctx, left + right, stmt.span, stmt.using, deadline)


def _same_object_or_slot(ctx: _Ctx, stmt: ast.MoveBoth, env) -> tuple[str, str] | None:
    """Both hands naming one object, or one slot, in a move_both (message, hint)."""
    a, b = stmt.left, stmt.right
    obj = lambda op: env.get(op.object.id, op.object.id) if isinstance(getattr(op, "object", None), ast.Name) else None  # noqa: E731
    if obj(a) is not None and obj(a) == obj(b) and type(a) is type(b):
        return f"both hands take {obj(a)} in one move_both", "give each hand its own object"
    slot = lambda op: env.get(op.target.id, op.target.id) if isinstance(op, ast.Place) and isinstance(op.target, ast.Name) else None  # noqa: E731
    if slot(a) is not None and slot(a) == slot(b):
        return f"both hands place into slot {slot(a)} in one move_both", "give each hand its own slot"
    return None


def _include(ctx: _Ctx, stmt: ast.Include, env, base: Path) -> None:
    path = (base / stmt.path).resolve()
    key = str(path)
    if problem := outside(base / stmt.path, ctx.root, "include", stmt.path):
        ctx.error(stmt.span, problem, f"scripts may include only files under {ctx.root}")
        return
    if len(ctx.include_stack) > MAX_INCLUDE_DEPTH:
        ctx.error(stmt.span, f"includes nested deeper than {MAX_INCLUDE_DEPTH}", "include fewer levels deep")
        return
    if key in ctx.include_stack:
        chain = " -> ".join(Path(p).name for p in [*ctx.include_stack[ctx.include_stack.index(key) :], key])
        ctx.error(stmt.span, f"include cycle: {chain}")
        return
    try:
        program = parse_file(path)
    except DSLError as exc:
        if not path.exists():
            ctx.error(stmt.span, f"included file not found: {stmt.path}", f"paths are relative to {base}")
        else:
            ctx.diagnostics.extend(exc.diagnostics)
        return
    if program.header.scene or program.header.robot or program.header.start:
        ctx.warn(stmt.span, f"the header of included {stmt.path} is ignored (the including script's applies)")
    ctx.include_stack.append(key)
    _lower_block(ctx, program.body, env, path.parent)
    ctx.include_stack.pop()


def lower(
    program: ast.Program,
    info: SceneInfo,
    scene_path: str = "",
    robot: str = "justin",
    root: Path | None = None,
    held: dict[str, str] | None = None,
) -> tuple[OpGraph, list[Diagnostic]]:
    """The operation graph of a program, and every diagnostic (errors and warnings).

    ``root``: included files must lie inside this folder (symbolic links resolved), as a
    server's scripts must.
    """
    ctx = _Ctx(info)
    ctx.root = root.resolve() if root is not None else None
    for arm, obj in (held or {}).items():  # a served robot's hands may hold objects already (line 0: before the script)
        ctx.held[arm] = (obj, 0)
    file = program.span.file
    ctx.include_stack.append(str(Path(file).resolve()))
    h = program.header
    if h.start is not None and h.start not in info.configurations:
        ctx.error(h.start_span or h.span, f"unknown start configuration '{h.start}'", _did_you_mean(h.start, info.configurations))
    try:
        _lower_block(ctx, program.body, {}, Path(file).resolve().parent)
    except _TooLarge as exc:
        ctx.error(exc.span, exc.message, exc.hint)
        return OpGraph(file, scene_path, h.robot or robot, h.start, (), (), ()), ctx.diagnostics
    end = ast.Span(file, program.span.end_line, 1, program.span.end_line, 2)
    warned = set()
    for arm, held in ctx.held.items():
        if held is not None and held[0] in warned:
            continue  # both hands hold it: one warning
        if held is not None and ctx.held["left" if arm == "right" else "right"] == held:
            warned.add(held[0])
            ctx.warn(end, f"the script ends with {held[0]} held by both hands ({hands.grabbed(held[1])})", f"place_both {held[0]} at SLOT")
            continue
        if held is not None and held[0] not in ctx.cause:
            ctx.warn(
                end, f"the script ends with {held[0]} still in the {arm} hand ({hands.grabbed(held[1])})", f"place {arm} {held[0]} at SLOT"
            )
    edges = []
    last: dict[str, int] = {}
    grabbed_from: dict[str, int] = {}
    for op in ctx.ops:
        if op.arm in last:
            edges.append(Edge(last[op.arm], op.index, "arm"))
        last[op.arm] = op.index
        if op.kind in (OpKind.GRAB, OpKind.TAKE, OpKind.GRAB_BOTH) and op.object in grabbed_from:
            edges.append(Edge(grabbed_from[op.object], op.index, "object"))
        if op.kind in (OpKind.PLACE, OpKind.GIVE, OpKind.PLACE_BOTH) and op.object:
            grabbed_from[op.object] = op.index
    graph = OpGraph(file, scene_path, h.robot or robot, h.start, tuple(ctx.ops), tuple(ctx.steps), tuple(edges),
                    start_span=h.start_span or h.scene_span or h.span)  # fmt: skip
    return graph, ctx.diagnostics
