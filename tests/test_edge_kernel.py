"""The fast core's edge kernel (robots/fast_edge.py: edge_free, its set-up, polyline_free; and
robots/fast_lanes.py, the same edges in SIMD lanes)
against coal state by state, on edges built to collide exactly where a bug would look away:
only at the last state, only at the first, only inside, in a still arm, inside one rigid
body. Small enough to run with numba's JIT off, as `make mutation` runs it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from planners.smoothing import segment_states
from robots.collision import CollisionChecker
from robots.fastcollide import FastChecker
from robots.world import Attachment, Pose

RES = math.radians(2.0)


@pytest.fixture(scope="module", params=[True, False], ids=["lanes", "state-by-state"])
def world(spec, scenes, request):
    """Both kernels: an edge's states in SIMD lanes (robots/fast_lanes.py, the default) and one by one."""
    scene = scenes["crossing"]
    coal = CollisionChecker(spec, scene, scene.initial_state({}), wall=False, moving=list(spec.arm_groups))
    q0 = spec.configuration("cubes_5_2")
    assert coal.is_free(q0)
    return spec, coal, FastChecker(coal, lanes=request.param), q0, spec.indices("left_arm")


def _coal_free(coal, q0, idx, a, b, res=RES) -> bool:
    q = q0.copy()
    for s in segment_states(a, b, res) if res > 0 else [a]:
        q[idx] = s
        if not coal.is_free(q):
            return False
    return True


def _into_collision(spec, coal, q0, idx, seed):
    """A free start a, a direction d and the first t (to 1e-4) at which a + t d collides, found by coal."""
    rng = np.random.default_rng(seed)
    a = q0[idx].copy()
    for _ in range(200):
        d = rng.normal(0.0, 1.0, len(idx))
        d /= np.linalg.norm(d)
        ts = np.arange(1, 200) * RES / 4  # up to ~1.7 rad, finer than the kernel's spacing
        q = q0.copy()
        for k, t in enumerate(ts):
            q[idx] = np.clip(a + t * d, spec.lower[idx], spec.upper[idx])
            if not coal.is_free(q):
                lo, hi = (ts[k - 1] if k else 0.0), t
                while hi - lo > 1e-4:
                    mid = 0.5 * (lo + hi)
                    q[idx] = a + mid * d
                    lo, hi = (mid, hi) if coal.is_free(q) else (lo, mid)
                if np.all(a + hi * d >= spec.lower[idx]) and np.all(a + hi * d <= spec.upper[idx]):
                    return a, d, hi
                break
    raise AssertionError("no collision found along 200 directions")


def _through(spec, coal, q0, idx):
    """Two free states a, b whose straight edge passes through an obstacle (coal: free at both
    ends, a collision between); skips the test where no direction tried gets out again."""
    for seed in range(3, 40):
        a, d, t = _into_collision(spec, coal, q0, idx, seed)
        q = q0.copy()
        for s in np.arange(t, t + 1.0, RES / 4):  # out the other side
            b = a + s * d
            q[idx] = b
            if np.any(b < spec.lower[idx]) or np.any(b > spec.upper[idx]):
                break
            if coal.is_free(q):
                return a, b
    pytest.skip("no direction passes through an obstacle and out within the limits")


def test_a_collision_at_the_last_state_only_or_the_first_only_is_found(world):
    spec, coal, fast, q0, idx = world
    a, d, t = _into_collision(spec, coal, q0, idx, seed=3)
    hit, before = a + t * d, a + (t - 2e-4) * d
    assert _coal_free(coal, q0, idx, a, before) and not _coal_free(coal, q0, idx, a, hit)
    assert fast.edge_free(q0, idx, a, before, RES)  # every state free
    assert not fast.edge_free(q0, idx, a, hit, RES)  # only the end collides
    assert not fast.edge_free(q0, idx, hit, a, RES)  # only the start collides
    assert not fast.edge_free(q0, idx, hit, hit, RES) and not fast.edge_free(q0, idx, hit, hit, 0.0)
    assert fast.edge_free(q0, idx, a, hit, 0.0)  # resolution 0: the start alone
    assert fast.edge_free(q0, idx, a, a, 0.0) and fast.edge_free(q0, idx, before, before, RES)


