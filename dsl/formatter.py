"""The canonical layout of a task script (``bimanual fmt``): parse(format(p)) == p.

Comments are not part of the AST; the formatter keeps whole-line comments by
re-attaching them above the statement that follows them in the source.
"""

from __future__ import annotations

from dsl import ast

INDENT = "    "


def _q(q: ast.Quantity) -> str:
    return f"{q.text} {q.unit}" if q.unit else q.text


def _pose(p: ast.PoseLiteral) -> str:
    parts = [_q(p.x), _q(p.y), _q(p.z)] + ([_q(p.yaw)] if p.yaw is not None else [])
    return "(" + ", ".join(parts) + ")"


def _expr(e: ast.Expr) -> str:
    if isinstance(e, ast.Name):
        return e.id
    if isinstance(e, ast.ListExpr):
        return "[" + ", ".join(_expr(x) for x in e.items) + "]"
    if isinstance(e, ast.Zip):
        return "zip(" + ", ".join(_expr(x) for x in e.items) + ")"
    if isinstance(e, ast.ObjectsOn):
        return f"objects on {e.support}" + (f" of type {e.of_type}" if e.of_type else "") + (f" nearest {e.nearest}" if e.nearest else "")
    if isinstance(e, ast.SlotsMatching):
        return f'slots "{e.pattern}"'
    if isinstance(e, ast.Slice):
        a = "" if e.start is None else str(e.start)
        b = "" if e.stop is None else str(e.stop)
        return f"{e.name}[{a}:{b}]"
    raise AssertionError(e)  # pragma: no cover


def _within(q: ast.Quantity | None) -> str:
    return f" within {_q(q)}" if q is not None else ""


def _arm(a: str | None) -> str:
    return f" {a}" if a else ""


def format_op(op: ast.Op | ast.TwoHand) -> str:
    if isinstance(op, ast.Grab):
        return f"grab{_arm(op.arm)} {_expr(op.object)}{_within(op.within)}"
    if isinstance(op, ast.Place):
        target = _pose(op.target) if isinstance(op.target, ast.PoseLiteral) else _expr(op.target)
        return f"place{_arm(op.arm)} {_expr(op.object)} at {target}{_within(op.within)}"
    if isinstance(op, ast.PlaceOn):
        return f"place{_arm(op.arm)} {_expr(op.object)} on {op.support} at ({_q(op.at.x)}, {_q(op.at.y)}){_within(op.within)}"
    if isinstance(op, ast.Move):
        dest = op.to if isinstance(op.to, str) else _pose(op.to)
        return f"move{_arm(op.arm)} to {dest}{_within(op.within)}"
    if isinstance(op, ast.Home):
        return f"home{_arm(op.arm)}{_within(op.within)}"
    if isinstance(op, ast.Hand):
        return f"{op.action}{_arm(op.arm)}"
    if isinstance(op, ast.Retreat):
        return f"retreat{_arm(op.arm)}{_within(op.within)}"
    if isinstance(op, ast.Handover):
        at = f" at {_pose(op.at)}" if op.at is not None else ""
        return f"handover {_expr(op.object)} from {op.giver} to {op.receiver}{at}{_within(op.within)}"
    if isinstance(op, ast.GrabBoth):
        return f"grab_both {_expr(op.object)}{_within(op.within)}"
    if isinstance(op, ast.PlaceBoth):
        target = _pose(op.target) if isinstance(op.target, ast.PoseLiteral) else _expr(op.target)
        return f"place_both {_expr(op.object)} at {target}{_within(op.within)}"
    raise AssertionError(op)  # pragma: no cover


Line = tuple[str, int]  # formatted text, source line it comes from (0: none)


