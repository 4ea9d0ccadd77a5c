"""Random text and mutations of valid scripts give an AST or our own error -- nothing else."""

from __future__ import annotations

import contextlib
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from dsl.errors import DSLError
from dsl.lower import SceneInfo, lower
from dsl.parser import parse

ROOT = Path(__file__).resolve().parents[2]
SOURCES = [p.read_text() for p in sorted((ROOT / "tasks").glob("*.task"))]
INFO = SceneInfo(
    objects={f"cube_{i}": (0.1 * i, 0.7 if i <= 11 else -0.7, 0.766) for i in range(1, 23)},
    supports={"table": (0.68, 0.0, 0.766), "side_table_left": (0.37, 0.78, 0.766), "side_table_right": (0.37, -0.78, 0.766)},
    object_support={f"cube_{i}": ("side_table_left" if i <= 11 else "side_table_right") for i in range(1, 23)},
    slots={
        **{f"D{i}": (0.8, 0.4, 0.766) for i in range(1, 9)},
        **{f"R{i}": (0.8, -0.4, 0.766) for i in range(1, 9)},
        **{f"L{i}": (0.6, 0.0, 0.766) for i in range(1, 7)},
        **{f"l{i}": (0.6, 0.3, 0.766) for i in range(1, 12)},
        **{f"r{i}": (0.6, -0.3, 0.766) for i in range(1, 12)},
        "cross_left": (0.7, -0.1, 0.766),
        "cross_right": (0.5, 0.1, 0.766),
    },
    configurations=("cubes_5_2", "crossing_5_5", "table_4_1"),
)
TOKENS = [
    "grab",
    "place",
    "left",
    "right",
    "at",
    "on",
    "move_both",
    ":",
    "\n",
    "    ",
    "(",
    ")",
    ",",
    "0.5",
    "m",
    "deg",
    "for",
    "in",
    "zip",
    "[",
    "]",
    "let",
    "=",
    "cube_1",
    "l1",
    "within",
    "2",
    "s",
    "#",
    '"',
    "home",
    "using",
    "joint",
]


def _parse_or_error(text: str):
    try:
        program = parse(text, "fuzz.task")
    except DSLError:
        return None
    with contextlib.suppress(DSLError):
        lower(program, INFO, "scene.yaml")
    return program


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=200))
def test_random_text(text):
    _parse_or_error(text)


@settings(max_examples=300, deadline=None)
@given(
    st.sampled_from(SOURCES),
    st.lists(st.tuples(st.integers(0, 10_000), st.integers(0, 6), st.sampled_from(TOKENS) | st.text(max_size=3)), min_size=1, max_size=4),
)
def test_mutated_scripts(source, edits):
    text = source
    for pos, cut, insert in edits:
        p = pos % (len(text) + 1)
        text = text[:p] + insert + text[p + cut :]
    _parse_or_error(text)