def test_a_collision_inside_an_edge_with_free_ends_is_found(world):
    spec, coal, fast, q0, idx = world
    a, b = _through(spec, coal, q0, idx)
    assert not _coal_free(coal, q0, idx, a, b)
    assert not fast.edge_free(q0, idx, a, b, RES) and not fast.edge_free(q0, idx, b, a, RES)


def test_an_edge_checks_ceil_of_length_over_resolution_plus_one_states(world):
    _, coal, fast, q0, idx = world
    a = q0[idx]
    for length, res in ((0.1, RES), (0.35, RES), (1.5 * RES, RES), (0.5 * RES, RES), (0.21, 0.05)):  # none on a boundary
        d = np.zeros(len(idx))
        d[1] = -1.0  # lowers the shoulder: stays free near the start
        d = d / np.linalg.norm(d)
        b = a + length * d
        assert _coal_free(coal, q0, idx, a, b, res)
        n0 = fast.n_checks
        assert fast.edge_free(q0, idx, a, b, res)
        assert fast.n_checks - n0 == max(1, math.ceil(length / res)) + 1
    n0 = fast.n_checks
    assert fast.edge_free(q0, idx, a, a + 0.1, 0.0) and fast.n_checks - n0 == 1
    n0 = fast.n_checks
    assert fast.edge_free(q0, idx, a, a, RES) and fast.n_checks - n0 == 2  # a zero-length edge: both ends


def test_a_still_arm_in_collision_makes_every_edge_collide_and_its_leaving_frees_them(world, scenes):
    """The still bodies are checked once per set-up; a set-up is done again when a joint the
    edge does not move has changed (or another plan used the kernel's scratch since)."""
    spec, coal, fast, q0, idx = world
    right = spec.indices("right_arm")
    a, b = q0[idx], q0[idx] + np.r_[0.0, -0.1, 0.0, 0.0, 0.0, 0.0, 0.0]
    assert fast.edge_free(q0, idx, a, b, RES)
    _, d, t = _into_collision(spec, coal, q0, right, seed=5)
    bad = q0.copy()
    bad[right] = q0[right] + t * d  # the right arm, which this edge does not move, in collision
    assert not coal.is_free(bad)
    assert not fast.edge_free(bad, idx, a, b, RES)
    assert fast.edge_free(q0, idx, a, b, RES)  # the right arm back: free again
    assert not fast.edge_free(bad, idx, a, b, RES)
    # another plan (the right arm's edges) between two of the left arm's: each answers for its own world
    ra = q0[right]
    assert fast.edge_free(q0, right, ra, ra + np.r_[0.0, -0.1, 0, 0, 0, 0, 0], RES)
    assert not fast.edge_free(bad, idx, a, b, RES)
    assert fast.edge_free(q0, right, ra, ra + np.r_[0.0, -0.1, 0, 0, 0, 0, 0], RES)
    assert fast.edge_free(q0, idx, a, b, RES)


def test_a_collision_inside_one_rigid_body_is_found_when_only_the_shoulder_turns(spec, scenes):
    """The left hand holds a cube pushed back into its own forearm: only the first joint moves,
    so hand, cube and forearm are one body, whose inner pairs are checked once, at the set-up."""
    scene = scenes["crossing"]
    state = scene.initial_state({})
    cube = next(iter(scene.objects))
    q0 = spec.configuration("cubes_5_2")
    idx = spec.indices("left_arm")[:1]
    for back in (0.0, 0.12, 0.18, 0.24, 0.30):
        state.attachments["left"] = Attachment(cube, "left", Pose.from_xyz_yaw(0.0, 0.0, -back, 0.0))
        coal = CollisionChecker(spec, scene, state, wall=False, moving=["left_arm"])
        fast = FastChecker(coal)
        a, b = q0[idx], q0[idx] + 0.05
        assert fast.edge_free(q0, idx, a, b, RES) == _coal_free(coal, q0, idx, a, b) or _coal_free(coal, q0, idx, a, b)
        if not coal.is_free(q0):
            assert not fast.edge_free(q0, idx, a, b, RES)
            return
    pytest.fail("no offset put the held cube into the forearm")


