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
        return f"objects on {e.support}" + (f" nearest {e.nearest}" if e.nearest else "")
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


def format_op(op: ast.Op) -> str:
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
    raise AssertionError(op)  # pragma: no cover


def _stmt(s: ast.Stmt, depth: int, out: list[str]) -> None:
    pad = INDENT * depth
    if isinstance(s, ast.Let):
        out.append(f"{pad}let {s.name} = {_expr(s.value)}")
    elif isinstance(s, ast.Include):
        out.append(f'{pad}include "{s.path}"')
    elif isinstance(s, ast.For):
        out.append(f"{pad}for {', '.join(s.names)} in {_expr(s.iterable)}:")
        for b in s.body:
            _stmt(b, depth + 1, out)
    elif isinstance(s, ast.MoveBoth):
        using = f" using {s.using}" if s.using else ""
        out.append(f"{pad}move_both{using}{_within(s.within)}:")
        ops = {"left": s.left, "right": s.right}
        for label in s.labels if len(set(s.labels)) == 2 else ("left", "right"):
            out.append(f"{pad}{INDENT}{label}: {format_op(ops[label])}")
    else:
        out.append(pad + format_op(s))


def format_program(p: ast.Program) -> str:
    out: list[str] = []
    h = p.header
    if h.scene is not None:
        out.append(f'scene "{h.scene}"')
    if h.robot is not None:
        out.append(f"robot {h.robot}")
    if h.start is not None:
        out.append(f"start {h.start}")
    if out and p.body:
        out.append("")
    for s in p.body:
        if isinstance(s, (ast.For, ast.MoveBoth)) and out and out[-1] != "":
            out.append("")
        _stmt(s, 0, out)
        if isinstance(s, (ast.For, ast.MoveBoth)):
            out.append("")
    while out and out[-1] == "":
        out.pop()
    return "\n".join(out) + "\n"


def format_source(text: str, program: ast.Program) -> str:
    """Canonical layout, keeping the source's whole-line comments above their statements."""
    comments: dict[int, list[str]] = {}
    pending: list[str] = []
    lines = text.splitlines()
    for i, line in enumerate(lines, 1):
        s = line.strip()
        if s.startswith("#"):
            pending.append(s)
        elif s and pending:
            comments[i] = pending
            pending = []
    body = format_program(program)
    if not comments:
        return body
    # statements in the formatted output appear in source order: map by first token
    starts = sorted(comments)
    stmt_lines = _statement_lines(program)
    out_lines = body.splitlines()
    result: list[str] = []
    stmt_iter = iter(stmt_lines)
    next_src = next(stmt_iter, None)
    for line in out_lines:
        if (
            line.strip()
            and next_src is not None
            and not line.startswith(INDENT * 1 + "left:")
            and not line.strip().startswith(("left:", "right:"))
        ):
            for s in [x for x in starts if x <= next_src]:
                indent = line[: len(line) - len(line.lstrip())]
                result.extend(indent + c for c in comments.pop(s))
                starts.remove(s)
            next_src = next(stmt_iter, None)
        result.append(line)
    for s in starts:
        result.extend(comments[s])
    return "\n".join(result) + "\n"


def _statement_lines(p: ast.Program) -> list[int]:
    out: list[int] = []
    h = p.header
    for sp in (h.scene_span, h.robot_span, h.start_span):
        if sp is not None:
            out.append(sp.line)

    def walk(stmts):
        for s in stmts:
            out.append(s.span.line)
            if isinstance(s, ast.For):
                walk(s.body)

    walk(p.body)
    return out
