"""Compiled core of the numerical IK (numba): damped least squares on a serial chain.

Any arm: the chain is given as arrays read once from the pinocchio model (each joint's
fixed placement in its parent joint's frame and its axis; the TCP's placement in the last
joint's frame), so forward kinematics, the Jacobian and the 6 x 6 solve of every iteration
run compiled -- the pinocchio-driven loop in Python spent ~2 ms per solve on call overhead.
Restarts from the given seeds; a solution is kept when position and orientation errors are
below the tolerance, inside the joint limits (clamped at every step). Used by
``robots/ik.py`` (``NumericSolver``); the maths is in the functions below.
"""

from __future__ import annotations

import math

import numpy as np

from robots.jit import njit


@njit(cache=True)
def _rotation(axis, angle, out):
    x, y, z = axis[0], axis[1], axis[2]
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    out[0, 0] = c + x * x * C
    out[0, 1] = x * y * C - z * s
    out[0, 2] = x * z * C + y * s
    out[1, 0] = y * x * C + z * s
    out[1, 1] = c + y * y * C
    out[1, 2] = y * z * C - x * s
    out[2, 0] = z * x * C - y * s
    out[2, 1] = z * y * C + x * s
    out[2, 2] = c + z * z * C


@njit(cache=True)
def _mm_to(A, B, C):
    """C = A B for 3 x 3, without BLAS (numba's ``@`` would need scipy); C apart from A and B."""
    for i in range(3):
        for j in range(3):
            C[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@njit(cache=True)
def _fk(q, base_R, base_p, joint_R, joint_p, axes, tcp_R, tcp_p, origins, zs, R, p, T, Rj, R_out, p_out):
    """TCP rotation ``R_out`` and position ``p_out``; fills every joint's origin and axis in the
    base frame. ``R``, ``p``, ``T``, ``Rj``: scratch (no allocation per iteration: the solve's
    loop allocated ~40 small arrays an iteration, most of its time; the same sums in the same order)."""
    for r in range(3):
        p[r] = base_p[r]
        for c in range(3):
            R[r, c] = base_R[r, c]
    for i in range(q.shape[0]):
        jp = joint_p[i]
        for r in range(3):
            T[0, r] = R[r, 0] * jp[0] + R[r, 1] * jp[1] + R[r, 2] * jp[2]
        for r in range(3):
            p[r] = p[r] + T[0, r]
        _mm_to(R, joint_R[i], T)
        ax = axes[i]
        for r in range(3):
            origins[i, r] = p[r]
            for c in range(3):
                R[r, c] = T[r, c]
        for r in range(3):
            zs[i, r] = R[r, 0] * ax[0] + R[r, 1] * ax[1] + R[r, 2] * ax[2]
        _rotation(ax, q[i], Rj)
        _mm_to(R, Rj, T)
        for r in range(3):
            for c in range(3):
                R[r, c] = T[r, c]
    _mm_to(R, tcp_R, R_out)
    for r in range(3):
        p_out[r] = p[r] + (R[r, 0] * tcp_p[0] + R[r, 1] * tcp_p[1] + R[r, 2] * tcp_p[2])


@njit(cache=True)
def _error(R, p, Rt, pt, e):
    """Position error and a rotation-vector-like orientation error (half the column crosses)."""
    for k in range(3):
        e[k] = pt[k] - p[k]
    e[3] = e[4] = e[5] = 0.0
    for c in range(3):
        a0, a1, a2 = R[0, c], R[1, c], R[2, c]
        b0, b1, b2 = Rt[0, c], Rt[1, c], Rt[2, c]
        e[3] += 0.5 * (a1 * b2 - a2 * b1)
        e[4] += 0.5 * (a2 * b0 - a0 * b2)
        e[5] += 0.5 * (a0 * b1 - a1 * b0)


@njit(cache=True)
def _solve6(A, b, L):
    """A x = b for a symmetric positive definite 6 x 6 A (Cholesky); b is overwritten; L: scratch."""
    n = 6
    for i in range(n):
        for j in range(i + 1):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                L[i, i] = math.sqrt(max(s, 1e-300))
            else:
                L[i, j] = s / L[j, j]
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= L[i, k] * b[k]
        b[i] = s / L[i, i]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for k in range(i + 1, n):
            s -= L[k, i] * b[k]
        b[i] = s / L[i, i]
    return b


@njit(cache=True)
def _scratch(n):
    """What a solve of an n-joint arm works in: the joints' origins and axes, the error, the
    Jacobian, the 6 x 6 system (A, its factor, the right side), _fk's scratch, the TCP's pose."""
    return (np.empty((n, 3)), np.empty((n, 3)), np.empty(6), np.empty((6, n)), np.empty((6, 6)), np.empty((6, 6)), np.empty(6),
            np.empty((3, 3)), np.empty(3), np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), np.empty(3))  # fmt: skip


