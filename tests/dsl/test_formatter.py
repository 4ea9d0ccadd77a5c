"""fmt: the canonical layout re-parses to the same AST; the tasks are in canonical layout."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dsl import ast
from dsl.formatter import format_program, format_source
from dsl.parser import parse

ROOT = Path(__file__).resolve().parents[2]
TASKS = sorted((ROOT / "tasks").glob("*.task"))


@pytest.mark.parametrize("path", TASKS, ids=[p.stem for p in TASKS])
def test_round_trip_on_tasks(path):
    text = path.read_text()
    program = parse(text, str(path))
    out = format_source(text, program)
    assert parse(out, str(path)) == program
    assert format_source(out, parse(out, str(path))) == out  # idempotent


# -- generated programs ---------------------------------------------------------------------
names = st.sampled_from(["cube_1", "cube_2", "cube_12", "l1", "r2", "D1", "c", "s", "xs"])
arms = st.sampled_from(["left", "right"])
units = st.sampled_from([None, "m", "cm", "mm"])
numbers = st.floats(-2, 2, allow_nan=False).map(lambda v: f"{v:.3f}")


def quantity(unit_st=units):
    return st.builds(lambda t, u: ast.Quantity(float(t), u, t), numbers, unit_st)


poses = st.builds(
    lambda x, y, z, yaw: ast.PoseLiteral(x, y, z, yaw),
    quantity(),
    quantity(),
    quantity(),
    st.none() | quantity(st.sampled_from([None, "deg", "rad"])),
)
exprs = (
    st.recursive(
        st.builds(ast.Name, names),
        lambda inner: (
            st.builds(lambda xs: ast.ListExpr(tuple(xs)), st.lists(inner, max_size=3))
            | st.builds(lambda a, b: ast.Zip((a, b)), inner, inner)
        ),
        max_leaves=4,
    )
    | st.builds(ast.ObjectsOn, st.sampled_from(["table", "side_table_left"]), st.none() | st.just("table"), st.none() | st.just("cube"))
    | st.builds(ast.SlotsMatching, st.sampled_from(["D*", "l?"]))
)
withins = st.none() | quantity(st.sampled_from([None, "s", "ms"]))
ops = st.one_of(
    st.builds(ast.Grab, arms, st.builds(ast.Name, names), withins),
    st.builds(ast.Place, arms, st.builds(ast.Name, names), st.builds(ast.Name, names) | poses, withins),
    st.builds(ast.Move, arms, st.sampled_from(["cubes_5_2", "table_4_1"]) | poses, withins),
    st.builds(ast.Home, st.none() | arms, withins),
    st.builds(ast.Hand, st.sampled_from(["open", "close"]), arms),
    st.builds(ast.Retreat, arms, withins),
)
inner_ops = st.one_of(
    st.builds(ast.Grab, st.none(), st.builds(ast.Name, names), withins),
    st.builds(ast.Home, st.none(), withins),
)
stmts = st.recursive(
    ops | st.builds(ast.Let, st.sampled_from(["xs", "ys"]), exprs) | st.builds(ast.Include, st.just("other.task")),
    lambda inner: (
        st.builds(
            lambda n, it, body: ast.For(n, it, tuple(body)),
            st.sampled_from([("c",), ("c", "s")]),
            exprs,
            st.lists(inner, min_size=1, max_size=3),
        )
        | st.builds(
            lambda a, b, u, w: ast.MoveBoth(a, b, u, w),
            inner_ops,
            inner_ops,
            st.none() | st.sampled_from(["parallel", "joint", "sequential"]),
            withins,
        )
    ),
    max_leaves=6,
)
programs = st.builds(
    lambda sc, st_, body: ast.Program(ast.Header(scene=sc, start=st_), tuple(body)),
    st.none() | st.just("scenes/x.yaml"),
    st.none() | st.just("cubes_5_2"),
    st.lists(stmts, max_size=6),
)


@settings(max_examples=150, deadline=None)
@given(programs)
def test_format_parse_round_trip(program):
    text = format_program(program)
    assert parse(text, "gen.task") == program


def test_comments_are_kept():
    text = '# top\nscene "s.yaml"   # the scene\n\n# before\nfor c in [a, b]:   # loop\n    grab left c  # grab\n    # inner\n    place left c at l1\nhome # end\n# final\n'
    out = format_source(text, parse(text, "c.task"))
    for comment in ("# top", "# the scene", "# before", "# loop", "# grab", "# inner", "# end", "# final"):
        assert comment in out
    assert parse(out, "c.task") == parse(text, "c.task")
    assert format_source(out, parse(out, "c.task")) == out
