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
    # into [-pi, pi): the angles here lie within a turn or two of it, so a turn added or
    # subtracted costs an addition where a floating-point modulo costs a library call
    while t >= math.pi:
        t -= TWO_PI
    while t < -math.pi:
        t += TWO_PI
    return t


@njit(cache=True, inline="always")
def _turn(k, c, s, v):
    """Rot(k, t) v from c = cos t, s = sin t (Rodrigues): no trigonometry."""
    kv = _dot(k, v) * (1.0 - c)
    kx = _cross(k, v)
    return (v[0] * c + kx[0] * s + k[0] * kv, v[1] * c + kx[1] * s + k[1] * kv, v[2] * c + kx[2] * s + k[2] * kv)


@njit(cache=True, inline="always")
def _axes_of(a, b, c):
    """What ``_euler3`` needs of its axes alone, once per call instead of once per angle:
    (alpha, beta) of a . Rot(b, t) c = alpha cos t + beta sin t, their norm and direction."""
    alpha, beta = _dot(a, c), _dot(a, _cross(b, c))
    r = math.hypot(alpha, beta)
    return r, math.atan2(beta, alpha), alpha / r, beta / r


@njit(cache=True)
def _euler3(R, a, b, c, e, lo1, hi1, lo2, hi2, ax):
    """Both solutions (t1, t2, t3) of Rot(a,t1) Rot(b,t2) Rot(c,t3) = R, for a ⟂ b ⟂ c.

    ``e`` is a unit vector perpendicular to c; ``ax`` is ``_axes_of(a, b, c)``. Returns
    (count, sol0, sol1, margin): margin is the smallest |a x Rot(b,t2) c| -- near 0 the two
    outer axes align (a singularity), where t1 and t3 are only determined together. A branch
    whose t2 (wrapped) lies outside [lo2, hi2] is dropped by the caller: its t1 and t3 are
    not computed (left 0), its margin still counts; one whose t1 lies outside [lo1, hi1]
    likewise, with its t3 not computed. t2 = phi +- acos(.); its rotation and
    t1's come from their cosines and sines (no trigonometry but one acos and two atan2 a
    branch).
    """
    r, phi, cphi, sphi = ax
    x = _mv(R, c)
    ratio = _dot(a, x) / r
    zero = (0.0, 0.0, 0.0)
    if abs(ratio) > 1.0 + 1e-12:
        return 0, zero, zero, 0.0
    ratio = min(1.0, max(-1.0, ratio))
    d = math.acos(ratio)
    sd = math.sqrt(max(0.0, 1.0 - ratio * ratio))  # sin d, d in [0, pi]
    Re = _mv(R, e)
    out0 = zero
    out1 = zero
    n = 2 if d > 1e-12 else 1
    margin = 1.0
    for k in range(n):
        sg = 1.0 if k == 0 else -1.0
        t2 = phi + sg * d
        c2, s2 = cphi * ratio - sg * sphi * sd, sphi * ratio + sg * cphi * sd  # cos, sin of t2
        y = _turn(b, c2, s2, c)
        ay = _cross(a, y)
        margin = min(margin, math.sqrt(_dot(ay, ay)))
        w2 = _wrap(t2)
        if w2 < lo2 or w2 > hi2:
            if k == 0:
                out0 = (0.0, t2, 0.0)
            else:
                out1 = (0.0, t2, 0.0)
            continue
        # t1 = the angle about a from y to x
        Y1, X1 = _dot(_cross(y, x), a), _dot(y, x) - _dot(y, a) * _dot(x, a)
        t1 = math.atan2(Y1, X1)
        w1 = _wrap(t1)
        if w1 < lo1 or w1 > hi1:
            if k == 0:
                out0 = (t1, t2, 0.0)
            else:
                out1 = (t1, t2, 0.0)
            continue
        h = math.sqrt(X1 * X1 + Y1 * Y1)
        c1, s1 = (X1 / h, Y1 / h) if h > 0.0 else (1.0, 0.0)
        # t3 from the remainder Rot(c, t3) = Rot(b,t2)^T Rot(a,t1)^T R, robust also
        # where t1 is ill-defined (then t1 = 0 and t3 takes the whole rotation)
        t3 = _angle_about(c, e, _turn(b, c2, -s2, _turn(a, c1, -s1, Re)))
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


@njit(cache=True, inline="always")
def _lin(c, s, A, B, C):
    """c A + s B + C, element by element (3 x 3 matrices as 9-tuples)."""
    return (
        c * A[0] + s * B[0] + C[0], c * A[1] + s * B[1] + C[1], c * A[2] + s * B[2] + C[2],
        c * A[3] + s * B[3] + C[3], c * A[4] + s * B[4] + C[4], c * A[5] + s * B[5] + C[5],
        c * A[6] + s * B[6] + C[6], c * A[7] + s * B[7] + C[7], c * A[8] + s * B[8] + C[8],
    )  # fmt: skip


