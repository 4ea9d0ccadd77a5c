"""RRT-Connect and the path smoother in one compiled call each (issue 24.3).

With the fast collision core an OMPL request still makes a Python call per edge (OMPL's
motion validator calls back into Python), and smoothing a Python loop of them: on a
one-arm request most of the time went to the calls, not to the checks. Here the search
and the smoother run where the edge kernel runs (robots/fast_edge.py, called directly):
one call for the search, one for the smoothing.

* **Search** -- RRT-Connect (Kuffner & LaValle 2000, as OMPL's ``RRTConnect``): two trees,
  from the start and from the goals (the next goal made a root whenever fewer than half
  the goal tree's states are goals, as OMPL's does: the nearest goals first); each
  iteration samples a state uniformly within the
  joint limits, extends the current tree towards it by at most ``range`` (the new edge
  checked whole, at the planning resolution), then grows the other tree towards the new
  state until it reaches it or is blocked, and swaps the trees. Nearest neighbours by a
  linear scan in the joint space's Euclidean metric (OMPL's for a real vector space).
* **Smoothing** -- what planners/smoothing.py does, in the same order: vertex reduction,
  random shortcuts between points anywhere on the path taken when collision-free and
  cheaper by ``time_cost`` (the two kept pieces of the cut segments checked again), vertex
  reduction again; bounded by attempts, not time.

The random numbers come from numba's generator seeded per call: the same seed and request
give the same path on any machine (OMPL's stream is another, so not OMPL's path).
"""

from __future__ import annotations

import math

import numpy as np

from robots import fast_edge as FE
from robots.jit import njit

CORNER_COST_S = 0.3  # planners.smoothing.CORNER_COST_S (tested equal): what a corner costs in a path's time cost


@njit(cache=True)
def _nearest(nodes, count, q):
    best, best_d = 0, math.inf
    n = q.shape[0]
    for i in range(count):
        d = 0.0
        for j in range(n):
            e = nodes[i, j] - q[j]
            d += e * e
        if d < best_d:
            best, best_d = i, d
    return best, math.sqrt(best_d)


@njit(cache=True)
def _grow(nodes, parents, count):
    """The tree's arrays with twice the room (the first ``count`` rows kept)."""
    cap = 2 * nodes.shape[0]
    n2 = np.empty((cap, nodes.shape[1]))
    p2 = np.empty(cap, dtype=np.int64)
    n2[:count] = nodes[:count]
    p2[:count] = parents[:count]
    return n2, p2


@njit(cache=True)
def _branch(nodes, parents, i):
    """Node i back to its tree's root: the rows in that order."""
    k = 0
    j = i
    while j >= 0:
        k += 1
        j = parents[j]
    out = np.empty((k, nodes.shape[1]))
    j = i
    for r in range(k):
        out[r] = nodes[j]
        j = parents[j]
    return out


