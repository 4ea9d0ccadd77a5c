"""Parsing: the thesis tasks parse; every AST node has a span; no lark type leaves dsl/."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from dsl import ast
from dsl.errors import DSLError
from dsl.parser import parse, parse_file

ROOT = Path(__file__).resolve().parents[2]
TASKS = sorted((ROOT / "tasks").glob("*.task"))


def _nodes(node):
    yield node
    if dataclasses.is_dataclass(node):
        for f in dataclasses.fields(node):
            v = getattr(node, f.name)
            for item in v if isinstance(v, tuple) else (v,):
                if dataclasses.is_dataclass(item) and not isinstance(item, ast.Span):
                    yield from _nodes(item)


@pytest.mark.parametrize("path", TASKS, ids=[p.stem for p in TASKS])
def test_every_node_has_a_span_and_no_lark_types(path):
    program = parse_file(path)
    count = 0
    for n in _nodes(program):
        count += 1
        assert isinstance(n.span, ast.Span) and n.span.line >= 1 and n.span.file == str(path)
        for f in dataclasses.fields(n):
            v = getattr(n, f.name)
            assert not type(v).__module__.startswith("lark"), (n, f.name)
    assert count >= 5  # a header, statements and their expressions (the tray task is three lines)


def test_units_and_positions():
    p = parse('scene "s.yaml"\nplace left c at (60 cm, -0.3 m, 766 mm, 90 deg) within 500 ms\n', "t.task")
    place = p.body[0]
    assert isinstance(place, ast.Place)
    assert (place.target.x.value, place.target.x.unit) == (60.0, "cm")
    assert place.within.unit == "ms"
    assert (place.span.line, place.span.column) == (2, 1)
    assert (place.target.span.line, place.target.span.column) == (2, 17)


def test_syntax_error_has_position_and_caret():
    with pytest.raises(DSLError) as e:
        parse("grab left cube_1\nplace left cube_1 l1\n", "t.task")
    d = e.value.diagnostics[0]
    assert (d.span.line, d.span.column) == (2, 19)
    assert "^^" in d.render()


def test_comments_and_blank_lines():
    p = parse('# header comment\n\nscene "x.yaml"   # trailing\n\n# between\nhome   # end\n\n', "t.task")
    assert p.header.scene == "x.yaml" and isinstance(p.body[0], ast.Home)