def _stmt(s: ast.Stmt, depth: int, out: list[Line]) -> None:
    pad = INDENT * depth
    line = s.span.line
    if isinstance(s, ast.Let):
        out.append((f"{pad}let {s.name} = {_expr(s.value)}", line))
    elif isinstance(s, ast.Include):
        out.append((f'{pad}include "{s.path}"', line))
    elif isinstance(s, ast.For):
        out.append((f"{pad}for {', '.join(s.names)} in {_expr(s.iterable)}:", line))
        for b in s.body:
            _stmt(b, depth + 1, out)
    elif isinstance(s, ast.LateHeader):
        out.append((f'{pad}scene "{s.value}"' if s.kind == "scene" else f"{pad}{s.kind} {s.value}", line))
    elif isinstance(s, ast.MoveBoth):
        using = f" using {s.using}" if s.using else ""
        out.append((f"{pad}move_both{using}{_within(s.within)}:", line))
        ops = {"left": s.left, "right": s.right}
        labels = s.labels if len(s.labels) == 1 or len(set(s.labels)) == 2 else ("left", "right")
        for label in labels:
            out.append((f"{pad}{INDENT}{label}: {format_op(ops[label])}", ops[label].span.line))
    else:
        out.append((pad + format_op(s), line))


def _lines(p: ast.Program) -> list[Line]:
    out: list[Line] = []
    h = p.header
    for value, text, span in (
        (h.scene, f'scene "{h.scene}"', h.scene_span),
        (h.robot, f"robot {h.robot}", h.robot_span),
        (h.start, f"start {h.start}", h.start_span),
    ):
        if value is not None:
            out.append((text, span.line if span is not None else 0))
    if out and p.body:
        out.append(("", 0))
    for st in p.body:
        block = isinstance(st, (ast.For, ast.MoveBoth))
        if block and out and out[-1][0] != "":
            out.append(("", 0))
        _stmt(st, 0, out)
        if block:
            out.append(("", 0))
    while out and out[-1][0] == "":
        out.pop()
    return out


def format_program(p: ast.Program) -> str:
    return "\n".join(t for t, _ in _lines(p)) + "\n"


def format_source(text: str, program: ast.Program) -> str:
    """Canonical layout, keeping the source's comments: whole-line comments above the
    statement that follows them, trailing comments at the end of their statement's line."""
    own: dict[int, list[str]] = {}  # source line of the next statement -> comments above it
    first: dict[int, int] = {}  # source line of a statement -> first line of its comments (or itself)
    trailing: dict[int, str] = {}
    pending: list[tuple[int, str]] = []
    lines = text.splitlines()
    for i, raw in enumerate(lines, 1):
        stripped = raw.strip()
        if stripped.startswith("#"):
            pending.append((i, stripped))
            continue
        if not stripped:
            continue
        first[i] = pending[0][0] if pending else i
        if pending:
            own.setdefault(i, []).extend(c for _, c in pending)
            pending = []
        _, hash_, comment = _split_comment(raw)
        if hash_:
            trailing[i] = "#" + comment
    out: list[str] = []
    used: set[int] = set()  # keys of `own` already written
    done: set[int] = set()  # lines whose trailing comment is written
    for line, src in _lines(program):
        # a blank line that separates groups of statements in the source is kept (one, at most)
        start = first.get(src, src)
        if src and start > 1 and not lines[start - 2].strip() and out and out[-1] != "":
            out.append("")
        if src:
            for k in sorted(x for x in own if x <= src and x not in used):
                indent = line[: len(line) - len(line.lstrip())]
                out.extend(indent + c for c in own[k])
                used.add(k)
            if src in trailing and src not in done:
                line = f"{line}  {trailing[src]}"
                done.add(src)
        out.append(line)
    leftovers = [c for k in sorted(own) if k not in used for c in own[k]] + [c for _, c in pending]
    if leftovers:
        out.extend(["", *leftovers] if out else leftovers)
    return "\n".join(out) + "\n"


def _split_comment(line: str) -> tuple[str, bool, str]:
    """(code, has comment, comment text) -- a '#' inside a "string" is not a comment."""
    in_string = False
    for k, ch in enumerate(line):
        if ch == '"':
            in_string = not in_string
        elif ch == "#" and not in_string:
            return line[:k], True, line[k + 1 :]
    return line, False, ""