@njit(cache=True)
def rrt_connect(start, goals, lower, upper, step, iterations, seed, q_full, resolution, F, N, B, PF, PN):
    """A path start -> one of ``goals`` (rows), or an empty array after ``iterations`` samples:
    (path, iterations used)."""
    np.random.seed(seed)
    n = start.shape[0]
    cap = 1024
    nodes = (np.empty((cap, n)), np.empty((cap, n)))
    parents = (np.empty(cap, dtype=np.int64), np.empty(cap, dtype=np.int64))
    na, nb = 1, 0
    ta_nodes, ta_par = nodes[0], parents[0]
    tb_nodes, tb_par = nodes[1], parents[1]
    ta_nodes[0] = start
    ta_par[0] = -1
    added = 0  # goals made roots of the goal tree so far (OMPL's rule: the next one whenever
    # fewer than half the goal tree's states are goals -- the nearest goals first)
    a_is_start = True
    q = np.empty(n)
    new = np.empty(n)
    for it in range(iterations):
        ng = nb if a_is_start else na  # the goal tree's size
        if added < goals.shape[0] and (ng == 0 or added < ng // 2):
            if a_is_start:
                if nb == tb_nodes.shape[0]:
                    tb_nodes, tb_par = _grow(tb_nodes, tb_par, nb)
                tb_nodes[nb] = goals[added]
                tb_par[nb] = -1
                nb += 1
            else:
                if na == ta_nodes.shape[0]:
                    ta_nodes, ta_par = _grow(ta_nodes, ta_par, na)
                ta_nodes[na] = goals[added]
                ta_par[na] = -1
                na += 1
            added += 1
        for j in range(n):
            q[j] = lower[j] + np.random.random() * (upper[j] - lower[j])
        # extend tree a towards the sample
        i, d = _nearest(ta_nodes, na, q)
        s = 1.0 if d <= step else step / d
        for j in range(n):
            new[j] = ta_nodes[i, j] + s * (q[j] - ta_nodes[i, j])
        if not FE.edge_free(ta_nodes[i], new, q_full, resolution, F, N, B, PF, PN):
            ta_nodes, ta_par, tb_nodes, tb_par, na, nb = tb_nodes, tb_par, ta_nodes, ta_par, nb, na
            a_is_start = not a_is_start
            continue
        if na == ta_nodes.shape[0]:
            ta_nodes, ta_par = _grow(ta_nodes, ta_par, na)
        ta_nodes[na] = new
        ta_par[na] = i
        a_new = na
        na += 1
        # connect tree b to the new state: steps of at most ``step`` until reached or blocked
        k, d = _nearest(tb_nodes, nb, new)
        reached = -1
        while True:
            if d <= step:
                if FE.edge_free(tb_nodes[k], new, q_full, resolution, F, N, B, PF, PN):
                    reached = k
                break
            s = step / d
            if nb == tb_nodes.shape[0]:
                tb_nodes, tb_par = _grow(tb_nodes, tb_par, nb)
            for j in range(n):
                tb_nodes[nb, j] = tb_nodes[k, j] + s * (new[j] - tb_nodes[k, j])
            if not FE.edge_free(tb_nodes[k], tb_nodes[nb], q_full, resolution, F, N, B, PF, PN):
                break
            tb_par[nb] = k
            k = nb
            nb += 1
            d = 0.0
            for j in range(n):
                e = tb_nodes[k, j] - new[j]
                d += e * e
            d = math.sqrt(d)
        if reached >= 0:
            one = _branch(ta_nodes, ta_par, a_new)  # new -> a's root
            other = _branch(tb_nodes, tb_par, reached)  # b's node -> b's root
            path = np.empty((one.shape[0] + other.shape[0], n))
            if a_is_start:  # start ... new, then b's node ... goal
                for r in range(one.shape[0]):
                    path[r] = one[one.shape[0] - 1 - r]
                for r in range(other.shape[0]):
                    path[one.shape[0] + r] = other[r]
            else:  # start ... b's node, then new ... goal
                for r in range(other.shape[0]):
                    path[r] = other[other.shape[0] - 1 - r]
                for r in range(one.shape[0]):
                    path[other.shape[0] + r] = one[r]
            return path, it + 1
        ta_nodes, ta_par, tb_nodes, tb_par, na, nb = tb_nodes, tb_par, ta_nodes, ta_par, nb, na
        a_is_start = not a_is_start
    return np.empty((0, n)), iterations


@njit(cache=True)
def _time_cost(path, count, vmax):
    """planners.smoothing.time_cost of the first ``count`` rows."""
    t = 0.0
    for k in range(1, count):
        worst = 0.0
        for j in range(path.shape[1]):
            worst = max(worst, abs(path[k, j] - path[k - 1, j]) / vmax[j])
        t += worst
    return t + CORNER_COST_S * max(0, count - 2)


@njit(cache=True)
def _reduce(path, count, q_full, resolution, F, N, B, PF, PN):
    """Vertex reduction in place (planners.smoothing.reduce_vertices): the new count."""
    if count <= 2:
        return count
    keep = np.empty(count, dtype=np.int64)
    m = 1
    keep[0] = 0
    i = 0
    while i < count - 1:
        j = count - 1
        while j > i + 1 and not FE.edge_free(path[i], path[j], q_full, resolution, F, N, B, PF, PN):
            j -= 1
        keep[m] = j
        m += 1
        i = j
    for r in range(m):
        path[r] = path[keep[r]]
    return m


@njit(cache=True)
def smooth_path(path, vmax, seed, max_attempts, max_fails, q_full, resolution, F, N, B, PF, PN):
    """Vertex reduction, random shortcuts by time cost, vertex reduction: the smoothed path."""
    np.random.seed(seed)
    n = path.shape[1]
    cap = path.shape[0] + 2 * max_attempts + 2
    P = np.empty((cap, n))
    P[: path.shape[0]] = path
    count = _reduce(P, path.shape[0], q_full, resolution, F, N, B, PF, PN)
    cum = np.empty(cap)
    Q = np.empty((cap, n))
    p1 = np.empty(n)
    p2 = np.empty(n)
    fails = attempts = 0
    while fails < max_fails and attempts < max_attempts and count > 2:
        attempts += 1
        cum[0] = 0.0
        for k in range(1, count):
            d = 0.0
            for j in range(n):
                e = P[k, j] - P[k - 1, j]
                d += e * e
            cum[k] = cum[k - 1] + math.sqrt(d)
        total = cum[count - 1]
        if total <= 1e-9:
            break
        s1, s2 = np.random.random() * total, np.random.random() * total
        if s1 > s2:
            s1, s2 = s2, s1
        i1 = np.searchsorted(cum[:count], s1, side="right") - 1
        i2 = np.searchsorted(cum[:count], s2, side="right") - 1
        if i1 == i2 or i2 >= count - 1:
            fails += 1
            continue
        l1 = max(cum[i1 + 1] - cum[i1], 1e-12)
        l2 = max(cum[i2 + 1] - cum[i2], 1e-12)
        for j in range(n):
            p1[j] = P[i1, j] + (s1 - cum[i1]) / l1 * (P[i1 + 1, j] - P[i1, j])
            p2[j] = P[i2, j] + (s2 - cum[i2]) / l2 * (P[i2 + 1, j] - P[i2, j])
        m = 0
        for r in range(i1 + 1):
            Q[m] = P[r]
            m += 1
        Q[m] = p1
        Q[m + 1] = p2
        m += 2
        for r in range(i2 + 1, count):
            Q[m] = P[r]
            m += 1
        if _time_cost(Q, m, vmax) >= _time_cost(P, count, vmax) - 1e-9:
            fails += 1
            continue
        # the shortcut, then the kept pieces of the two cut segments (their states at the
        # resolution are not those checked on the whole segments)
        if not (FE.edge_free(p1, p2, q_full, resolution, F, N, B, PF, PN)
                and FE.edge_free(P[i1], p1, q_full, resolution, F, N, B, PF, PN)
                and FE.edge_free(p2, P[i2 + 1], q_full, resolution, F, N, B, PF, PN)):  # fmt: skip
            fails += 1
            continue
        P[:m] = Q[:m]
        count = m
        fails = 0
    count = _reduce(P, count, q_full, resolution, F, N, B, PF, PN)
    return P[:count].copy()


FIRST_ITERATIONS = 2000  # a search's first tree; a fresh one from the next seed with twice as many while time remains


def search(fast, idx: np.ndarray, q_full: np.ndarray, start: np.ndarray, goals, lower, upper, step: float, resolution: float,
           seed: int, deadline: float):  # fmt: skip
    """RRT-Connect with the fast checker ``fast`` (robots/fastcollide.py) on the joints ``idx``:
    (path or None, restarts). Each try is one compiled call; bounded by iterations, so the same
    seed gives the same path on any machine (the deadline only stops further tries)."""
    import time

    PF, PN = fast._plan_for(idx)
    full = fast.ref._pin_q(q_full)
    G = np.ascontiguousarray(np.array(goals, dtype=float).reshape(len(goals), len(idx)))
    a, lo, hi = (np.ascontiguousarray(x, dtype=float) for x in (start, lower, upper))
    iterations, restarts = FIRST_ITERATIONS, 0
    while True:
        path, _ = rrt_connect(a, G, lo, hi, float(step), iterations, (int(seed) + restarts) & 0x7FFFFFFF, full, float(resolution),
                              fast.F, fast.N, fast.B, PF, PN)  # fmt: skip
        if len(path):
            return path, restarts
        if time.perf_counter() >= deadline:
            return None, restarts
        restarts += 1
        iterations *= 2


def smoothed(fast, idx: np.ndarray, q_full: np.ndarray, path: np.ndarray, vmax, resolution: float, seed: int) -> np.ndarray:
    """planners.smoothing.smooth's passes on ``path`` in one compiled call (bounded by attempts)."""
    from planners.smoothing import MAX_SHORTCUT_ATTEMPTS, MAX_SHORTCUT_FAILS

    PF, PN = fast._plan_for(idx)
    return smooth_path(np.ascontiguousarray(path, dtype=float), np.ascontiguousarray(vmax, dtype=float), int(seed) & 0x7FFFFFFF,
                       MAX_SHORTCUT_ATTEMPTS, MAX_SHORTCUT_FAILS, fast.ref._pin_q(q_full), float(resolution),
                       fast.F, fast.N, fast.B, PF, PN)  # fmt: skip