def test_a_polyline_names_its_first_colliding_edge(world):
    spec, coal, fast, q0, idx = world
    a, d, t = _into_collision(spec, coal, q0, idx, seed=3)
    hit = a + t * d
    steps = [a + s * d for s in np.linspace(0.0, t - 0.01, 4)]
    assert fast.polyline_free(q0, idx, np.array(steps), RES) == -1
    assert fast.polyline_free(q0, idx, np.array([*steps, hit]), RES) == 4
    assert fast.polyline_free(q0, idx, np.array([*steps, hit, a]), RES) == 4
    assert fast.polyline_free(q0, idx, np.array([hit, *steps]), RES) == 0
    assert fast.polyline_free(q0, idx, np.array([a]), RES) == -1
    assert fast.polyline_free(q0, idx, np.array([hit]), RES) == 0


def test_random_edges_agree_with_coal(world):
    spec, coal, fast, q0, idx = world
    rng = np.random.default_rng(17)
    outcomes = set()
    for _ in range(24):
        a = np.clip(q0[idx] + rng.normal(0.0, 0.25, len(idx)), spec.lower[idx], spec.upper[idx])
        b = np.clip(a + rng.normal(0.0, 0.15, len(idx)), spec.lower[idx], spec.upper[idx])
        c = _coal_free(coal, q0, idx, a, b)
        f = fast.edge_free(q0, idx, a, b, RES)
        assert not (f and not c)
        outcomes.add((f, c))
    assert (True, True) in outcomes and (False, False) in outcomes


def test_many_static_bodies_are_looked_up_in_the_grid(spec, scenes):
    """Beyond DIRECT_MAX static bodies the kernel finds them through a grid over x, y: the same
    verdicts, and no body missed (an edge ending in a cube, one starting in one, one through)."""
    from executor.bench.collision import generated_scene
    from robots.fastcollide import DIRECT_MAX

    scene = generated_scene(scenes["cubes_22"], 100, seed=2)
    coal = CollisionChecker(spec, scene, scene.initial_state({}), wall=False, moving=list(spec.arm_groups))
    fast = FastChecker(coal)
    assert len(scene.objects) > DIRECT_MAX and fast.items.shape[0] > fast.cells[0]  # cubes in the grid
    q0 = spec.configuration("cubes_5_2")
    for side, seed in (("left", 1), ("right", 2), ("left", 7)):
        idx = spec.indices(f"{side}_arm")
        a, d, t = _into_collision(spec, coal, q0, idx, seed)
        hit, before = a + t * d, a + (t - 2e-4) * d
        assert fast.edge_free(q0, idx, a, before, RES) and not fast.edge_free(q0, idx, a, hit, RES)
        assert not fast.edge_free(q0, idx, hit, a, RES)
    rng = np.random.default_rng(23)
    idx = np.concatenate([spec.indices("left_arm"), spec.indices("right_arm")])
    outcomes = set()
    for _ in range(16):
        a = np.clip(q0[idx] + rng.normal(0.0, 0.3, len(idx)), spec.lower[idx], spec.upper[idx])
        b = np.clip(a + rng.normal(0.0, 0.2, len(idx)), spec.lower[idx], spec.upper[idx])
        c, f = _coal_free(coal, q0, idx, a, b), fast.edge_free(q0, idx, a, b, RES)
        assert not (f and not c)
        outcomes.add((f, c))
    assert (True, True) in outcomes and (False, False) in outcomes


