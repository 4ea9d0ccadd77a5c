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



def _across(robot: str, scene, side: str, n: int = 800) -> list[float]:
    """Of n random configurations of one arm (the rest at the scene's start) that are free of the
    scene's wall: how far each one's links reach across the mid-plane [m] (negative: they do not)."""
    import numpy as np

    from robots.collision import CollisionChecker
    from robots.kinematics import Kinematics
    from robots.spec import load_robot

    spec = load_robot(robot)
    kin, rng = Kinematics.shared(spec), np.random.default_rng(0)
    q0 = spec.configuration(scene.start)
    group, sign = spec.arm(side).group, 1.0 if side == "left" else -1.0
    idx = spec.indices(group)
    chk = CollisionChecker(spec, scene, scene.initial_state(dict(zip(spec.joint_names, q0, strict=True))), wall=True, moving=[group])
    links = [f.name for f in spec.model.frames if f.name.startswith(side + "_")]
    out = []
    for _ in range(n):
        q = q0.copy()
        q[idx] = rng.uniform(spec.lower[idx], spec.upper[idx])
        if chk.is_free(q):
            out.append(-min(sign * kin.frame_pose(q, link).translation[1] for link in links))
    return out


ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("robot,scene", [("justin", "tasks/scenes/crossing.yaml"), ("panda_dual", "tasks/scenes/panda/logo.yaml")])
def test_the_robots_wall_cannot_be_passed_around(robot, scene):
    """A parallel step plans each arm alone with the virtual wall: that keeps the arms apart only
    if no arm can get around it. For each robot's own wall (its profile's, which a scene without
    one takes): of 800 random configurations of an arm, none of those free of the wall has a link
    frame more than 2 cm across the mid-plane. The Panda's scenes used to take Justin's thesis
    wall (x 0.35..1.05 m): the Panda's elbows, behind its bases, met around it -- a plan-task
    script's parallel `home` collided left_link4 <-> right_link4 (bench plan-task goal 17)."""
    from robots.spec import robot_wall

    sc = load_scene(ROOT / scene)
    assert (sc.wall.center, sc.wall.size) == robot_wall(robot)
    for side in ("left", "right"):
        across = _across(robot, sc, side)
        assert len(across) > 200 and max(across) < 0.02, f"{robot} {side}: a configuration free of the wall reaches {max(across):.2f} m across"


def test_the_thesis_scenes_keep_the_thesis_wall_which_an_arm_can_pass_over():
    """What the test above rules out for the robot's own wall, measured on the thesis' (the DLR
    logo's scene keeps it, as the thesis had it): some wall-free configurations reach across."""
    sc = load_scene(ROOT / "tasks/scenes/dlr_logo.yaml")
    assert sorted(sc.wall.size) == [0.004, 0.65, 0.70]
    assert max(_across("justin", sc, "left")) > 0.02
