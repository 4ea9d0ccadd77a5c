"""The simulator stops a colliding motion and leaves the world as it was."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from executor.simulator import execute
from executor.world import World
from planners.timing import time_parameterize
from robots.ik import IKSolver


def test_collision_stops_and_world_unchanged(spec, scenes):
    scene = scenes["table_carafe"]
    world = World(spec, scene, spec.configuration(scene.start))
    idx = spec.indices("right_arm")
    ik = IKSolver(spec, "right")
    low = ik.solve(world.q, pin.SE3(np.diag([1.0, -1.0, -1.0]), np.array([0.6, -0.3, 0.70]))).best  # into the table
    path = np.array([world.q[idx], low])
    traj = time_parameterize(path, tuple(spec.joint_names[i] for i in idx), spec.velocity[idx], spec.acceleration[idx], spec.jerk[idx])
    before_q, before_state = world.q.copy(), world.state.copy()
    ex = execute(world, traj, math.radians(1.0))
    assert not ex.ok
    assert ex.collisions and any("obstacle:table" in (c["a"], c["b"]) for c in ex.collisions)
    assert 0 < ex.collisions[0]["t_s"] < traj.duration
    np.testing.assert_array_equal(world.q, before_q)
    assert world.state == before_state


def test_clean_motion_moves_the_world(spec, scenes):
    scene = scenes["table_carafe"]
    world = World(spec, scene, spec.configuration(scene.start))
    idx = spec.indices("right_arm")
    goal = world.q[idx] + np.radians(5.0)
    traj = time_parameterize(
        np.array([world.q[idx], goal]), tuple(spec.joint_names[i] for i in idx), spec.velocity[idx], spec.acceleration[idx], spec.jerk[idx]
    )
    ex = execute(world, traj, math.radians(1.0), record=True)
    assert ex.ok and ex.duration_s == traj.duration and ex.frames
    np.testing.assert_allclose(world.q[idx], goal)


def test_limit_violation_is_refused(spec, scenes):
    scene = scenes["table_carafe"]
    world = World(spec, scene, spec.configuration(scene.start))
    idx = spec.indices("right_arm")
    goal = world.q[idx].copy()
    goal[5] = spec.upper[idx][5] + 0.3  # joint 6 beyond its limit
    traj = time_parameterize(
        np.array([world.q[idx], goal]), tuple(spec.joint_names[i] for i in idx), spec.velocity[idx], spec.acceleration[idx], spec.jerk[idx]
    )
    before = world.q.copy()
    ex = execute(world, traj, math.radians(1.0))
    assert not ex.ok and any("outside" in p for p in ex.problems)
    np.testing.assert_array_equal(world.q, before)


def test_limits_are_judged_from_positions_not_the_velocity_fields(spec, scenes):
    """Issue 10.20: 20 deg in 20 ms with zeroed velocity and acceleration fields is refused."""
    from planners.trajectory import Trajectory

    scene = scenes["table_carafe"]
    world = World(spec, scene, spec.configuration(scene.start))
    idx = spec.indices("right_arm")
    names = tuple(spec.joint_names[i] for i in idx)
    start = world.q[idx].copy()
    goal = start.copy()
    goal[0] += np.radians(20.0)
    positions = np.array([start, (start + goal) / 2, goal])
    zeros = np.zeros_like(positions)
    liar = Trajectory(names, np.array([0.0, 0.01, 0.02]), positions, zeros, zeros.copy(), 0.01)
    before = world.q.copy()
    ex = execute(world, liar, math.radians(1.0))
    assert not ex.ok
    assert any(f"{names[0]}: velocity" in p for p in ex.problems), ex.problems
    assert any("acceleration" in p for p in ex.problems) and any("jerk" in p for p in ex.problems)
    np.testing.assert_array_equal(world.q, before)
