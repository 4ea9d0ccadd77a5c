"""World state: lossless JSON round trip, equality, copies that do not alias."""

from __future__ import annotations

import math

import numpy as np

from robots.world import Attachment, Pose, WorldState


def _state():
    return WorldState(
        joints={"a": 0.1, "b": -1.0 / 3.0, "c": math.pi},
        objects={"cube_1": Pose.from_xyz_yaw(0.1, 0.2, 0.766, 0.3), "cube_2": Pose((1e-17, 2.0, 3.0), (0.0, 0.0, 0.0, 1.0))},
        attachments={"left": Attachment("cube_1", "left", Pose.from_xyz_yaw(0.0, 0.0, -0.1, 1.0))},
    )


def test_json_round_trip_is_lossless():
    s = _state()
    t = WorldState.loads(s.dumps())
    assert t == s
    assert t.joints["b"] == s.joints["b"]  # bit for bit


def test_copy_is_deep_and_equal():
    s = _state()
    c = s.copy()
    assert c == s
    c.joints["a"] = 2.0
    c.objects["cube_1"] = Pose()
    assert s.joints["a"] == 0.1 and s.objects["cube_1"] != Pose()


def test_queries():
    s = _state()
    assert s.held_by("left") == "cube_1" and s.held_by("right") is None
    assert s.holder_of("cube_1") == "left" and s.holder_of("cube_2") is None
    q = s.q(("c", "a"))
    np.testing.assert_array_equal(q, [math.pi, 0.1])
    assert s.with_q(("a", "b", "c"), np.zeros(3)).joints == {"a": 0.0, "b": 0.0, "c": 0.0}


def test_pose_se3_round_trip():
    p = Pose.from_xyz_yaw(0.3, -0.2, 0.9, 2.5)
    q = Pose.from_se3(p.to_se3())
    np.testing.assert_allclose(q.position, p.position)
    np.testing.assert_allclose(q.quaternion, p.quaternion, atol=1e-12)
    assert math.isclose(q.yaw, 2.5)
