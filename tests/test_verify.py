"""planners/verify.py: the checks that trust only positions and times (issue 20.19: written
against the mutants mutmut found surviving -- exact values where a formula could be off by a
factor, the boundaries where < and <= differ, the messages users read)."""

from __future__ import annotations

import numpy as np
import pytest

from planners.verify import at_rest_around, derivatives, limit_violations


def test_divided_differences_are_exact_on_a_cubic():
    """p(t) = t^3 at a 0.1 s period: v, a, j of the divided differences are the derivative's
    averages -- a = 6 t at the middle sample, j = 6 everywhere, exactly."""
    t = np.arange(6) * 0.1
    p = (t**3)[:, None]
    v, a, j = derivatives(t, p)
    assert v.shape == (5, 1) and a.shape == (4, 1) and j.shape == (3, 1)
    np.testing.assert_allclose(v[:, 0], np.diff(t**3) / 0.1)
    np.testing.assert_allclose(a[:, 0], 6 * t[1:-1], atol=1e-12)
    np.testing.assert_allclose(j[:, 0], 6.0, rtol=1e-9)


def test_two_samples_give_a_velocity_and_one_gives_nothing():
    v, a, j = derivatives(np.array([0.0, 0.5]), np.array([[0.0, 1.0], [1.0, 1.0]]))
    np.testing.assert_allclose(v, [[2.0, 0.0]])
    assert a.shape == (0, 2) and j.shape == (0, 2)
    v, a, j = derivatives(np.array([0.0]), np.array([[0.0, 1.0]]))
    assert v.shape == a.shape == j.shape == (0, 2)


def test_integer_samples_are_read_as_numbers():
    v, a, _ = derivatives([0, 1, 2], [[0], [1], [4]])
    np.testing.assert_allclose(v[:, 0], [1.0, 3.0])
    np.testing.assert_allclose(a[:, 0], [2.0])
    t, p = at_rest_around([0, 1], [[0], [3]], n=2)
    np.testing.assert_allclose(t, [-2.0, -1.0, 0.0, 1.0, 2.0, 3.0])
    assert p.dtype == float


def test_the_robot_stands_still_around_a_motion():
    t, p = at_rest_around(np.array([1.0, 1.2, 1.4]), np.array([[0.0], [0.5], [1.0]]), n=3)
    np.testing.assert_allclose(t, [0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0])
    np.testing.assert_allclose(p[:, 0], [0, 0, 0, 0, 0.5, 1.0, 1.0, 1.0, 1.0])
    t, _ = at_rest_around(np.array([2.0]), np.array([[0.0]]), n=2)  # one sample: the default period
    np.testing.assert_allclose(t, [1.98, 1.99, 2.0, 2.01, 2.02])


def test_times_that_stand_still_or_go_back_are_said_with_where():
    assert limit_violations([0.0, 0.1, 0.1], np.zeros((3, 1)), ("j",), [1.0], [1.0], [1.0]) == [
        "times do not increase at sample 2 (t = 0.1000 s)"
    ]
    assert limit_violations([0.0, -0.1], np.zeros((2, 1)), ("j",), [1.0], [1.0], [1.0]) == [
        "times do not increase at sample 1 (t = -0.1000 s)"
    ]
    assert limit_violations([0.0, 0.1, 0.2], np.zeros((3, 1)), ("j",), [1.0], [1.0], [1.0]) == []


def test_positions_that_are_not_finite():
    p = np.zeros((3, 1))
    p[1, 0] = np.nan
    assert limit_violations([0.0, 0.1, 0.2], p, ("j",), [1.0], [1.0], [1.0]) == ["positions are not finite (NaN or infinity)"]


@pytest.mark.parametrize("from_rest", [True, False])
def test_a_limit_kept_to_its_tolerance_is_kept_and_one_beyond_it_is_said(from_rest):
    """A steady 1 rad/s at a 1 rad/s limit passes; 1.001 rad/s does not, named with its joint
    and time; standing still before and after turns the start into an acceleration."""
    t = np.arange(11) * 0.1
    for speed, ok in ((1.0, True), (1.001, False)):
        p = np.stack([speed * t, np.zeros_like(t)], axis=1)
        out = limit_violations(t, p, ("a", "b"), [1.0, 1.0], [1e9, 1e9], [1e12, 1e12], from_rest=from_rest)
        assert (out == []) == ok, out
        if not ok:
            assert out[0].startswith("a: velocity 1.0010 > 1.0000 rad/s near t = ")
    slow = np.stack([0.5 * t, np.zeros_like(t)], axis=1)
    out = limit_violations(t, slow, ("a", "b"), [1.0, 1.0], [1.0, 1.0], [1e12, 1e12], from_rest=from_rest)
    assert (out != []) == from_rest  # from rest, 0.5 rad/s in one period is 5 rad/s^2
    if from_rest:
        assert out[0].startswith("a: acceleration ") and "rad/s^2" in out[0]


def test_each_kind_is_named_with_its_unit():
    """Velocity, acceleration, jerk: each message ends with its unit and where (and a motion of
    four samples still has its one jerk value checked)."""
    t = np.arange(4) * 0.1
    p = np.array([[0.0], [0.0], [0.0], [0.002]])  # a jump of jerk only, at the end: 2 rad/s^3
    out = limit_violations(t, p, ("a",), [10.0], [10.0], [1.0], from_rest=False)
    assert len(out) == 1 and out[0].startswith("a: jerk ") and out[0].split(" rad/s^3 near t = ")[1] == "0.000 s", out
    out = limit_violations(t, np.array([[0.0], [0.0], [0.01], [0.02]]), ("a",), [10.0], [0.5], [1e9], from_rest=False)
    assert out and out[0].startswith("a: acceleration ") and " rad/s^2 near t = " in out[0] and "XX" not in out[0], out
    out = limit_violations(t, np.array([[0.0], [0.1], [0.2], [0.3]]), ("a",), [0.5], [1e9], [1e12], from_rest=False)
    assert out and out[0].startswith("a: velocity 1.0000 > 0.5000 rad/s near t = "), out
