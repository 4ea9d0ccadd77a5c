"""The Justin model: structure, limits, couplings, named configurations, thesis checks."""

from __future__ import annotations

import numpy as np
import pytest

from robots.collision import CollisionChecker
from robots.errors import UnknownNameError
from robots.kinematics import Kinematics
from robots.spec import load_robot

# scene each named configuration belongs to (thesis tables 4.1, 4.6, 5.2, 5.5)
CONFIG_SCENES = {
    "table_4_1": ["table_carafe", "obstacles_case1", "obstacles_case2", "obstacles_case3", "obstacles_case4"],
    "shelf_4_6": ["shelf"],
    "cubes_5_2": ["cubes_22", "dlr_logo"],
    "crossing_5_5": ["crossing"],
}


def test_groups_and_sizes(spec):
    assert len(spec.group("left_arm")) == len(spec.group("right_arm")) == 7
    assert len(spec.group("torso")) == 4
    assert len(spec.group("head")) == 2
    assert len(spec.group("left_hand")) == len(spec.group("right_hand")) == 12
    assert spec.nq == 4 + 2 + 14 + 24


def test_arm_limits_and_velocity_from_thesis(spec):
    expected = [(-170, 170), (-120, 120), (-170, 170), (-120, 120), (-170, 170), (-45, 80), (-45, 135)]
    for side in ("left", "right"):
        idx = spec.indices(f"{side}_arm")
        np.testing.assert_allclose(np.degrees(spec.lower[idx]), [e[0] for e in expected])
        np.testing.assert_allclose(np.degrees(spec.upper[idx]), [e[1] for e in expected])
        np.testing.assert_allclose(spec.velocity[idx], 1.5708)


@pytest.mark.parametrize("name", list(CONFIG_SCENES))
def test_named_configurations_valid(spec, scenes, name):
    q = spec.configuration(name)
    assert spec.limit_violations(q) == []
    assert spec.coupling_error(q) < 1e-12
    for scene_name in CONFIG_SCENES[name]:
        scene = scenes[scene_name]
        # crossing_5_5 holds the open hands at the cubes' grasp poses (A.2/A.3): a
        # hand touching the cube it is about to grasp is expected there, nothing else
        allowed = [(o, s) for o in scene.objects for s in ("left", "right")] if name == "crossing_5_5" else []
        checker = CollisionChecker(spec, scene, scene.initial_state({}), wall=False, allowed=allowed)
        assert checker.contacts(q) == [], f"{name} collides in {scene_name}"


def test_coupling_holds_for_every_produced_configuration(spec):
    rng = np.random.default_rng(3)
    for _ in range(100):
        q = spec.apply_couplings(rng.uniform(spec.lower, spec.upper))
        i2, i3, i4 = (spec.joint_index(f"torso_{k}") for k in (2, 3, 4))
        assert q[i4] == pytest.approx(-(q[i2] + q[i3]))
    assert all(spec.coupling_error(spec.configuration(n)) < 1e-12 for n in spec.configurations)


def test_table_5_5_matches_grasp_frames_a2_a3(spec):
    """The fitted axis signs reproduce the thesis: table 5.5 is a cube grasp pose."""
    kin = Kinematics(spec)
    q = spec.configuration("crossing_5_5")
    # A.3: cube -> right TCP (= wrist) translation (-0.070, -0.012, 0.390) in the cube
    # frame; cube at (0.26, -0.78, 0.77), yaw -15.74 deg
    yaw = np.radians(-15.74)
    R = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    wrist_expected = np.array([0.26, -0.78, 0.77]) + R @ np.array([-0.070, -0.012, 0.390])
    wrist = kin.frame_pose(q, "right_arm_link7").translation
    assert np.linalg.norm(wrist - wrist_expected) < 0.02  # README: within 2 cm
    hand_axis_expected = R @ np.array([0.350, 0.054, -0.935])  # A.3's second column
    hand_axis = kin.tcp_pose(q, "right").rotation[:, 2]
    hand_axis_expected /= np.linalg.norm(hand_axis_expected)
    assert np.degrees(np.arccos(np.clip(hand_axis @ hand_axis_expected, -1, 1))) < 1.0  # README: within 1 deg


def test_hands_are_mirror_images_in_table_5_2(spec):
    kin = Kinematics(spec)
    q = spec.configuration("cubes_5_2")
    left, right = kin.tcp_pose(q, "left").translation, kin.tcp_pose(q, "right").translation
    np.testing.assert_allclose(left * [1, -1, 1], right, atol=1e-9)
    assert left[0] > 0.3 and left[2] > 0.766  # in front, above the table


def test_unknown_names_list_choices(spec):
    with pytest.raises(UnknownNameError, match="available: crossing_5_5, cubes_5_2"):
        spec.configuration("nope")
    with pytest.raises(UnknownNameError, match="available: justin"):
        load_robot("nobot")
