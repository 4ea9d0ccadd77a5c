"""Scenes: every thesis scene loads; every broken file reports each of its problems."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from robots.errors import InputFileError
from robots.scene import OBJECT_TYPES, load_scene

BAD = sorted((Path(__file__).parent / "scenes_bad").glob("*.yaml"))


def expected(path: Path) -> list[str]:
    return re.findall(r"^# expect: (.*)$", path.read_text(), re.M)


def test_thesis_scenes_load(scenes):
    assert {"table_carafe", "obstacles_case1", "obstacles_case4", "shelf", "cubes_22", "crossing", "dlr_logo"} <= set(scenes)
    assert len(scenes["cubes_22"].objects) == 22
    assert scenes["cubes_22"].wall.enabled and not scenes["crossing"].wall.enabled
    w = scenes["cubes_22"].wall
    assert sorted(w.size) == [0.004, 0.65, 0.70]  # thesis 5.2.1.1


def test_objects_rest_on_supports(scenes):
    for scene in scenes.values():
        for obj in scene.objects.values():
            assert scene.support_under(obj.pose) is not None, (scene.name, obj.name)
        for slot in scene.slots.values():
            assert scene.support_under(slot.pose) is not None, (scene.name, slot.name)


def test_thesis_object_dimensions():
    assert OBJECT_TYPES["cube"].size == (0.06, 0.06, 0.06)
    assert OBJECT_TYPES["carafe"].height == 0.21 and OBJECT_TYPES["carafe"].size[0] * 2 == pytest.approx(0.09)
    assert OBJECT_TYPES["glass"].height == 0.16 and OBJECT_TYPES["glass"].size[0] * 2 == pytest.approx(0.087)
    assert OBJECT_TYPES["teabox"].height == 0.18


def test_cube_poses_from_table_5_1(scenes):
    c = scenes["cubes_22"].objects["cube_17"]
    assert c.pose.position[:2] == (0.365, -0.75)
    assert math.degrees(c.pose.yaw) == pytest.approx(-41.69)


def test_grasp_rotations():
    poses = OBJECT_TYPES["carafe"].grasps[0].poses(1.0)
    assert len(poses) == 360  # 1 deg steps about the object's z, as in thesis 4.2


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_scene_reports_each_problem(path):
    with pytest.raises(InputFileError) as err:
        load_scene(path)
    text = str(err.value)
    for fragment in expected(path):
        assert fragment in text, f"{fragment!r} not in:\n{text}"
    assert len(err.value.problems) >= len(expected(path))
    assert all(str(path) in str(p) for p in err.value.problems)