def test_prismatic_fingers_close_onto_a_cube_where_coal_says(scenes):
    """The Panda's fingers slide (prismatic joints): an edge that closes the open hand around a
    cube is free until the fingers reach the cube's faces, as coal finds, and not after."""
    from robots.grasping import hand_grasp_poses
    from robots.ik import IKSolver
    from robots.scene import load_scene
    from robots.spec import load_robot

    panda = load_robot("panda_dual")
    scene = load_scene(Path(__file__).resolve().parent.parent / "tasks/scenes/panda/cubes.yaml")
    cube = scene.objects["cube_l1"]
    q0 = panda.configuration(scene.start)
    hand = panda.indices(panda.arm("left").hand)
    q0[hand] = panda.open_hand("left")
    arm = panda.indices("left_arm")
    ik = IKSolver(panda, "left")
    for grasp in hand_grasp_poses(panda, cube):
        sol = ik.solve(q0, grasp.to_se3()).best
        if sol is not None:
            q0[arm] = sol
            break
    coal = CollisionChecker(panda, scene, scene.initial_state({}), wall=False, moving=list(panda.arm_groups))
    fast = FastChecker(coal)
    assert coal.is_free(q0) and fast.is_free(q0)  # open around the cube
    open_, closed = q0[hand].copy(), np.zeros(len(hand))
    lo, hi = 0.0, 1.0  # the first fraction of the closing at which coal finds the fingers in the cube
    q = q0.copy()
    while hi - lo > 1e-4:
        mid = 0.5 * (lo + hi)
        q[hand] = open_ + mid * (closed - open_)
        lo, hi = (mid, hi) if coal.is_free(q) else (lo, mid)
    assert 0.03 < hi < 0.9  # the fingers meet the cube on the way
    res = 0.0005  # [m]: the finger joints are prismatic
    assert fast.edge_free(q0, hand, open_, open_ + (hi - 0.02) * (closed - open_), res)
    assert not fast.edge_free(q0, hand, open_, open_ + (hi + 0.02) * (closed - open_), res)
    assert not fast.edge_free(q0, hand, open_ + (hi + 0.02) * (closed - open_), open_, res)


def test_the_states_counted_are_the_states_checked(world):
    """polyline_free checks P[0] once, then each edge's states but its start (the end of the
    edge before: each vertex once); a still arm in collision ends an edge after one count."""
    spec, coal, fast, q0, idx = world
    a = q0[idx]
    d = np.zeros(len(idx))
    d[1] = -1.0
    P = np.array([a, a + 0.05 * d, a + 0.13 * d])
    n0 = fast.n_checks
    assert fast.polyline_free(q0, idx, P, RES) == -1
    assert fast.n_checks - n0 == 1 + math.ceil(0.05 / RES) + math.ceil(0.08 / RES)
    dense = a + np.outer(np.linspace(0.0, 0.1, 40), d)  # a trajectory's samples, closer than the resolution: each one state
    n0 = fast.n_checks
    assert fast.polyline_free(q0, idx, dense, RES) == -1 and fast.n_checks - n0 == 40
    right = spec.indices("right_arm")
    _, dr, t = _into_collision(spec, coal, q0, right, seed=5)
    bad = q0.copy()
    bad[right] = q0[right] + t * dr
    n0 = fast.n_checks
    assert not fast.edge_free(bad, idx, a, a + 0.1 * d, RES) and fast.n_checks - n0 == 1
    n0 = fast.n_checks
    assert not fast.edge_free(bad, idx, a, a + 0.1 * d, RES) and fast.n_checks - n0 == 1  # the set-up's verdict, kept


def test_a_polyline_whose_first_edge_collides_inside_says_1(world):
    spec, coal, fast, q0, idx = world
    a, b = _through(spec, coal, q0, idx)
    assert fast.polyline_free(q0, idx, np.array([a, b, a]), RES) == 1