@njit(cache=True)
def dls_solve(base_R, base_p, joint_R, joint_p, axes, tcp_R, tcp_p, lower, upper, Rt, pt, seeds, max_iter, tol_p, tol_r, damping, out):
    """Write converged solutions (one per seed at most) into ``out``; return (count, seeds tried)."""
    n = lower.shape[0]
    origins, zs, e, J, A, L, y, Rw, pw, T, Rj, R, p = _scratch(n)
    count = 0
    tried = 0
    for s in range(seeds.shape[0]):
        if count >= out.shape[0]:
            break
        tried += 1
        q = seeds[s].copy()
        for _ in range(max_iter):
            _fk(q, base_R, base_p, joint_R, joint_p, axes, tcp_R, tcp_p, origins, zs, Rw, pw, T, Rj, R, p)
            _error(R, p, Rt, pt, e)
            ep = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
            er = math.sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5])
            if ep < tol_p and er < tol_r:
                # the half-cross error also vanishes where the hand is turned by 180 deg: a
                # solution needs every axis to point the target's way
                aligned = 0.0
                for a in range(3):
                    for c in range(3):
                        aligned += R[a, c] * Rt[a, c]
                if aligned > 3.0 - 1e-6:
                    for i in range(n):
                        out[count, i] = q[i]
                    count += 1
                break  # converged, or stuck turned about: the next seed
            # dq = J^T (J J^T + lambda^2 I)^-1 e
            _step(q, p, origins, zs, e, 1.0, damping * damping, lower, upper, J, A, L, y)
    return count, tried


@njit(cache=True)
def _step(q, p, origins, zs, e, weight, diagonal, lower, upper, J, A, L, y):
    """One damped-least-squares step, q += J^T (J J^T + diagonal I)^-1 W e clamped to the limits,
    J the geometric Jacobian at the TCP ``p`` (its rotation rows and e's times ``weight``: W).
    J, A, L, y: scratch."""
    n = q.shape[0]
    for i in range(n):
        z = zs[i]
        d0, d1, d2 = p[0] - origins[i, 0], p[1] - origins[i, 1], p[2] - origins[i, 2]
        J[0, i] = z[1] * d2 - z[2] * d1
        J[1, i] = z[2] * d0 - z[0] * d2
        J[2, i] = z[0] * d1 - z[1] * d0
        J[3, i], J[4, i], J[5, i] = weight * z[0], weight * z[1], weight * z[2]
    for a in range(6):
        for b in range(6):
            acc = 0.0
            for i in range(n):
                acc += J[a, i] * J[b, i]
            A[a, b] = acc + (diagonal if a == b else 0.0)
    for a in range(6):
        y[a] = e[a] * (weight if a >= 3 else 1.0)
    _solve6(A, y, L)
    for i in range(n):
        dq = 0.0
        for a in range(6):
            dq += J[a, i] * y[a]
        q[i] = min(max(q[i] + dq, lower[i]), upper[i])


@njit(cache=True)
def _log3(R, out):
    """The rotation vector of R (pinocchio's log3: its series near 0; near pi from R's diagonal)."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    c = min(1.0, max(-1.0, 0.5 * (tr - 1.0)))
    theta = math.acos(c)
    if theta < math.pi - 1e-2:
        t = theta / math.sin(theta) if theta > 1e-8 else 1.0 + theta * theta / 6.0
        out[0] = 0.5 * t * (R[2, 1] - R[1, 2])
        out[1] = 0.5 * t * (R[0, 2] - R[2, 0])
        out[2] = 0.5 * t * (R[1, 0] - R[0, 1])
        return
    for k in range(3):  # near pi: the axis from the diagonal, its signs from the skew part
        a = math.sqrt(max(0.0, (R[k, k] - c) / (1.0 - c)))
        out[k] = theta * a
    if R[2, 1] - R[1, 2] < 0.0:
        out[0] = -out[0]
    if R[0, 2] - R[2, 0] < 0.0:
        out[1] = -out[1]
    if R[1, 0] - R[0, 1] < 0.0:
        out[2] = -out[2]


@njit(cache=True)
def dls_move(base_R, base_p, joint_R, joint_p, axes, tcp_R, tcp_p, lower, upper, Rt, pt, q, max_iter, tol_p, tol_r, weight, damping):
    """Damped least squares from ``q`` (changed in place) to the TCP pose (Rt, pt) within
    ``tol_p`` [m] and ``tol_r`` [rad], the orientation rows weighted by ``weight`` (a hand that
    may turn a little), ``J^T (J J^T + damping I)^-1 W e`` a step, clamped to the limits;
    returns whether it got there. planners/approach.py's back-off, compiled."""
    origins, zs, e, J, A, L, y, Rw, pw, T, Rj, R, p = _scratch(lower.shape[0])
    M = np.empty((3, 3))
    for it in range(max_iter + 1):
        _fk(q, base_R, base_p, joint_R, joint_p, axes, tcp_R, tcp_p, origins, zs, Rw, pw, T, Rj, R, p)
        for k in range(3):
            e[k] = pt[k] - p[k]
        for a in range(3):  # Rt R^T
            for b in range(3):
                M[a, b] = Rt[a, 0] * R[b, 0] + Rt[a, 1] * R[b, 1] + Rt[a, 2] * R[b, 2]
        _log3(M, e[3:])
        ep = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        er = math.sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5])
        if it == max_iter:  # the last step's result: the caller's final test
            return ep <= tol_p and er <= tol_r
        if ep < tol_p and er < tol_r:
            return True
        _step(q, p, origins, zs, e, weight, damping, lower, upper, J, A, L, y)
    return False
