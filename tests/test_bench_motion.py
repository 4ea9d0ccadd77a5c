"""bimanual bench motion: the rest-to-rest lower bound, and that no motion beats it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from executor.cli import main
from planners.timing import rest_to_rest_s


def test_rest_to_rest_lower_bound():
    v, a = np.array([1.0, 1.0]), np.array([2.0, 2.0])
    # trapezoid: 2 rad at 1 rad/s, 2 rad/s^2 -> 2/1 + 1/2 = 2.5 s; triangle: 0.25 rad -> 2*sqrt(0.25/2)
    assert rest_to_rest_s(np.array([2.0, 0.0]), v, a) == pytest.approx(2.5)
    assert rest_to_rest_s(np.array([0.25, -0.1]), v, a) == pytest.approx(2 * np.sqrt(0.125))
    assert rest_to_rest_s(np.zeros(2), v, a) == 0.0


def test_no_task_moves_faster_than_its_lower_bound(tmp_path):
    out = tmp_path / "m.json"
    assert main(["bench", "motion", "--tasks", "crossing", "--json", str(out)]) == 0
    f = json.loads(out.read_text())
    assert f["crossing.lower_bound_s"] > 0
    for timing in ("segments", "continuous"):
        assert f[f"crossing.{timing}.ratio"] >= 1.0
        assert f[f"all.{timing}.ratio"] == pytest.approx(f[f"crossing.{timing}.ratio"])
    # blending the corners never makes this task slower, and stays within its bound
    assert f["crossing.continuous.motion_s"] < f["crossing.segments.motion_s"]
    assert 0.0 <= f["crossing.continuous.max_deviation_rad"] <= 0.15
    # one search per motion, as before the default of three: never shorter
    one = tmp_path / "one.json"
    assert main(["bench", "motion", "--tasks", "crossing", "--searches", "1", "--json", str(one)]) == 0
    assert f["crossing.continuous.motion_s"] <= json.loads(one.read_text())["crossing.continuous.motion_s"]
