"""Continuous timing (planners/blend.py): limits, ends at rest, bounded deviation, shrinking."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.blend import MAX_DEVIATION_RAD, time_continuous
from planners.motion import _distance_to_path
from planners.timing import time_parameterize
from planners.verify import limit_violations

V, A, J = np.full(7, 1.57), np.full(7, 3.14), np.full(7, 31.4)
NAMES = tuple(f"j{i}" for i in range(7))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), k=st.integers(2, 8), scale=st.floats(0.02, 1.5))
def test_random_paths_keep_every_limit_and_end_at_rest_on_the_path(seed, k, scale):
    rng = np.random.default_rng(seed)
    path = np.cumsum(rng.normal(0.0, scale, (k, 7)), axis=0)
    v, a, j = V * rng.uniform(0.3, 1.0, 7), A * rng.uniform(0.3, 1.0, 7), J * rng.uniform(0.3, 1.0, 7)
    traj, stats = time_continuous(path, NAMES, v, a, j, 0.01)
    assert limit_violations(traj.times, traj.positions, NAMES, v, a, j) == []  # from positions alone, at rest around
    np.testing.assert_array_equal(traj.positions[0], path[0])
    np.testing.assert_array_equal(traj.positions[-1], path[-1])
    assert not traj.velocities[0].any() and not traj.velocities[-1].any()
    dev = max(_distance_to_path(p, path) for p in traj.positions)
    assert dev <= MAX_DEVIATION_RAD + 1e-9
    assert stats.max_deviation_rad <= MAX_DEVIATION_RAD
    assert stats.corners == k - 2 and 0 <= stats.stops <= stats.corners


def test_same_path_same_trajectory():
    path = np.cumsum(np.random.default_rng(4).normal(0.0, 0.6, (6, 7)), axis=0)
    a, _ = time_continuous(path, NAMES, V, A, J, 0.01)
    b, _ = time_continuous(path.copy(), NAMES, V, A, J, 0.01)
    np.testing.assert_array_equal(a.times, b.times)
    np.testing.assert_array_equal(a.positions, b.positions)


def test_straight_path_is_the_rest_to_rest_segment():
    path = np.array([np.zeros(7), np.linspace(0.2, 1.0, 7)])
    c, stats = time_continuous(path, NAMES, V, A, J, 0.01)
    s = time_parameterize(path, NAMES, V, A, J)
    assert abs(c.duration - s.duration) < 1e-6
    assert stats.corners == 0 and stats.max_deviation_rad == 0.0


def test_corners_blended_save_time():
    rng = np.random.default_rng(1)
    total_c = total_s = 0.0
    for _ in range(20):
        path = np.cumsum(rng.normal(0.0, 0.5, (5, 7)), axis=0)
        total_c += time_continuous(path, NAMES, V, A, J, 0.01)[0].duration
        total_s += time_parameterize(path, NAMES, V, A, J).duration
    assert total_c < 0.95 * total_s


def test_a_blend_that_would_collide_is_shrunk_down_to_a_stop():
    """An obstacle inside the corner: the blend cutting it is refused, slower and smaller ones tried."""
    names, v, a, j = ("x", "y"), np.full(2, 1.0), np.full(2, 2.0), np.full(2, 20.0)
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    free, _ = time_continuous(path, names, v, a, j, 0.01)
    cut = min(np.linalg.norm(free.positions - [1.0, 0.0], axis=1))
    assert cut > 0.01  # without the obstacle the motion does cut the corner

    # a small obstacle where the full-speed blend passes (off the path): a slower, smaller blend goes by it
    k = int(np.argmin(np.linalg.norm(free.positions - [1.0, 0.0], axis=1)))
    centre = free.positions[k]
    radius = 0.5 * min(centre[1], 1.0 - centre[0])
    disc = lambda q: np.linalg.norm(q - centre) > radius  # noqa: E731
    traj, stats = time_continuous(path, names, v, a, j, 0.01, is_valid=disc, resolution_rad=0.002)
    assert all(disc(p) for p in traj.positions)
    assert stats.shrunk == 1 and stats.stops == 0
    assert free.duration <= traj.duration < time_parameterize(path, names, v, a, j).duration

    # everything off the path near the corner blocked: no blend fits, the arm stops there
    def corner_only(q):
        return abs(q[1]) < 1e-9 or abs(q[0] - 1.0) < 1e-9 or not (q[0] > 0.5 and q[1] < 0.5)

    traj, stats = time_continuous(path, names, v, a, j, 0.01, is_valid=corner_only, resolution_rad=0.002)
    assert all(corner_only(p) for p in traj.positions)
    assert stats.shrunk == 1 and stats.stops == 1
    assert abs(traj.duration - time_parameterize(path, names, v, a, j).duration) < 1e-6  # the segments timing exactly


def test_pieces_sampled_at_once_equal_sampled_one_by_one():
    """A blend's and a straight piece's ``sample(ts)`` give what ``at_time`` gives at each t
    (the trajectory is assembled from the former)."""
    import ruckig

    from planners.blend import _axis_limits, _Blend, _Straight

    rng = np.random.default_rng(4)
    for _ in range(20):
        blend = _Blend(
            rng.normal(size=7), rng.normal(size=7), rng.normal(size=7), float(rng.uniform(0.05, 0.5)), float(rng.uniform(0.01, 0.5))
        )
        a, b = rng.normal(size=7), rng.normal(size=7)
        e = (b - a) / np.linalg.norm(b - a)
        straight = _Straight(ruckig.Ruckig(1), a, b, 0.0, 0.0, _axis_limits(e, V, A, J))
        for piece in (blend, straight):
            ts = np.linspace(0.0, piece.duration, 37)
            one = [piece.at_time(float(t)) for t in ts]
            many = piece.sample(ts)
            for k in range(3):
                np.testing.assert_allclose(many[k], np.array([o[k] for o in one]), rtol=0, atol=1e-12)


def test_duration_alone_and_one_call_check_give_the_same_timing():
    """``continuous_duration`` is the duration ``time_continuous`` gives, to the last bit; a
    ``polyline_free`` check (the fast core's one call) times exactly as the state check does."""
    from planners.blend import continuous_duration
    from planners.smoothing import segment_states

    rng = np.random.default_rng(7)
    for _ in range(10):
        path = np.cumsum(rng.normal(0.0, 0.4, (5, 7)), axis=0)
        assert continuous_duration(path, V, A, J, 0.01) == time_continuous(path, NAMES, V, A, J, 0.01)[0].duration
    names, v, a, j = ("x", "y"), np.full(2, 1.0), np.full(2, 2.0), np.full(2, 20.0)
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    disc = lambda q: np.linalg.norm(q - [0.9, 0.08]) > 0.05  # noqa: E731  (where the fast blend cuts the corner)

    def polyline(P):
        return disc(P[0]) and all(disc(s) for k in range(1, len(P)) for s in segment_states(P[k - 1], P[k], 0.002))

    one, s1 = time_continuous(path, names, v, a, j, 0.01, is_valid=disc, resolution_rad=0.002)
    two, s2 = time_continuous(path, names, v, a, j, 0.01, polyline_free=polyline, resolution_rad=0.002)
    np.testing.assert_array_equal(one.positions, two.positions)
    assert s1 == s2 and s1.shrunk == 1


def test_ruckig_trajectories_sampled_as_ruckig_samples_them():
    """A Ruckig trajectory's samples at all times at once (trajectory.ruckig_samples: the straight
    pieces of continuous timing, one degree of freedom from and to a speed; the segments of
    segments timing, 7 phase-synchronised from rest to rest) are Ruckig's ``at_time`` of each,
    bit for bit: inside every phase, on the phase boundaries, at and past the end."""
    import ruckig

    from planners.trajectory import ruckig_samples

    rng = np.random.default_rng(4)
    compared = 0
    for n in (1, 7):
        otg = ruckig.Ruckig(n)
        for _ in range(150):
            vm, am, jm = rng.uniform(0.3, 2.0, n), rng.uniform(0.5, 5.0, n), rng.uniform(2.0, 50.0, n)
            inp = ruckig.InputParameter(n)
            inp.current_position, inp.target_position = [0.0] * n, list(rng.uniform(-3.0, 3.0, n))
            moving = n == 1 and rng.random() < 0.7
            inp.current_velocity = list(rng.uniform(0.0, vm) * moving) if inp.target_position[0] > 0 else [0.0] * n
            inp.target_velocity = list(rng.uniform(0.0, vm) * moving) if inp.target_position[0] > 0 else [0.0] * n
            inp.current_acceleration = inp.target_acceleration = [0.0] * n
            inp.max_velocity, inp.max_acceleration, inp.max_jerk = list(vm), list(am), list(jm)
            inp.synchronization = ruckig.Synchronization.Phase
            traj = ruckig.Trajectory(n)
            if otg.calculate(inp, traj) not in (ruckig.Result.Working, ruckig.Result.Finished):
                continue
            phases = np.concatenate([np.cumsum(p.t) for p in traj.profiles[0]])
            ts = np.concatenate([np.linspace(0.0, traj.duration, 101), phases[phases <= traj.duration], [traj.duration + 0.01]])
            expect = np.array([np.array(traj.at_time(float(t))).reshape(3, n) for t in ts])
            np.testing.assert_array_equal(ruckig_samples(traj, ts), expect)
            compared += 1
    assert compared > 250
