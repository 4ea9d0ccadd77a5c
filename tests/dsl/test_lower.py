"""Lowering: loops and bindings expanded, steps and edges, the thesis' cube order, warnings."""

from __future__ import annotations

from pathlib import Path

from dsl.graph import OpKind
from dsl.lower import lower
from dsl.parser import parse
from executor.load import load_task
from executor.sceneinfo import scene_info

ROOT = Path(__file__).resolve().parents[2]


def test_dlr_logo_graph():
    task = load_task(ROOT / "tasks/dlr_logo.task")
    g = task.graph
    assert len(g.ops) == 46 and len(g.steps) == 23
    assert sum(o.kind is OpKind.GRAB for o in g.ops) == 22 == sum(o.kind is OpKind.PLACE for o in g.ops)
    assert all(s.two_arm for s in g.steps)
    # every grab is followed on its arm by the place of the same object; both arms end at home
    for arm in ("left", "right"):
        *ops, last = [o for o in g.ops if o.arm == arm]
        assert last.kind is OpKind.HOME
        assert [o.kind for o in ops] == [OpKind.GRAB, OpKind.PLACE] * (len(ops) // 2)
        assert all(ops[k].object == ops[k + 1].object for k in range(0, len(ops), 2))
    assert all(o.span.line > 0 for o in g.ops)
    arm_edges = [e for e in g.edges if e.kind == "arm"]
    assert len(arm_edges) == 46 - 2
    # the first pair is the cubes nearest the table centre (thesis 5.2.1 fn. 5)
    first = g.steps[0]
    assert first.op("left").object == "cube_9" and first.op("right").object == "cube_13"


def test_loop_bindings_and_warning(spec, scenes):
    scene = scenes["cubes_22"]
    text = 'scene "x.yaml"\nlet cs = [cube_1, cube_2]\nfor c, s in zip(cs, [l1, l2]):\n    grab left c\n    place left c at s\ngrab right cube_12\n'
    graph, diags = lower(parse(text, "t.task"), scene_info(scene, spec))
    assert [o.describe() for o in graph.ops] == [
        "grab left cube_1",
        "place left cube_1 at l1",
        "grab left cube_2",
        "place left cube_2 at l2",
        "grab right cube_12",
    ]
    assert [d.severity for d in diags] == ["warning"]
    assert "still in the right hand" in diags[0].message


def test_home_without_arm_is_a_two_arm_step(spec, scenes):
    graph, diags = lower(parse('scene "x.yaml"\nhome\n', "t.task"), scene_info(scenes["cubes_22"], spec))
    assert not diags and graph.steps[0].two_arm and {o.arm for o in graph.steps[0].ops} == {"left", "right"}


def test_include(tmp_path, spec, scenes):
    (tmp_path / "part.task").write_text("grab left cube_1\nplace left cube_1 at l1\n")
    (tmp_path / "main.task").write_text('scene "x.yaml"\ninclude "part.task"\nhome\n')
    from dsl.parser import parse_file

    graph, diags = lower(parse_file(tmp_path / "main.task"), scene_info(scenes["cubes_22"], spec))
    assert not diags and len(graph.steps) == 3
    assert graph.ops[0].span.file.endswith("part.task")


def test_an_object_moves_again_and_its_slot_is_free_again(spec, scenes):
    """Issue 12.1: grabbing an object this script placed is legal; the slot it filled is free again."""
    text = (
        'scene "x.yaml"\ngrab left cube_9\nplace left cube_9 at l1\ngrab left cube_9\nplace left cube_9 at l2\n'
        "grab right cube_13\nplace right cube_13 at l1\n"  # l1 is free again
        "grab left cube_1\nplace left cube_1 at l2\n"  # l2 is not: cube_9 stands there
    )
    graph, diags = lower(parse(text, "t.task"), scene_info(scenes["cubes_22"], spec))
    assert [d.message for d in diags if d.severity == "error"] == ["slot l2 is filled twice (first on line 5)"]
    assert [o.describe() for o in graph.ops][:6] == [
        "grab left cube_9",
        "place left cube_9 at l1",
        "grab left cube_9",
        "place left cube_9 at l2",
        "grab right cube_13",
        "place right cube_13 at l1",
    ]


def test_objects_of_a_type_and_nearest_never_itself(spec, scenes):
    """`objects on SUPPORT of type T nearest REF` (issue 12.4): only that type; REF itself is never in the list."""
    import dataclasses

    info = scene_info(scenes["dlr_logo"], spec)
    assert set(info.object_types.values()) == {"cube"}
    # a second type on the same table, as a scene with cylinders would have it
    info = dataclasses.replace(info, object_types={**info.object_types, "cube_3": "cylinder"})

    def names(expr):
        text = f'scene "x.yaml"\nlet xs = {expr}\nfor c, s in zip(xs, slots "*"):\n    grab left c\n    place left c at s\n'
        graph, diags = lower(parse(text, "t.task"), info)
        return [o.object for o in graph.ops if o.kind is OpKind.GRAB], diags

    every, _ = names("objects on side_table_left")
    cubes, diags = names("objects on side_table_left of type cube")
    assert not [d for d in diags if d.severity == "error"]
    assert "cube_3" in every and "cube_3" not in cubes and set(cubes) == set(every) - {"cube_3"}
    cylinders, _ = names("objects on side_table_left of type cylinder")
    assert cylinders == ["cube_3"]
    near, _ = names("objects on side_table_left nearest cube_1")
    assert "cube_1" not in near and set(near) == set(every) - {"cube_1"}
    _, diags = names("objects on side_table_left of type cub")
    errors = [d for d in diags if d.severity == "error"]
    assert len(errors) == 1 and "unknown object type 'cub'" in errors[0].message and "cube" in (errors[0].hint or "")


def test_a_failed_let_is_reported_once_and_what_uses_it_is_skipped(spec, scenes):
    text = 'scene "x.yaml"\nlet a = objects on side_table_lft\nfor c, s in zip(a, slots "D*"):\n    grab left c\n    place left c at s\ngrab left a\nlet b = a[0:2]\n'
    _, diags = lower(parse(text, "t.task"), scene_info(scenes["dlr_logo"], spec))
    errors = [d for d in diags if d.severity == "error"]
    assert len(errors) == 1 and "unknown support 'side_table_lft'" in errors[0].message, [d.message for d in diags]
