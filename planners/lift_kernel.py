"""The over-the-top candidates of one goal in one compiled call (issue 14).

``MotionPlanner._lifted_path`` tries up to ``OVER_THE_TOP_TRIES`` hand lifts, each an IK solve
per arm and per corner and two or three edges: ~70 us a try when each step was a Python call,
most of it the calls. With the fast collision core the whole loop over the lifts of one goal
runs here instead -- the same damped-least-squares kernel from the same seeds, the same edge
kernel on the same world, the same order, so the same candidates (tested against the Python
loop, which serves the coal back-end).
"""

from __future__ import annotations

import numpy as np

from robots import fast_edge as FE
from robots.dls_kernel import dls_solve
from robots.jit import njit


@njit(cache=True)
def lift_search(start, goal, fractions, offsets, tries_left, want, side_cols, base_R, base_p, tcp_R, tcp_p, joint_R, joint_p, axes,
                local_R, local_p, lower, upper, max_iter, tol, damping, q_full, resolution, F, N, B, PF, PN, out_paths):  # fmt: skip
    """Lifts ``offsets`` in turn (at most ``tries_left``) until ``want`` free paths start ->
    corners -> goal are found; a corner at each of ``fractions`` of the way, every arm's TCP
    moved by the offset from its pose there (``tcp_R``/``tcp_p`` [arm, corner]; the arm's base
    joint ``base_R``/``base_p``), solved from the corner's own arm values. ``side_cols``: each
    arm's columns in the planned vector. Writes the paths into ``out_paths``; returns (tries
    used, paths found)."""
    nf = fractions.shape[0]
    n = start.shape[0]
    na = side_cols.shape[1]
    vias = np.empty((nf, n))
    corner = np.empty((nf, n))
    seeds = np.empty((1, na))
    sol = np.empty((1, na))
    target = np.empty(3)
    for f in range(nf):
        for i in range(n):
            corner[f, i] = start[i] + fractions[f] * (goal[i] - start[i])
    tries = 0
    found = 0
    for o in range(offsets.shape[0]):
        if tries >= tries_left:
            break
        tries += 1
        ok = True
        for f in range(nf):
            for i in range(n):
                vias[f, i] = corner[f, i]
            for s in range(side_cols.shape[0]):
                for i in range(na):
                    seeds[0, i] = min(max(corner[f, side_cols[s, i]], lower[s, i]), upper[s, i])
                for a in range(3):
                    target[a] = tcp_p[s, f, a] + offsets[o, a]
                count, _ = dls_solve(base_R[s, f], base_p[s, f], joint_R[s], joint_p[s], axes[s], local_R[s], local_p[s], lower[s], upper[s],
                                     tcp_R[s, f], target, seeds, max_iter, tol, tol, damping, sol)  # fmt: skip
                if count == 0:
                    ok = False
                    break
                for i in range(na):
                    vias[f, side_cols[s, i]] = sol[0, i]
            if not ok:
                break
        if not ok:
            continue
        # the segment into the goal first, then back towards the start (as the Python loop)
        free = FE.edge_free(vias[nf - 1], goal, q_full, resolution, F, N, B, PF, PN)
        for f in range(nf - 1, 0, -1):
            if free:
                free = FE.edge_free(vias[f - 1], vias[f], q_full, resolution, F, N, B, PF, PN)
        if free:
            free = FE.edge_free(start, vias[0], q_full, resolution, F, N, B, PF, PN)
        if free:
            out_paths[found, 0] = start
            for f in range(nf):
                out_paths[found, f + 1] = vias[f]
            out_paths[found, nf + 1] = goal
            found += 1
            if found == want:
                break
    return tries, found