@njit(cache=True)
def _solve_into(axes, S, u0, f0, w_local, Xr, Xp, R7_0, lower, upper, Rt, pt, n_psi, out, row, owner, tag):
    """``srs_solve`` for one target, its solutions written from ``out[row]`` on (``owner`` of
    each set to ``tag``); returns the row after the last one written."""
    a1, a2, a3, a4, a5, a6, a7 = _v(axes[0]), _v(axes[1]), _v(axes[2]), _v(axes[3]), _v(axes[4]), _v(axes[5]), _v(axes[6])
    e3, e7 = _perp_unit(a3), _perp_unit(a7)
    sh_axes, wr_axes = _axes_of(a1, a2, a3), _axes_of(a5, a6, a7)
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
        return row
    base = math.atan2(B, A)
    half = math.acos(min(1.0, max(-1.0, K / r)))
    vh = _scale(v, 1.0 / math.sqrt(d2))
    # Rot(vh, psi) = cos psi (I - vh vh^T) + sin psi [vh]x + vh vh^T
    V = (vh[0] * vh[0], vh[0] * vh[1], vh[0] * vh[2], vh[1] * vh[0], vh[1] * vh[1], vh[1] * vh[2], vh[2] * vh[0], vh[2] * vh[1], vh[2] * vh[2])
    X = (0.0, -vh[2], vh[1], vh[2], 0.0, -vh[0], -vh[1], vh[0], 0.0)
    n_elbow = 2 if half > 1e-12 else 1
    for el in range(n_elbow):
        q4 = _wrap(base + half if el == 0 else base - half)
        if q4 < lower[3] or q4 > upper[3]:
            continue
        R4 = _rot(a4, q4)
        v0 = _add(u0t, _mv(R4, f0t))
        R_ref = _align(_scale(v0, 1.0 / math.sqrt(_dot(v0, v0))), vh)
        # the shoulder's rotation R03(psi) = cos psi Sc + sin psi Ss + S0, and the wrist's
        # (R03 R4)^T R7 = cos psi Wc + sin psi Ws + W0: linear in (cos psi, sin psi)
        S0 = _mm(V, R_ref)
        Ss = _mm(X, R_ref)
        Sc = (R_ref[0] - S0[0], R_ref[1] - S0[1], R_ref[2] - S0[2], R_ref[3] - S0[3], R_ref[4] - S0[4], R_ref[5] - S0[5],
              R_ref[6] - S0[6], R_ref[7] - S0[7], R_ref[8] - S0[8])  # fmt: skip
        R4t = _tr(R4)
        Wc, Ws, W0 = _mm(R4t, _mm(_tr(Sc), R7)), _mm(R4t, _mm(_tr(Ss), R7)), _mm(R4t, _mm(_tr(S0), R7))
        for k in range(n_psi):
            psi = -math.pi + TWO_PI * k / n_psi
            cp, sp = math.cos(psi), math.sin(psi)
            R03 = _lin(cp, sp, Sc, Ss, S0)
            ns, s0, s1, m_sh = _euler3(R03, a1, a2, a3, e3, lower[0], upper[0], lower[1], upper[1], sh_axes)
            in_limits = 0  # shoulder branches within the limits (bits); the wrist only for those
            for i in range(ns):
                sh = s0 if i == 0 else s1
                q1, q2, q3 = _wrap(sh[0]), _wrap(sh[1]), _wrap(sh[2])
                if lower[0] <= q1 <= upper[0] and lower[1] <= q2 <= upper[1] and lower[2] <= q3 <= upper[2]:
                    in_limits |= 1 << i
            if in_limits == 0:
                continue
            Rw = _lin(cp, sp, Wc, Ws, W0)
            nw, w0, w1, m_wr = _euler3(Rw, a5, a6, a7, e7, lower[4], upper[4], lower[5], upper[5], wr_axes)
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
                    if row >= out.shape[0]:
                        continue
                    # Near a singularity an Euler branch may be wrong: check the whole
                    # rotation there. Elsewhere the solution is exact by construction
                    # (and the wrist position always is); the tests check every one.
                    if verify and not _exact(q1, q2, q3, R4, q5, q6, q7, a1, a2, a3, a5, a6, a7, R7):
                        continue
                    out[row, 0] = q1
                    out[row, 1] = q2
                    out[row, 2] = q3
                    out[row, 3] = q4
                    out[row, 4] = q5
                    out[row, 5] = q6
                    out[row, 6] = q7
                    owner[row] = tag
                    row += 1
    return row


@njit(cache=True)
def srs_solve(axes, S, u0, f0, w_local, Xr, Xp, R7_0, lower, upper, Rts, pts, n_psi, out, owner):
    """Write every exact in-limit solution of every target into ``out`` (rows of 7), target
    after target, and the target of each into ``owner``; return the count.

    axes (7,3), S/u0/f0/w_local (3,), Xr/Xp the link7 -> TCP transform, R7_0 link7's
    rotation at q = 0, Rts/pts (n,3,3 / n,3) the target TCP poses: all in the arm's mount
    frame. ``out`` holds 8 n_psi rows a target (fewer: the last solutions are dropped).
    """
    row = 0
    for i in range(Rts.shape[0]):
        row = _solve_into(axes, S, u0, f0, w_local, Xr, Xp, R7_0, lower, upper, Rts[i], pts[i], n_psi, out, row, owner, i)
    return row
