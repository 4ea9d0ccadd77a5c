"""Collision checking on hand-built configurations that must and must not collide."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from robots.collision import BACKENDS, CollisionChecker
from robots.ik import IKSolver
from robots.world import Attachment, Pose


def _place_tcp(spec, q, side, position, rotation=None):
    """q with the arm moved so that its TCP is at ``position`` (hand pointing down)."""
    R = np.diag([1.0, -1.0, -1.0]) if rotation is None else rotation
    ik = IKSolver(spec, side)
    res = ik.solve(q, pin.SE3(R, np.asarray(position, float)))
    assert res.found, f"no IK for {side} at {position}"
    out = q.copy()
    out[ik.idx] = res.best
    return out


@pytest.fixture(params=BACKENDS)
def backend(request):
    return request.param


def test_start_is_free(spec, scenes, backend):
    scene = scenes["cubes_22"]
    c = CollisionChecker(spec, scene, scene.initial_state({}), backend=backend)
    assert c.is_free(spec.configuration("cubes_5_2"))


def test_arm_through_the_table(spec, scenes, backend):
    scene = scenes["cubes_22"]
    q = _place_tcp(spec, spec.configuration("cubes_5_2"), "right", (0.6, -0.3, 0.70))
    c = CollisionChecker(spec, scene, scene.initial_state({}), backend=backend)
    assert not c.is_free(q)
    assert any("obstacle:table" in (k.a, k.b) for k in c.contacts(q))


def test_hands_touching(spec, scenes, backend):
    scene = scenes["crossing"]
    q = spec.configuration("cubes_5_2")
    q = _place_tcp(spec, q, "left", (0.60, 0.03, 0.9))
    q = _place_tcp(spec, q, "right", (0.60, -0.03, 0.9))
    c = CollisionChecker(spec, scene, scene.initial_state({}), backend=backend, wall=False)
    contacts = c.contacts(q)
    assert not c.is_free(q)
    assert any(
        (k.a.startswith("left_") and k.b.startswith("right_")) or (k.a.startswith("right_") and k.b.startswith("left_")) for k in contacts
    )
    # far apart: free
    q2 = _place_tcp(spec, _place_tcp(spec, q, "left", (0.60, 0.25, 0.9)), "right", (0.60, -0.25, 0.9))
    assert c.is_free(q2)


def test_hand_through_the_virtual_wall(spec, scenes, backend):
    scene = scenes["cubes_22"]
    q = _place_tcp(spec, spec.configuration("cubes_5_2"), "right", (0.60, 0.0, 0.9))
    with_wall = CollisionChecker(spec, scene, scene.initial_state({}), backend=backend, wall=True)
    without = CollisionChecker(spec, scene, scene.initial_state({}), backend=backend, wall=False)
    assert not with_wall.is_free(q)
    assert any("wall" in (k.a, k.b) for k in with_wall.contacts(q))
    assert without.is_free(q)


def test_held_cube_ignores_its_hand_but_hits_the_other_arm(spec, scenes, backend):
    scene = scenes["crossing"]
    q = _place_tcp(spec, spec.configuration("cubes_5_2"), "left", (0.60, 0.13, 0.9))
    state = scene.initial_state({})
    # the cube held at the left TCP overlaps the left fingers: not a collision (6.1.1)
    state.attachments["left"] = Attachment("cube_left", "left", Pose((0.0, 0.0, -0.03), (0.0, 0.0, 0.0, 1.0)))
    c = CollisionChecker(spec, scene, state, backend=backend, wall=False)
    assert c.is_free(q), c.contacts(q)
    assert not CollisionChecker(spec, scene, state, backend=backend, wall=False, moving=["left_arm"]).contacts(q)
    # held 0.12 m beside the TCP (world y ~ 0.01), the right hand's fingers reach it
    state.attachments["left"] = Attachment("cube_left", "left", Pose((0.0, 0.12, -0.03), (0.0, 0.0, 0.0, 1.0)))
    c = CollisionChecker(spec, scene, state, backend=backend, wall=False)
    assert c.is_free(q), c.contacts(q)
    q2 = _place_tcp(spec, q, "right", (0.665, -0.03, 0.9))
    contacts = c.contacts(q2)
    assert contacts and all("object:cube_left" in (k.a, k.b) for k in contacts), contacts
    assert any(k.a.startswith("right_") or k.b.startswith("right_") for k in contacts)


def test_adjacent_links_never_reported(spec, scenes):
    scene = scenes["cubes_22"]
    c = CollisionChecker(spec, scene, scene.initial_state({}), wall=True)
    model = spec.model
    rng = np.random.default_rng(0)
    joint_of = {model.frames[g.parentFrame].name: g.parentJoint for g in spec.geometry.geometryObjects}
    for _ in range(300):
        q = spec.apply_couplings(rng.uniform(spec.lower, spec.upper))
        for k in c.contacts(q):
            if k.a in joint_of and k.b in joint_of:
                ja, jb = joint_of[k.a], joint_of[k.b]
                assert ja != jb and model.parents[ja] != jb and model.parents[jb] != ja, k
                assert frozenset((k.a, k.b)) not in spec.disabled_pairs


def test_group_mode_checks_only_the_moving_arm(spec, scenes):
    scene = scenes["cubes_22"]
    full = CollisionChecker(spec, scene, scene.initial_state({}))
    right = CollisionChecker(spec, scene, scene.initial_state({}), moving=["right_arm"])
    assert right.n_pairs < full.n_pairs
    # left arm through the table: the right-arm checker does not see it
    q = _place_tcp(spec, spec.configuration("cubes_5_2"), "left", (0.6, 0.3, 0.70))
    assert not full.is_free(q)
    assert right.is_free(q)


def test_backends_agree(spec, scenes):
    scene = scenes["dlr_logo"]
    a = CollisionChecker(spec, scene, scene.initial_state({}), backend="broadphase", wall=True)
    b = CollisionChecker(spec, scene, scene.initial_state({}), backend="pairs", wall=True)
    rng = np.random.default_rng(5)
    q0 = spec.configuration("cubes_5_2")
    idx = np.concatenate([spec.indices("left_arm"), spec.indices("right_arm")])
    for _ in range(500):
        q = q0.copy()
        q[idx] = rng.uniform(spec.lower[idx], spec.upper[idx])
        assert a.is_free(q) == b.is_free(q)
