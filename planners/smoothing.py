"""Path smoothing: vertex reduction and random shortcuts, bounded in time.

The thesis' OpenRAVE smoother joined random points of the RRT with straight lines
and took 61-76 % of the planning time (4.5, 7.1). Ours does the same job on the few
vertices RRT-Connect leaves, checks every new segment at the planning resolution,
and stops at its time budget or when shortcuts stop paying off.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

SegmentCheck = Callable[[np.ndarray, np.ndarray], bool]


def segment_states(a: np.ndarray, b: np.ndarray, resolution_rad: float) -> np.ndarray:
    """States on the segment a -> b, at most ``resolution_rad`` apart in joint space.

    The spacing is by Euclidean distance, as OMPL's discrete motion validator does, so
    these are the very states OMPL checked on its own segments (and no joint moves more
    than the resolution between two). Ordered coarse to fine (bisection order) so that
    a collision is usually met early.
    """
    steps = max(1, int(np.ceil(np.linalg.norm(b - a) / resolution_rad)))
    order = _bisection_order(steps)
    s = order[:, None] / steps
    return a + s * (b - a)


def _bisection_order(steps: int) -> np.ndarray:
    seen = np.zeros(steps + 1, bool)
    out = [steps]
    seen[steps] = seen[0] = True
    stride = steps
    while stride > 1:
        stride = max(1, stride // 2)
        for k in range(stride, steps, stride):
            if not seen[k]:
                seen[k] = True
                out.append(k)
    for k in range(1, steps):
        if not seen[k]:
            out.append(k)
    return np.array(out)


def path_length(path: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1))) if len(path) > 1 else 0.0


def reduce_vertices(path: np.ndarray, segment_free: SegmentCheck) -> np.ndarray:
    """Greedy: from each kept vertex, jump to the farthest vertex visible in a straight line."""
    if len(path) <= 2:
        return path
    out = [path[0]]
    i = 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not segment_free(path[i], path[j]):
            j -= 1
        out.append(path[j])
        i = j
    return np.array(out)


MAX_SHORTCUT_ATTEMPTS = 120
MAX_SHORTCUT_FAILS = 25
CORNER_COST_S = 0.3  # what a corner costs the timed motion [s], in the time cost of a path


def time_cost(path: np.ndarray, vmax: np.ndarray) -> float:
    """A path's motion time at full speed (the slowest joint of each segment) plus a cost per corner.

    Shortest in joint space is not fastest: a shortcut that saves a little length for two
    more corners makes the arm slower (and the slowest joint, not the Euclidean length, sets
    a segment's time).
    """
    if len(path) < 2:
        return 0.0
    return float(np.sum(np.max(np.abs(np.diff(path, axis=0)) / vmax, axis=1)) + CORNER_COST_S * (len(path) - 2))


def shortcut(
    path: np.ndarray,
    segment_free: SegmentCheck,
    rng: np.random.Generator,
    deadline: float,
    max_fails: int = MAX_SHORTCUT_FAILS,
    max_attempts: int = MAX_SHORTCUT_ATTEMPTS,
    vmax: np.ndarray | None = None,
) -> np.ndarray:
    """Random shortcuts between points anywhere on the path (not only vertices).

    A shortcut is taken when it is shorter (or, with ``vmax``, when it lowers the path's
    :func:`time_cost`) and collision-free. Bounded by attempts, so that the same seed gives the same path on any machine;
    ``deadline`` is only a safety net (when it cuts smoothing short, determinism is lost).
    """
    fails = attempts = 0
    changed = True
    while fails < max_fails and attempts < max_attempts and time.perf_counter() < deadline and len(path) > 2:
        attempts += 1
        if changed:  # the path's measures, again only once a shortcut changed it
            seg_len = np.linalg.norm(np.diff(path, axis=0), axis=1)
            cum = np.concatenate([[0.0], np.cumsum(seg_len)])
            total = cum[-1]
            cost = time_cost(path, vmax) if vmax is not None else 0.0
            changed = False
        if total <= 1e-9:
            break
        s1, s2 = np.sort(rng.uniform(0, total, 2))
        i1 = int(np.searchsorted(cum, s1, side="right")) - 1
        i2 = int(np.searchsorted(cum, s2, side="right")) - 1
        if i1 == i2:
            fails += 1
            continue
        p1 = path[i1] + (s1 - cum[i1]) / max(seg_len[i1], 1e-12) * (path[i1 + 1] - path[i1])
        p2 = path[i2] + (s2 - cum[i2]) / max(seg_len[i2], 1e-12) * (path[i2 + 1] - path[i2])
        candidate = np.vstack([path[: i1 + 1], p1[None], p2[None], path[i2 + 1 :]])
        if vmax is not None:
            worse = time_cost(candidate, vmax) >= cost - 1e-9
        else:
            worse = np.linalg.norm(p2 - p1) >= s2 - s1 - 1e-9
        if worse or not segment_free(p1, p2):
            fails += 1
            continue
        # The pieces kept of the two cut segments are checked again: their states at the
        # resolution are not the states checked on the whole segments.
        if not (segment_free(path[i1], p1) and segment_free(p2, path[i2 + 1])):
            fails += 1
            continue
        path, changed = candidate, True
        fails = 0
    return path


def smooth(path: np.ndarray, segment_free: SegmentCheck, seed: int, time_s: float, vmax: np.ndarray | None = None) -> np.ndarray:
    """Vertex reduction, then random shortcuts (by time cost with ``vmax``), then vertex reduction again."""
    deadline = time.perf_counter() + time_s
    path = reduce_vertices(path, segment_free)
    if len(path) > 2 and time.perf_counter() < deadline:
        path = shortcut(path, segment_free, np.random.default_rng(seed), deadline, vmax=vmax)
        path = reduce_vertices(path, segment_free)
    return path
