"""Paths a served script or request may use (dsl/confine.py, issue 20.11): one rule for all.

Each case is checked on the rule itself and through the entry points that use it: a
script's scene, an include, a robot profile named by a scene, a request's path.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from dsl.confine import outside, under
from executor.validation import validate

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def tree(tmp_path):
    root, away = tmp_path / "root", tmp_path / "away"
    (root / "sub").mkdir(parents=True)
    away.mkdir()
    (root / "sub" / "a.task").write_text("home\n")
    (away / "b.task").write_text("home\n")
    (root / "link.task").symlink_to(away / "b.task")  # inside by its name, outside by its target
    (root / "inner.task").symlink_to(root / "sub" / "a.task")  # a link that stays inside
    return root, away


def test_outside_says_why_in_the_words_of_the_script(tree):
    root, away = tree
    assert outside(away / "b.task", None, "scene") is None  # no server: every path may be used
    assert outside(root / "sub" / "a.task", root, "scene") is None
    assert outside(root, root, "scene") is None  # the root itself lies under the root
    assert outside(root / "inner.task", root, "include") is None
    assert outside(away / "b.task", root, "scene", "../away/b.task") == "scene '../away/b.task' leaves the server's root"
    assert outside(root / "link.task", root, "include") == f"include {str(root / 'link.task')!r} leaves the server's root"
    assert outside(root / "sub" / ".." / ".." / "away" / "b.task", root, "include", "x") == "include 'x' leaves the server's root"
    assert outside(str(root) + "/a\x00.task", root, "path", "a") == "path 'a' holds a control character"
    assert outside(str(root) + "/a\n.task", root, "path") == f"path {str(root) + '/a' + chr(10) + '.task'!r} holds a control character"
    # the root as the server was given it (unresolved, a string) means the same place
    assert outside(root / "sub" / "a.task", str(root / "sub" / ".."), "scene") is None
    assert outside(away / "b.task", str(root / "sub" / ".."), "scene") is not None


def test_a_request_path_is_relative_inside_and_of_its_kind(tree):
    root, _ = tree
    full, why = under("sub/a.task", root, ".task")
    assert (full, why) == ((root / "sub" / "a.task").resolve(), "")
    full, why = under("inner.task", root, ".task")
    assert full == (root / "sub" / "a.task").resolve() and why == ""  # links are followed
    for rel, message in [
        ("link.task", "path 'link.task' leaves the server's root"),
        ("../away/b.task", "path '../away/b.task' leaves the server's root"),
        (str(root / "sub" / "a.task"), f"path {str(root / 'sub' / 'a.task')!r} must be relative to the server's root"),
        ("", "path '' must be relative to the server's root"),
        ("sub/a.yaml", "path 'sub/a.yaml' must end in .task"),
        ("sub/a\x00.task", "path 'sub/a\\x00.task' holds a control character"),
        ("sub/a\x1f.task", "path 'sub/a\\x1f.task' holds a control character"),
    ]:
        assert under(rel, root, ".task") == (None, message)
    assert under("sub/a .task", root, ".task")[1] == ""  # a space is no control character


def test_every_entry_point_keeps_a_script_inside_the_root(tmp_path):
    root, away = tmp_path / "root", tmp_path / "away"
    (root / "scenes").mkdir(parents=True)
    away.mkdir()
    scene = (ROOT / "tasks/scenes/crossing.yaml").read_text()
    (root / "scenes" / "crossing.yaml").write_text(scene)
    (away / "crossing.yaml").write_text(scene)
    (away / "inc.task").write_text("home\n")
    cases = [
        ('scene "../away/crossing.yaml"\nhome\n', "scene '../away/crossing.yaml' leaves the server's root"),
        ('scene "scenes/crossing.yaml"\ninclude "../away/inc.task"\n', "include '../away/inc.task' leaves the server's root"),
    ]
    for text, message in cases:
        v = validate(root / "main.task", text, root=root)
        assert not v.valid and [d.message for d in v.errors] == [message]
        v = validate(root / "main.task", text)  # without a server the same script may use them
        assert all("leaves" not in d.message for d in v.errors)
    # a scene inside the root naming a robot profile outside it
    (root / "scenes" / "far.yaml").write_text(scene.replace("robot: justin", f"robot: {away / 'robot.yaml'}", 1))
    assert f"robot: {away / 'robot.yaml'}" in (root / "scenes" / "far.yaml").read_text()
    v = validate(root / "main.task", 'scene "scenes/far.yaml"\nhome\n', root=root)
    assert not v.valid and "leaves the server's root" in v.errors[0].message and "robot profile" in v.errors[0].message
