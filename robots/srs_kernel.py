"""Compiled core of the analytical SRS inverse kinematics (numba).

Plain numpy spends ~3 ms per pose on the call overhead of small-array operations;
compiled, the same arithmetic takes tens of microseconds. Vectors and 3 x 3
matrices are tuples (row-major 9-tuples for matrices), which numba keeps on the
stack: heap-allocated small arrays were most of the compiled kernel's time, and
numba's ``@`` would need scipy's BLAS. The maths is documented in ``robots/ik.py``.
The first call compiles (cached on disk next to this file).
"""

from __future__ import annotations

import math

from robots.jit import njit

TWO_PI = 2.0 * math.pi


@njit(cache=True, inline="always")
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, inline="always")
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True, inline="always")
def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True, inline="always")
def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True, inline="always")
def _scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


@njit(cache=True, inline="always")
def _mv(A, v):
    return (
        A[0] * v[0] + A[1] * v[1] + A[2] * v[2],
        A[3] * v[0] + A[4] * v[1] + A[5] * v[2],
        A[6] * v[0] + A[7] * v[1] + A[8] * v[2],
    )


@njit(cache=True, inline="always")
def _tr(A):
    return (A[0], A[3], A[6], A[1], A[4], A[7], A[2], A[5], A[8])


@njit(cache=True, inline="always")
def _mm(A, B):
    return (
        A[0] * B[0] + A[1] * B[3] + A[2] * B[6],
        A[0] * B[1] + A[1] * B[4] + A[2] * B[7],
        A[0] * B[2] + A[1] * B[5] + A[2] * B[8],
        A[3] * B[0] + A[4] * B[3] + A[5] * B[6],
        A[3] * B[1] + A[4] * B[4] + A[5] * B[7],
        A[3] * B[2] + A[4] * B[5] + A[5] * B[8],
        A[6] * B[0] + A[7] * B[3] + A[8] * B[6],
        A[6] * B[1] + A[7] * B[4] + A[8] * B[7],
        A[6] * B[2] + A[7] * B[5] + A[8] * B[8],
    )


@njit(cache=True, inline="always")
def _rot(a, t):
    c, s = math.cos(t), math.sin(t)
    C = 1.0 - c
    x, y, z = a[0], a[1], a[2]
    return (
        c + x * x * C, x * y * C - z * s, x * z * C + y * s,
        y * x * C + z * s, c + y * y * C, y * z * C - x * s,
        z * x * C - y * s, z * y * C + x * s, c + z * z * C,
    )  # fmt: skip


@njit(cache=True, inline="always")
def _angle_about(axis, frm, to):
    return math.atan2(_dot(_cross(frm, to), axis), _dot(frm, to) - _dot(frm, axis) * _dot(to, axis))


@njit(cache=True, inline="always")
def _wrap(t):
    return (t + math.pi) % TWO_PI - math.pi


@njit(cache=True)
def _euler3(R, a, b, c, e, lo2, hi2):
    """Both solutions (t1, t2, t3) of Rot(a,t1) Rot(b,t2) Rot(c,t3) = R, for a ⟂ b ⟂ c.

    ``e`` is a unit vector perpendicular to c. Returns (count, sol0, sol1, margin):
    margin is the smallest |a x Rot(b,t2) c| -- near 0 the two outer axes align
    (a singularity), where t1 and t3 are only determined together. A branch whose
    t2 (wrapped) lies outside [lo2, hi2] is dropped by the caller: its t1 and t3 are
    not computed (left 0), its margin still counts.
    """
    bc = _cross(b, c)
    alpha, beta = _dot(a, c), _dot(a, bc)
    r = math.hypot(alpha, beta)
    ratio = _dot(a, _mv(R, c)) / r
    zero = (0.0, 0.0, 0.0)
    if abs(ratio) > 1.0 + 1e-12:
        return 0, zero, zero, 0.0
    ratio = min(1.0, max(-1.0, ratio))
    phi = math.atan2(beta, alpha)
    d = math.acos(ratio)
    x = _mv(R, c)
    out0 = zero
    out1 = zero
    n = 2 if d > 1e-12 else 1
    margin = 1.0
    for k in range(n):
        t2 = phi + d if k == 0 else phi - d
        Rb = _rot(b, t2)
        y = _mv(Rb, c)
        ay = _cross(a, y)
        margin = min(margin, math.sqrt(_dot(ay, ay)))
        w2 = _wrap(t2)
        if w2 < lo2 or w2 > hi2:
            if k == 0:
                out0 = (0.0, t2, 0.0)
            else:
                out1 = (0.0, t2, 0.0)
            continue
        t1 = _angle_about(a, y, x)
        # t3 from the remainder Rot(c, t3) = Rot(b,t2)^T Rot(a,t1)^T R, robust also
        # where t1 is ill-defined (then t1 = 0 and t3 takes the whole rotation)
        M = _mm(_tr(Rb), _mm(_tr(_rot(a, t1)), R))
        t3 = _angle_about(c, e, _mv(M, e))
        if k == 0:
            out0 = (t1, t2, t3)
        else:
            out1 = (t1, t2, t3)
    return n, out0, out1, margin


