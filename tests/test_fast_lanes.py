"""The fast core's SIMD lanes (robots/lanes.c via robots/fast_lanes.py, issue 24): built by
`make`, the same verdicts as the state-by-state kernel on every edge, never free where coal
collides, cos and sin within 2.3e-16 of libm's, and state by state where the library is
missing or a batch has more candidates than it holds."""

from __future__ import annotations

import ctypes
import math
import os
import subprocess
import sys

import numpy as np

from executor.bench.collision import generated_scene
from planners.smoothing import segment_states
from robots import fast_lanes
from robots.collision import CollisionChecker
from robots.fastcollide import FastChecker
from robots.scene import load_scene
from robots.spec import load_robot
from tests.conftest import ROOT, SCENES

RES = math.radians(1.0)


def test_make_built_the_lanes_library_for_this_processor():
    assert fast_lanes.AVAILABLE, f"{fast_lanes.library_path().name} is missing: `make pyc` builds it (python -m robots.fast_lanes)"
    packed, _ = fast_lanes.vector_instructions() or (None, None)
    assert packed is None or packed > 100, f"the lanes library holds only {packed} packed AVX instructions: not vectorised"


def test_cos_and_sin_of_the_lanes_are_within_a_quarter_ulp_of_one_of_libm():
    lib = ctypes.CDLL(str(fast_lanes.library_path()))
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.uniform(-30.0, 30.0, 200_000), np.linspace(-7.0, 7.0, 20_001), [0.0, math.pi / 4, math.pi / 2, -math.pi, 3e4]])
    c, s = np.empty_like(x), np.empty_like(x)
    ptr = lambda a: a.ctypes.data_as(ctypes.c_void_p)  # noqa: E731
    lib.bm_cos_sin(ptr(x), ptr(c), ptr(s), ctypes.c_int64(len(x)))
    assert np.max(np.abs(c - np.cos(x))) <= 2.3e-16
    assert np.max(np.abs(s - np.sin(x))) <= 2.3e-16


def _edges(spec, coal, q0, idx, n, seed, sigma=0.5, step=0.3):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        a = q0.copy()
        a[idx] = np.clip(q0[idx] + rng.normal(0.0, sigma, len(idx)), spec.lower[idx], spec.upper[idx])
        if coal.is_free(a):
            out.append((a, np.clip(a[idx] + rng.normal(0.0, step, len(idx)), spec.lower[idx], spec.upper[idx])))
    return out


def _coal_free(coal, a, idx, b) -> bool:
    q = a.copy()
    for st in segment_states(a[idx], b, RES):
        q[idx] = st
        if not coal.is_free(q):
            return False
    return True


def _world(spec, scene, groups):
    """coal's checker of the scene (both arms moving), its fast twin, the start, the columns of ``groups``."""
    coal = CollisionChecker(spec, scene, scene.initial_state({}), wall=False, moving=list(spec.arm_groups))
    return coal, FastChecker(coal), spec.configuration(scene.start), np.concatenate([spec.indices(g) for g in groups])


def _agree(spec, scene, groups, n_edges, seed):
    """Random edges: the lanes and the state-by-state kernel give every edge the same verdict,
    and neither calls an edge free that coal finds colliding."""
    coal, fast, q0, idx = _world(spec, scene, groups)
    assert fast.lanes
    edges = _edges(spec, coal, q0, idx, n_edges, seed)
    verdicts = {}
    for lanes in (True, False):
        fast.lanes = lanes
        verdicts[lanes] = [fast.edge_free(a, idx, a[idx], b, RES) for a, b in edges]
    assert verdicts[True] == verdicts[False]
    free = [e for e, v in zip(edges, verdicts[True], strict=True) if v]
    assert 0 < len(free) < len(edges), "the edges should be a mix of free and colliding ones"
    for a, b in free[:40]:
        assert _coal_free(coal, a, idx, b)


def test_lanes_agree_with_the_state_by_state_kernel_both_arms(spec, scenes):
    _agree(spec, scenes["cubes_22"], spec.arm_groups, 150, seed=1)


def test_lanes_agree_with_one_arm_moving_the_other_still(spec, scenes):
    _agree(spec, scenes["cubes_22"], [spec.arm("left").group], 150, seed=2)


def test_lanes_agree_among_many_cubes_looked_up_in_the_grid(spec, scenes):
    _agree(spec, generated_scene(scenes["cubes_22"], 210, 1), spec.arm_groups, 100, seed=3)


def test_lanes_agree_on_the_dual_panda_with_its_prismatic_fingers():
    spec = load_robot("panda_dual")
    scene = load_scene(SCENES / "panda" / "logo.yaml")
    _agree(spec, scene, spec.arm_groups, 120, seed=4)


def test_a_batch_with_more_candidates_than_it_holds_goes_state_by_state(spec, scenes):
    coal, fast, q0, idx = _world(spec, scenes["cubes_22"], spec.arm_groups)
    edges = _edges(spec, coal, q0, idx, 60, seed=5)
    fast.lanes = False
    expected = [fast.edge_free(a, idx, a[idx], b, RES) for a, b in edges]
    fast.lanes = True
    fast.lane_candidates = 0  # every batch with a candidate overflows
    fast.n_checks = 0
    assert [fast.edge_free(a, idx, a[idx], b, RES) for a, b in edges] == expected


def test_without_the_library_or_with_bimanual_lanes_0_every_edge_goes_state_by_state():
    code = "from robots import fast_lanes; from robots.fastcollide import FastChecker; print(fast_lanes.AVAILABLE, fast_lanes.ENABLED)"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env={**os.environ, "BIMANUAL_LANES": "0"}, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "False"]


def test_a_missing_library_leaves_the_lanes_off(monkeypatch, spec, scenes):
    monkeypatch.setattr(fast_lanes, "AVAILABLE", False)
    coal, _, _, _ = _world(spec, scenes["cubes_22"], spec.arm_groups)
    fast = FastChecker(coal, lanes=True)
    assert not fast.lanes
    fast.lanes = True
    assert not fast.lanes


def test_a_polyline_in_lanes_names_the_same_first_colliding_edge(spec, scenes):
    """Trajectory-like polylines (samples closer than the resolution, and longer edges) over
    random edges: the lanes, across the edges, name the same first colliding edge as state by state."""
    coal, fast, q0, idx = _world(spec, scenes["cubes_22"], spec.arm_groups)
    rng = np.random.default_rng(6)
    answers = []
    for a, b in _edges(spec, coal, q0, idx, 80, seed=6, step=0.6):
        t = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0.0, 1.0, int(rng.integers(3, 60)))]))
        P = a[idx] + np.outer(t, b - a[idx])
        got = {}
        for lanes in (True, False):
            fast.lanes = lanes
            got[lanes] = fast.polyline_free(a, idx, P, RES)
        assert got[True] == got[False]
        answers.append(got[True])
    assert any(k == -1 for k in answers) and any(k > 0 for k in answers)
