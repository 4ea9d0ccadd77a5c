"""Keywords match whole words only (issue 10.5): a name may begin with any keyword."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from dsl import keywords
from dsl.parser import parse

GRAMMAR = (Path(__file__).resolve().parents[2] / "dsl" / "task.lark").read_text()
KEYWORDS = sorted(keywords.KEYWORDS)


def test_every_keyword_of_the_grammar_is_tested():
    quoted = set(re.findall(r'"([a-z_]+)"', GRAMMAR))  # a literal keyword would match name prefixes
    whole = {w for alt in re.findall(r"/\(?([a-z_|]+)\)?\(\?!\[", GRAMMAR) for w in alt.split("|")}
    assert not quoted, f"keywords must be whole-word terminals: {quoted}"
    assert whole - {"mm", "cm", "m", "deg", "rad", "ms", "s"} == set(KEYWORDS)


@pytest.mark.parametrize("kw", KEYWORDS)
@pytest.mark.parametrize("suffix", ["_a", "s", "er", "1"])
def test_keyword_prefix_is_a_name(kw, suffix):
    name = kw + suffix
    text = (
        'scene "s.yaml"\n'
        f"let {name} = [{name}]\n"
        f"for {name}_x in {name}:\n"
        f"    grab left {name}_x\n"
        f"grab {name}\n"
        "move_both:\n"
        f"    left: grab {name}\n"
        f"    right: place {name} on {name} at (0.5, 0.1)\n"
    )
    prog = parse(text)
    let, loop, grab, both = prog.body
    assert let.name == name and loop.names == (f"{name}_x",)
    assert loop.body[0].object.id == f"{name}_x" and loop.body[0].arm == "left"
    assert grab.arm is None and grab.object.id == name
    assert both.left.object.id == name and both.right.support == name


@pytest.mark.parametrize(
    "typo, meant",
    [("grap", "grab"), ("lfet", "left"), ("paralel", "parallel"), ("retret", "retreat"), ("moveboth", "move_both"), ("cube_1", None)],
)
def test_did_you_mean(typo, meant):
    assert keywords.closest(typo) == meant
