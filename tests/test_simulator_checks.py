"""The kinematic simulator's checks (executor/simulator.py), each on a motion built to pass or
fail exactly there: where the motion starts, when it collides (and what), the execution
padding, allowed contacts, no virtual wall, joint limits, the closed chain's tolerance and
its largest error over the samples."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from executor.simulator import CHAIN_TOLERANCE, KinematicSimulator, chain_broken, chain_errors, execute
from executor.world import World
from planners.motion import EXECUTION_PADDING_SHARE
from planners.smoothing import segment_states
from planners.timing import time_parameterize
from planners.trajectory import Trajectory
from robots.collision import CollisionChecker
from robots.ik import IKSolver
from robots.kinematics import Kinematics
from robots.world import Attachment, Pose

RES = math.radians(1.0)


def _timed(spec, idx, *points):
    names = tuple(spec.joint_names[i] for i in idx)
    return time_parameterize(np.array(points), names, spec.velocity[idx], spec.acceleration[idx], spec.jerk[idx])


def _slowed(traj: Trajectory, f: float) -> Trajectory:
    """The same path f times slower (times no longer round numbers; every limit still met)."""
    return replace(traj, times=traj.times * f, velocities=traj.velocities / f, accelerations=traj.accelerations / f**2)


@pytest.fixture
def table(spec, scenes):
    scene = scenes["table_carafe"]
    world = World(spec, scene, spec.configuration(scene.start))
    idx = spec.indices("right_arm")
    low = IKSolver(spec, "right").solve(world.q, pin.SE3(np.diag([1.0, -1.0, -1.0]), np.array([0.6, -0.3, 0.70]))).best  # into the table
    return world, idx, low


def test_a_motion_that_starts_elsewhere_is_refused(spec, table):
    world, idx, _ = table
    before = world.q.copy()
    ex = execute(world, _timed(spec, idx, world.q[idx] + 0.01, world.q[idx] + 0.02), RES)
    assert ex.ok is False and ex.problems == ["trajectory starts 0.573 deg away from the robot's configuration"]
    np.testing.assert_array_equal(world.q, before)
    assert execute(world, _timed(spec, idx, world.q[idx] + 5e-7, world.q[idx] + 0.02), RES).ok  # within 1e-6 rad: the same
    world.q[idx[0]] = 0.0
    edge = world.q[idx].copy()
    edge[0] = 1e-6  # exactly 1e-6 rad away still counts as the same
    assert execute(world, _timed(spec, idx, edge, edge + 0.02), RES).ok


def test_a_collision_stops_the_motion_at_its_exact_time_and_names_the_pair(spec, table):
    world, idx, low = table
    traj = _slowed(_timed(spec, idx, world.q[idx], low), 1.0123457)
    ex = execute(world, traj, RES, record=True)
    assert ex.ok is False and not ex.frames
    k = int(np.flatnonzero(traj.times == ex.duration_s)[0])  # stopped at a sample's own time
    t = float(traj.times[k])
    assert {c["t_s"] for c in ex.collisions} == {round(t, 4)} and round(t, 4) != round(t, 5)
    assert any("obstacle:table" in (c["a"], c["b"]) for c in ex.collisions)
    # every state before it, at the resolution, is free; the segment into sample k is not
    checker = CollisionChecker(spec, world.scene, world.state, wall=False, padding=spec.padding_m * EXECUTION_PADDING_SHARE)
    q = world.q.copy()

    def free(a, b):
        for s in segment_states(a, b, RES):
            q[idx] = s
            if not checker.is_free(q):
                return False
        return True

    assert all(free(traj.positions[m - 1], traj.positions[m]) for m in range(1, k))
    assert not free(traj.positions[k - 1], traj.positions[k])


def test_a_motion_that_starts_in_collision_is_stopped_at_once(spec, table):
    world, idx, low = table
    world.q[idx] = low
    ex = execute(world, _timed(spec, idx, low, world.q[idx] + np.r_[0.0, 0.3, 0, 0, 0, 0, 0]), RES)
    assert ex.ok is False and ex.duration_s == 0.0 and ex.collisions[0]["t_s"] == 0.0


def test_the_execution_padding_is_the_planning_padding_times_its_share(spec, table):
    """A motion ending closer to the table than the planning padding but not the execution
    padding runs; one closer than the execution padding is stopped."""
    world, idx, low = table
    full = CollisionChecker(spec, world.scene, world.state, wall=False)
    share = CollisionChecker(spec, world.scene, world.state, wall=False, padding=spec.padding_m * EXECUTION_PADDING_SHARE)
    q = world.q.copy()

    def first(checker):  # the first fraction of the way to `low` at which the checker finds a collision
        lo, hi = 0.0, 1.0
        while hi - lo > 1e-5:
            mid = 0.5 * (lo + hi)
            q[idx] = world.q[idx] + mid * (low - world.q[idx])
            lo, hi = (mid, hi) if checker.is_free(q) else (lo, mid)
        return hi

    a, b = first(full), first(share)
    assert a < b  # the planning padding meets the table first
    between = world.q[idx] + 0.5 * (a + b) * (low - world.q[idx])
    assert execute(World(spec, world.scene, world.q), _timed(spec, idx, world.q[idx], between), RES).ok
    beyond = world.q[idx] + (b + 0.002) * (low - world.q[idx])
    assert not execute(World(spec, world.scene, world.q), _timed(spec, idx, world.q[idx], beyond), RES).ok


def test_allowed_contacts_and_no_wall(spec, scenes):
    """crossing_5_5 rests both fingers on the cubes: a motion out of it runs only with those
    contacts allowed; an arm reaching past the virtual wall's plane runs (the wall is a
    planning device, not a thing)."""
    scene = scenes["crossing"]
    q0 = spec.configuration("crossing_5_5")
    idx = np.concatenate([spec.indices("left_arm"), spec.indices("right_arm")])
    up = q0[idx] + np.radians(np.r_[0, 0, 0, 4, 0, 0, 0, 0, 0, 0, 4, 0, 0, 0])  # both elbows bend 4 deg
    touching = (("cube_left", "left"), ("cube_right", "right"))
    assert not execute(World(spec, scene, q0), _timed(spec, idx, q0[idx], up), RES).ok
    assert execute(World(spec, scene, q0), _timed(spec, idx, q0[idx], up), RES, allowed=touching).ok
    sim = KinematicSimulator(RES, record=True)
    ex = sim.execute(World(spec, scene, q0), _timed(spec, idx, q0[idx], up), touching, 2.5)
    assert ex.ok and ex.frames and ex.frames[0]["t_s"] == 2.5 and ex.frames[-1]["t_s"] == round(2.5 + ex.duration_s, 4)
    assert not KinematicSimulator(RES).execute(World(spec, scene, q0), _timed(spec, idx, q0[idx], up), (), 0.0).ok
    assert execute(World(spec, scene, q0), _timed(spec, idx, q0[idx], up), RES, allowed=touching).frames == []  # frames only when asked

    # the left hand past the wall's plane (y < 0), in free space above the table, in a scene whose wall stands
    scene = scenes["cubes_22"]
    assert scene.wall.enabled
    start = spec.configuration("cubes_5_2")
    left = spec.indices("left_arm")
    tcp = Kinematics.shared(spec).tcp_pose(start, "left")  # moved sideways to y = -0.06, as it stands
    past = IKSolver(spec, "left").solve(start, pin.SE3(tcp.rotation, np.array([tcp.translation[0], -0.06, tcp.translation[2]]))).best
    assert past is not None
    q = start.copy()
    q[left] = past
    walled = CollisionChecker(spec, scene, scene.initial_state({}), wall=True)
    assert not walled.is_free(q)  # planning would refuse it ...
    ran = execute(World(spec, scene, start), _timed(spec, left, start[left], past), RES, record=True)
    assert ran.ok and ran.frames[0]["t_s"] == 0.0  # ... the simulator runs it; frames from t = 0 unless told
    assert KinematicSimulator(RES).execute(World(spec, scene, start), _timed(spec, left, start[left], past), (), 0.0).frames == []


def test_joint_limits_at_every_sample_named_in_one_message(spec, table):
    world, idx, _ = table
    goal = world.q[idx].copy()
    for j in (5, 6):  # both cross their upper limits at 80 % of the way: at the same sample
        goal[j] = world.q[idx][j] + (spec.upper[idx][j] - world.q[idx][j]) / 0.8
    ex = execute(world, _timed(spec, idx, world.q[idx], goal), RES)
    bad = [p for p in ex.problems if "outside" in p]
    assert ex.ok is False and len(bad) == 1 and bad[0].count("outside") == 2 and "; right_arm_7 = " in bad[0]


def test_the_closed_chain_holds_within_1_mm_and_half_a_degree():
    assert (0.001, math.radians(0.5)) == CHAIN_TOLERANCE
    assert chain_broken(0.0, 0.0, 0.0) is None
    assert chain_broken(0.0009, math.radians(0.49), 1.0) is None
    assert chain_broken(0.0, 0.002, 1.0) is None  # 0.11 deg and no offset: holds (radians are not metres)
    assert chain_broken(0.001, math.radians(0.5), 1.0) is None  # on the tolerance: holds
    assert "12.30 mm and 0.00 deg" in chain_broken(0.0123, 0.0, 0.0)
    assert chain_broken(0.0011, 0.0, 1.25) == (
        "t = 1.250 s: the closed chain breaks: the hands' relative pose is off by 1.10 mm and 0.00 deg (at most 1 mm and 0.5 deg)"
    )
    assert chain_broken(0.002, 0.0, 0.0).endswith("2.00 mm and 0.00 deg (at most 1 mm and 0.5 deg)")  # 2 mm: under 0.5 "deg" in radians
    assert "0.00 mm and 0.60 deg" in chain_broken(0.0, math.radians(0.6), 0.0)


class _Kin:
    """Kinematics whose right TCP stands at x = q[i] turned about z by q[j], the left at the origin."""

    def __init__(self, i, j):
        self.i, self.j = i, j

    def tcp_pose(self, q, side):
        if side == "left":
            return pin.SE3.Identity()
        return pin.SE3(pin.utils.rotate("z", float(q[self.j])), np.array([float(q[self.i]), 0.0, 0.0]))


def _chain(spec, scenes, samples, objects=("cube_left", "cube_left")):
    scene = scenes["crossing"]
    world = World(spec, scene, spec.configuration("cubes_5_2"))
    for side, obj in zip(("left", "right"), objects, strict=True):
        if obj:
            world.state.attachments[side] = Attachment(obj, side, Pose.from_xyz_yaw(0.0, 0.0, 0.0, 0.0))
    names = ("right_arm_1", "right_arm_2")
    i, j = (spec.joint_index(n) for n in names)
    P = np.array(samples, float)
    traj = Trajectory(names, np.arange(len(P)) * 0.5, P, np.zeros_like(P), np.zeros_like(P), 0.01)
    return chain_errors(world, traj, _Kin(i, j))


def test_the_chain_error_is_the_worst_sample_by_its_share_of_each_tolerance(spec, scenes):
    err = lambda got: tuple(round(v, 9) for v in got)  # noqa: E731
    assert _chain(spec, scenes, [[0.0, 0.0]], ("cube_left", "cube_right")) is None  # two objects: no chain
    assert _chain(spec, scenes, [[0.0, 0.0]], ("cube_left", None)) is None
    assert err(_chain(spec, scenes, [[0.0, 0.0], [0.0, 0.0]])) == (0.0, 0.0, 0.0)
    assert err(_chain(spec, scenes, [[0.0, 0.0], [0.0008, 0.0], [0.0, 0.0061]])) == (0.0008, 0.0, 0.5)  # 80 % beats 70 %
    assert err(_chain(spec, scenes, [[0.0003, 0.0], [0.0, 0.0040]])) == (0.0, 0.004, 0.5)  # 46 % beats 30 %
    assert err(_chain(spec, scenes, [[0.0, 0.0050], [-0.0004, 0.0]])) == (0.0, 0.005, 0.0)
    assert err(_chain(spec, scenes, [[0.0, 0.0044], [0.0008, 0.0]])) == (0.0008, 0.0, 0.5)  # 80 % beats 50 %
    assert err(_chain(spec, scenes, [[0.0, 0.0], [0.0005, 0.001], [0.0005, -0.001]])) == (0.0005, 0.001, 0.5)  # the first of equals


def test_a_two_hand_hold_reports_its_chain_error(spec, scenes):
    scene = scenes["crossing"]
    q = spec.configuration("cubes_5_2")
    world = World(spec, scene, q)
    kin = Kinematics.shared(spec)
    obj = kin.tcp_pose(q, "left")
    for side in ("left", "right"):
        world.state.attachments[side] = Attachment("cube_left", side, Pose.from_se3(kin.tcp_pose(q, side).actInv(obj)))
    idx = spec.indices("left_arm")
    ex = execute(world, Trajectory.hold(tuple(spec.joint_names[i] for i in idx), q[idx], 0.01), RES)
    assert ex.ok and ex.problems == [] and len(ex.chain_error) == 2 and max(ex.chain_error) < 1e-9
    # the right hand's grip 5 mm off and the left arm beyond a limit: both problems are reported
    a = world.state.attachments["right"]
    world.state.attachments["right"] = Attachment(a.object, "right", Pose.from_se3(a.tcp_T_object.to_se3() * pin.SE3(np.eye(3), np.array([0.005, 0, 0]))))
    world.q[idx[5]] = spec.upper[idx[5]] + 0.01
    ex = execute(world, Trajectory.hold(tuple(spec.joint_names[i] for i in idx), world.q[idx], 0.01), RES)
    assert ex.ok is False and len(ex.problems) == 2 and "outside" in ex.problems[0] and "closed chain breaks" in ex.problems[1]