@njit(cache=True)
def _align(u, v):
    """Smallest rotation turning unit vector u onto unit vector v."""
    c = _dot(u, v)
    ax = _cross(u, v)
    s = math.sqrt(_dot(ax, ax))
    if s < 1e-12:
        if c > 0:
            return (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
        perp = _cross(u, (1.0, 0.0, 0.0))
        if _dot(perp, perp) < 1e-12:
            perp = _cross(u, (0.0, 1.0, 0.0))
        return _rot(_scale(perp, 1.0 / math.sqrt(_dot(perp, perp))), math.pi)
    return _rot(_scale(ax, 1.0 / s), math.atan2(s, c))


@njit(cache=True, inline="always")
def _v(a):
    return (a[0], a[1], a[2])


@njit(cache=True, inline="always")
def _m(A):
    return (A[0, 0], A[0, 1], A[0, 2], A[1, 0], A[1, 1], A[1, 2], A[2, 0], A[2, 1], A[2, 2])


@njit(cache=True, inline="always")
def _perp_unit(c):
    p = _cross(c, (1.0, 0.0, 0.0))
    if _dot(p, p) < 1e-6:
        p = _cross(c, (0.0, 1.0, 0.0))
    return _scale(p, 1.0 / math.sqrt(_dot(p, p)))


@njit(cache=True)
def _exact(q1, q2, q3, R4, q5, q6, q7, a1, a2, a3, a5, a6, a7, R7):
    Rq = _mm(_mm(_mm(_rot(a1, q1), _rot(a2, q2)), _mm(_rot(a3, q3), R4)), _mm(_mm(_rot(a5, q5), _rot(a6, q6)), _rot(a7, q7)))
    err = 0.0
    for m in range(9):
        err += (Rq[m] - R7[m]) ** 2
    return err < 1e-18


@njit(cache=True)
def srs_solve(axes, S, u0, f0, w_local, Xr, Xp, R7_0, lower, upper, Rt, pt, n_psi, out):
    """Write every exact in-limit solution into ``out`` (rows of 7); return the count.

    axes (7,3), S/u0/f0/w_local (3,), Xr/Xp the link7 -> TCP transform, R7_0 link7's
    rotation at q = 0, Rt/pt the target TCP pose: all in the arm's mount frame.
    """
    a1, a2, a3, a4, a5, a6, a7 = _v(axes[0]), _v(axes[1]), _v(axes[2]), _v(axes[3]), _v(axes[4]), _v(axes[5]), _v(axes[6])
    e3, e7 = _perp_unit(a3), _perp_unit(a7)
    u0t, f0t = _v(u0), _v(f0)
    T7r = _mm(_m(Rt), _tr(_m(Xr)))
    T7p = _sub(_v(pt), _mv(T7r, _v(Xp)))
    R7 = _mm(T7r, _tr(_m(R7_0)))
    W = _add(_mv(T7r, _v(w_local)), T7p)
    v = _sub(W, _v(S))
    d2 = _dot(v, v)
    C = _dot(u0t, a4) * _dot(a4, f0t)
    A = _dot(u0t, f0t) - C
    B = _dot(u0t, _cross(a4, f0t))
    K = (d2 - _dot(u0t, u0t) - _dot(f0t, f0t)) / 2.0 - C
    r = math.hypot(A, B)
    if r < 1e-12 or abs(K) > r or d2 < 1e-12:
        return 0
    base = math.atan2(B, A)
    half = math.acos(min(1.0, max(-1.0, K / r)))
    vhat = _scale(v, 1.0 / math.sqrt(d2))
    count = 0
    n_elbow = 2 if half > 1e-12 else 1
    for e in range(n_elbow):
        q4 = _wrap(base + half if e == 0 else base - half)
        if q4 < lower[3] or q4 > upper[3]:
            continue
        R4 = _rot(a4, q4)
        v0 = _add(u0t, _mv(R4, f0t))
        R_ref = _align(_scale(v0, 1.0 / math.sqrt(_dot(v0, v0))), vhat)
        for k in range(n_psi):
            psi = -math.pi + TWO_PI * k / n_psi
            R03 = _mm(_rot(vhat, psi), R_ref)
            ns, s0, s1, m_sh = _euler3(R03, a1, a2, a3, e3, lower[1], upper[1])
            in_limits = 0  # shoulder branches within the limits (bits); the wrist only for those
            for i in range(ns):
                sh = s0 if i == 0 else s1
                q1, q2, q3 = _wrap(sh[0]), _wrap(sh[1]), _wrap(sh[2])
                if lower[0] <= q1 <= upper[0] and lower[1] <= q2 <= upper[1] and lower[2] <= q3 <= upper[2]:
                    in_limits |= 1 << i
            if in_limits == 0:
                continue
            Rw = _mm(_tr(_mm(R03, R4)), R7)
            nw, w0, w1, m_wr = _euler3(Rw, a5, a6, a7, e7, lower[5], upper[5])
            verify = min(m_sh, m_wr) < 1e-4
            for i in range(ns):
                if not in_limits & (1 << i):
                    continue
                sh = s0 if i == 0 else s1
                q1, q2, q3 = _wrap(sh[0]), _wrap(sh[1]), _wrap(sh[2])
                for j in range(nw):
                    wr = w0 if j == 0 else w1
                    q5, q6, q7 = _wrap(wr[0]), _wrap(wr[1]), _wrap(wr[2])
                    if q5 < lower[4] or q5 > upper[4] or q6 < lower[5] or q6 > upper[5] or q7 < lower[6] or q7 > upper[6]:
                        continue
                    if count >= out.shape[0]:
                        continue
                    # Near a singularity an Euler branch may be wrong: check the whole
                    # rotation there. Elsewhere the solution is exact by construction
                    # (and the wrist position always is); the tests check every one.
                    if verify and not _exact(q1, q2, q3, R4, q5, q6, q7, a1, a2, a3, a5, a6, a7, R7):
                        continue
                    out[count, 0] = q1
                    out[count, 1] = q2
                    out[count, 2] = q3
                    out[count, 3] = q4
                    out[count, 4] = q5
                    out[count, 5] = q6
                    out[count, 6] = q7
                    count += 1
    return count
