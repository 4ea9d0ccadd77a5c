"""Compiled core of the fast collision checker (numba): forward kinematics and the primitive
tests (robots/fast_edge.py checks whole edges with them, robots/fastcollide.py builds the
tables; coal stays the reference).

Primitives: sphere, capsule (a segment and a radius), box (an oriented box). A pair collides
when its signed distance is below the pair's margin (coal's security margin: 0, or minus the
contact tolerance where a movable object is involved):

* sphere / capsule against sphere / capsule: the exact distance between the segments minus
  the radii;
* capsule / sphere against box: the exact distance from the segment to the box (a convex,
  continuously differentiable, piecewise quadratic function of the segment's parameter:
  minimised in closed form on the piece where its derivative changes sign) minus the
  radius; a segment inside the box counts as penetrating by its radius;
* box against box: the separating-axis test (15 axes) on the boxes grown by a positive
  margin; for a negative one (a tolerated touch) the overlap on every axis must exceed
  |margin| -- the smallest overlap over the 15 axes is the penetration depth, so this is
  coal's verdict exactly (issue 20.17: a padded finger 1 mm into a box it may touch is free,
  as coal says).

Everything is conservative against coal: where coal says collision at a margin, so does this.

Each geometry is one row of ``G`` (GEOM_COLS floats): its world rotation (row-major), centre,
half sizes (sphere: r; capsule: r, half length; box: three; cylinder: r, r, half length),
bounding radius, contact margin and kind. The tests read rows and pass scalars and tuples:
an array handed to a compiled function that is not inlined costs ~10-20 ns of reference
counting, a view made per call more -- a capsule pair took 260 ns for 9 ns of arithmetic
when it was given views.
"""

from __future__ import annotations

import math

import numpy as np

from robots.dls_kernel import _rotation as _rot  # the same axis-angle rotation as the numerical IK's
from robots.jit import njit

SPHERE, CAPSULE, BOX, CYL = 0, 1, 2, 3
REVOLUTE, PRISMATIC = 0, 1
G_P, G_SIZE, G_RADIUS, G_MARGIN, G_KIND = 9, 12, 15, 16, 17  # a geometry's row: rotation 0-8, then these
GEOM_COLS = 18


@njit(cache=True)
def _mm(A, B, out):
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@njit(cache=True)
def forward(q, parents, jR, jp, jtype, jaxis, jq, oR, op, tmp, tmp2):
    """World pose of every joint (pinocchio's order; joint 0 the universe) at pinocchio's q."""
    oR[0, :, :] = 0.0
    for i in range(3):
        oR[0, i, i] = 1.0
        op[0, i] = 0.0
    forward_some(q, parents, jR, jp, jtype, jaxis, jq, np.ones(parents.shape[0], dtype=np.bool_), oR, op, tmp, tmp2)


@njit(cache=True)
def place(oR, op, gjoint, gR, gp, moving, G):
    """World pose of every moving geometry into its row of G (static ones keep theirs)."""
    for g in range(gjoint.shape[0]):
        if not moving[g]:
            continue
        j = gjoint[g]
        for a in range(3):
            for b in range(3):
                G[g, 3 * a + b] = oR[j, a, 0] * gR[g, 0, b] + oR[j, a, 1] * gR[g, 1, b] + oR[j, a, 2] * gR[g, 2, b]
            G[g, G_P + a] = op[j, a] + oR[j, a, 0] * gp[g, 0] + oR[j, a, 1] * gp[g, 1] + oR[j, a, 2] * gp[g, 2]


@njit(cache=True)
def _seg_seg(p0, p1, p2, q0, q1, q2, u0, u1, u2, v0, v1, v2):
    """Squared distance between segments p-q and u-v (Ericson, Real-Time Collision Detection 5.1.9)."""
    d10, d11, d12 = q0 - p0, q1 - p1, q2 - p2
    d20, d21, d22 = v0 - u0, v1 - u1, v2 - u2
    r0, r1, r2 = p0 - u0, p1 - u1, p2 - u2
    a = d10 * d10 + d11 * d11 + d12 * d12
    e = d20 * d20 + d21 * d21 + d22 * d22
    f = d20 * r0 + d21 * r1 + d22 * r2
    eps = 1e-12
    if a <= eps and e <= eps:
        return r0 * r0 + r1 * r1 + r2 * r2
    if a <= eps:
        s = 0.0
        t = min(max(f / e, 0.0), 1.0)
    else:
        c = d10 * r0 + d11 * r1 + d12 * r2
        if e <= eps:
            t = 0.0
            s = min(max(-c / a, 0.0), 1.0)
        else:
            b = d10 * d20 + d11 * d21 + d12 * d22
            den = a * e - b * b
            s = min(max((b * f - c * e) / den, 0.0), 1.0) if den > eps else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = min(max(-c / a, 0.0), 1.0)
            elif t > 1.0:
                t = 1.0
                s = min(max((b - c) / a, 0.0), 1.0)
    w0 = r0 + d10 * s - d20 * t
    w1 = r1 + d11 * s - d21 * t
    w2 = r2 + d12 * s - d22 * t
    return w0 * w0 + w1 * w1 + w2 * w2


@njit(cache=True, inline="always")
def _point_box2(x, y, z, hx, hy, hz):
    """Squared distance from a point (box frame) to an axis-aligned box of half sizes h; 0 inside."""
    dx = max(abs(x) - hx, 0.0)
    dy = max(abs(y) - hy, 0.0)
    dz = max(abs(z) - hz, 0.0)
    return dx * dx + dy * dy + dz * dz


@njit(cache=True, inline="always")
def _excess(x, h):
    """How far x lies beyond [-h, h] (signed: negative below)."""
    return x - h if x > h else (x + h if x < -h else 0.0)


@njit(cache=True)
def _slope(t, A0, A1, A2, D0, D1, D2, h0, h1, h2):
    """Half the derivative, at parameter t, of the squared distance from A + t D to the box."""
    return _excess(A0 + t * D0, h0) * D0 + _excess(A1 + t * D1, h1) * D1 + _excess(A2 + t * D2, h2) * D2


@njit(cache=True)
def _seg_box2(a0, a1, a2, b0, b1, b2, R, c, h):
    """Squared distance from segment a-b (world) to the box (rotation R: 9-tuple, row-major;
    centre c; half sizes h), exact. Along the segment the squared distance f(t) is convex,
    continuously differentiable and quadratic between the parameters where the point crosses
    a face's plane: its minimum lies on the piece between the last such parameter where f'
    is negative and the first where it is not, in closed form there."""
    x0, x1, x2 = a0 - c[0], a1 - c[1], a2 - c[2]
    y0, y1, y2 = b0 - c[0], b1 - c[1], b2 - c[2]
    A0 = R[0] * x0 + R[3] * x1 + R[6] * x2
    A1 = R[1] * x0 + R[4] * x1 + R[7] * x2
    A2 = R[2] * x0 + R[5] * x1 + R[8] * x2
    D0 = R[0] * y0 + R[3] * y1 + R[6] * y2 - A0
    D1 = R[1] * y0 + R[4] * y1 + R[7] * y2 - A1
    D2 = R[2] * y0 + R[5] * y1 + R[8] * y2 - A2
    h0, h1, h2 = h[0], h[1], h[2]
    if _slope(0.0, A0, A1, A2, D0, D1, D2, h0, h1, h2) >= 0.0:
        return _point_box2(A0, A1, A2, h0, h1, h2)
    if _slope(1.0, A0, A1, A2, D0, D1, D2, h0, h1, h2) <= 0.0:
        return _point_box2(A0 + D0, A1 + D1, A2 + D2, h0, h1, h2)
    tl, tr = 0.0, 1.0
    for i in range(6):
        a, d, hh = (A0, D0, h0) if i < 2 else ((A1, D1, h1) if i < 4 else (A2, D2, h2))
        if abs(d) <= 1e-15:
            continue
        t = ((hh if i % 2 else -hh) - a) / d
        if tl < t < tr:
            if _slope(t, A0, A1, A2, D0, D1, D2, h0, h1, h2) < 0.0:
                tl = t
            else:
                tr = t
    tm = 0.5 * (tl + tr)  # one quadratic on (tl, tr): the axes outside the box at its middle
    num = 0.0
    den = 0.0
    for i in range(3):
        a, d, hh = (A0, D0, h0) if i == 0 else ((A1, D1, h1) if i == 1 else (A2, D2, h2))
        pm = a + tm * d
        if pm > hh:
            num += (a - hh) * d
            den += d * d
        elif pm < -hh:
            num += (a + hh) * d
            den += d * d
    t = min(max(-num / den, tl), tr) if den > 0.0 else tm
    return _point_box2(A0 + t * D0, A1 + t * D1, A2 + t * D2, h0, h1, h2)


@njit(cache=True)
def _box_box(R1, c1, h1, R2, c2, h2, depth):
    """True when two oriented boxes overlap by more than ``depth`` [m] (>= 0): separating-axis
    test, 15 axes (Ericson, Real-Time Collision Detection 4.4.1). R: 9-tuples (row-major, columns
    the box's axes), c, h: 3-tuples.

    The overlap along an axis is the translation along it that separates the boxes, and the
    penetration depth is the smallest of them over the 15 axes (the face normals of the
    boxes' Minkowski difference are among them); so "overlap > depth on every axis" is
    "penetration deeper than ``depth``" -- coal's test with a margin of -depth, exactly (an
    edge-edge axis A_i x B_j has length sqrt(1 - r_ij^2): its overlap is scaled by it)."""
    e = 1e-12
    r00 = R1[0] * R2[0] + R1[3] * R2[3] + R1[6] * R2[6]
    r01 = R1[0] * R2[1] + R1[3] * R2[4] + R1[6] * R2[7]
    r02 = R1[0] * R2[2] + R1[3] * R2[5] + R1[6] * R2[8]
    r10 = R1[1] * R2[0] + R1[4] * R2[3] + R1[7] * R2[6]
    r11 = R1[1] * R2[1] + R1[4] * R2[4] + R1[7] * R2[7]
    r12 = R1[1] * R2[2] + R1[4] * R2[5] + R1[7] * R2[8]
    r20 = R1[2] * R2[0] + R1[5] * R2[3] + R1[8] * R2[6]
    r21 = R1[2] * R2[1] + R1[5] * R2[4] + R1[8] * R2[7]
    r22 = R1[2] * R2[2] + R1[5] * R2[5] + R1[8] * R2[8]
    a00, a01, a02 = abs(r00) + e, abs(r01) + e, abs(r02) + e
    a10, a11, a12 = abs(r10) + e, abs(r11) + e, abs(r12) + e
    a20, a21, a22 = abs(r20) + e, abs(r21) + e, abs(r22) + e
    d0, d1, d2 = c2[0] - c1[0], c2[1] - c1[1], c2[2] - c1[2]
    t0 = R1[0] * d0 + R1[3] * d1 + R1[6] * d2
    t1 = R1[1] * d0 + R1[4] * d1 + R1[7] * d2
    t2 = R1[2] * d0 + R1[5] * d1 + R1[8] * d2
    p0, p1, p2 = h1[0], h1[1], h1[2]
    q0, q1, q2 = h2[0], h2[1], h2[2]
    if abs(t0) > p0 + q0 * a00 + q1 * a01 + q2 * a02 - depth:
        return False
    if abs(t1) > p1 + q0 * a10 + q1 * a11 + q2 * a12 - depth:
        return False
    if abs(t2) > p2 + q0 * a20 + q1 * a21 + q2 * a22 - depth:
        return False
    if abs(t0 * r00 + t1 * r10 + t2 * r20) > p0 * a00 + p1 * a10 + p2 * a20 + q0 - depth:
        return False
    if abs(t0 * r01 + t1 * r11 + t2 * r21) > p0 * a01 + p1 * a11 + p2 * a21 + q1 - depth:
        return False
    if abs(t0 * r02 + t1 * r12 + t2 * r22) > p0 * a02 + p1 * a12 + p2 * a22 + q2 - depth:
        return False
    # the edge-edge axes: each one's length (1 for the face axes above) taken only where it is
    # reached, and only for a tolerated touch (depth > 0)
    if abs(t2 * r10 - t1 * r20) > p1 * a20 + p2 * a10 + q1 * a02 + q2 * a01 - depth * _sin(r00, depth):
        return False
    if abs(t2 * r11 - t1 * r21) > p1 * a21 + p2 * a11 + q0 * a02 + q2 * a00 - depth * _sin(r01, depth):
        return False
    if abs(t2 * r12 - t1 * r22) > p1 * a22 + p2 * a12 + q0 * a01 + q1 * a00 - depth * _sin(r02, depth):
        return False
    if abs(t0 * r20 - t2 * r00) > p0 * a20 + p2 * a00 + q1 * a12 + q2 * a11 - depth * _sin(r10, depth):
        return False
    if abs(t0 * r21 - t2 * r01) > p0 * a21 + p2 * a01 + q0 * a12 + q2 * a10 - depth * _sin(r11, depth):
        return False
    if abs(t0 * r22 - t2 * r02) > p0 * a22 + p2 * a02 + q0 * a11 + q1 * a10 - depth * _sin(r12, depth):
        return False
    if abs(t1 * r00 - t0 * r10) > p0 * a10 + p1 * a00 + q1 * a22 + q2 * a21 - depth * _sin(r20, depth):
        return False
    if abs(t1 * r01 - t0 * r11) > p0 * a11 + p1 * a01 + q0 * a22 + q2 * a20 - depth * _sin(r21, depth):
        return False
    return not abs(t1 * r02 - t0 * r12) > p0 * a12 + p1 * a02 + q0 * a21 + q1 * a20 - depth * _sin(r22, depth)


@njit(cache=True, inline="always")
def _sin(c, depth):
    """sin of the angle whose cosine is c (the length of a cross product of two unit vectors);
    0 where depth is 0 (no tolerance: the length does not matter) and where the two edges are
    parallel to rounding (below 1e-6): that axis is degenerate, its overlap is ~1e-12 against
    a depth term that is not, and two aligned boxes deep inside each other (fingers closed on a
    cube square to its faces) came out apart; the face axes decide there."""
    s = math.sqrt(max(0.0, 1.0 - c * c)) if depth > 0.0 else 0.0
    return s if s > 1e-6 else 0.0


_C45 = math.cos(math.pi / 4)


@njit(cache=True, inline="always")
def _rotation_of(G, g, turned):
    """Row g's rotation as a 9-tuple; ``turned``: about its own z axis by 45 deg (a cylinder's second prism)."""
    if not turned:
        return (G[g, 0], G[g, 1], G[g, 2], G[g, 3], G[g, 4], G[g, 5], G[g, 6], G[g, 7], G[g, 8])
    return (
        _C45 * (G[g, 0] + G[g, 1]), _C45 * (G[g, 1] - G[g, 0]), G[g, 2],
        _C45 * (G[g, 3] + G[g, 4]), _C45 * (G[g, 4] - G[g, 3]), G[g, 5],
        _C45 * (G[g, 6] + G[g, 7]), _C45 * (G[g, 7] - G[g, 6]), G[g, 8],
    )  # fmt: skip


@njit(cache=True)
def _prim(ki, Ri, ci, si, kj, Rj, cj, sj, margin):
    """Two primitives (sphere, capsule, box: kinds ki, kj; rotations R as 9-tuples, centres c,
    sizes s) closer than ``margin`` (coal's convention)."""
    if ki == BOX and kj == BOX:
        if margin <= 0.0:  # a tolerated touch: deeper than -margin is a collision, as coal judges it
            return _box_box(Ri, ci, si, Rj, cj, sj, -margin)
        return _box_box(Ri, ci, (si[0] + margin, si[1] + margin, si[2] + margin),
                        Rj, cj, (sj[0] + margin, sj[1] + margin, sj[2] + margin), 0.0)  # fmt: skip
    if ki == BOX:  # the capsule or sphere first
        ki, Ri, ci, si, kj, Rj, cj, sj = kj, Rj, cj, sj, ki, Ri, ci, si
    hl = si[1] if ki == CAPSULE else 0.0
    a0, a1, a2 = ci[0] - Ri[2] * hl, ci[1] - Ri[5] * hl, ci[2] - Ri[8] * hl
    b0, b1, b2 = ci[0] + Ri[2] * hl, ci[1] + Ri[5] * hl, ci[2] + Ri[8] * hl
    if kj != BOX:
        hm = sj[1] if kj == CAPSULE else 0.0
        r = si[0] + sj[0] + margin
        if r <= 0.0:
            return False
        d2 = _seg_seg(a0, a1, a2, b0, b1, b2, cj[0] - Rj[2] * hm, cj[1] - Rj[5] * hm, cj[2] - Rj[8] * hm,
                      cj[0] + Rj[2] * hm, cj[1] + Rj[5] * hm, cj[2] + Rj[8] * hm)  # fmt: skip
        return d2 < r * r
    d2 = _seg_box2(a0, a1, a2, b0, b1, b2, Rj, cj, sj)
    if d2 == 0.0:  # the segment reaches into the box: it penetrates by at least its radius
        return -si[0] < margin
    r = si[0] + margin
    return r > 0.0 and d2 < r * r


@njit(cache=True)
def pair_collides(G, i, j, margin):
    """Rows i and j closer than ``margin``; a cylinder (kind 3) collides only where both of its
    prisms do (their intersection holds it: conservative)."""
    ki, kj = int(G[i, G_KIND]), int(G[j, G_KIND])
    ci = (G[i, G_P], G[i, G_P + 1], G[i, G_P + 2])
    cj = (G[j, G_P], G[j, G_P + 1], G[j, G_P + 2])
    si = (G[i, G_SIZE], G[i, G_SIZE + 1], G[i, G_SIZE + 2])
    sj = (G[j, G_SIZE], G[j, G_SIZE + 1], G[j, G_SIZE + 2])
    ai = BOX if ki == CYL else ki
    aj = BOX if kj == CYL else kj
    for vi in range(2 if ki == CYL else 1):
        for vj in range(2 if kj == CYL else 1):
            if not _prim(ai, _rotation_of(G, i, vi == 1), ci, si, aj, _rotation_of(G, j, vj == 1), cj, sj, margin):
                return False
    return True


@njit(cache=True, inline="always")
def _sphere_off_box(G, e, h):
    """Row e's bounding sphere lies wholly outside box h."""
    d0, d1, d2 = G[e, G_P] - G[h, G_P], G[e, G_P + 1] - G[h, G_P + 1], G[e, G_P + 2] - G[h, G_P + 2]
    x = G[h, 0] * d0 + G[h, 3] * d1 + G[h, 6] * d2
    y = G[h, 1] * d0 + G[h, 4] * d1 + G[h, 7] * d2
    z = G[h, 2] * d0 + G[h, 5] * d1 + G[h, 8] * d2
    r = G[e, G_RADIUS]
    return _point_box2(x, y, z, G[h, G_SIZE], G[h, G_SIZE + 1], G[h, G_SIZE + 2]) > r * r


@njit(cache=True, inline="always")
def aabb(G, g, lo, hi):
    """The world AABB of row g (a cylinder as its square prisms: within r sqrt 2 of the axis)."""
    k = int(G[g, G_KIND])
    s0, s1, s2 = G[g, G_SIZE], G[g, G_SIZE + 1], G[g, G_SIZE + 2]
    for a in range(3):
        if k == SPHERE:
            e = s0
        elif k == CAPSULE:
            e = s0 + abs(G[g, 3 * a + 2]) * s1
        elif k == BOX:
            e = abs(G[g, 3 * a]) * s0 + abs(G[g, 3 * a + 1]) * s1 + abs(G[g, 3 * a + 2]) * s2
        else:
            z = G[g, 3 * a + 2]
            e = abs(z) * s2 + math.sqrt(max(1.0 - z * z, 0.0)) * s0 * 1.4142135623730951
        lo[g, a] = G[g, G_P + a] - e
        hi[g, a] = G[g, G_P + a] + e


@njit(cache=True, inline="always")
def boxes_overlap(alo, ahi, i, blo, bhi, j):
    """Box i of (alo, ahi) and box j of (blo, bhi) overlap; without branches (a mispredicted
    branch per test cost 10x)."""
    return (
        (ahi[i, 0] >= blo[j, 0])
        & (bhi[j, 0] >= alo[i, 0])
        & (ahi[i, 1] >= blo[j, 1])
        & (bhi[j, 1] >= alo[i, 1])
        & (ahi[i, 2] >= blo[j, 2])
        & (bhi[j, 2] >= alo[i, 2])
    )


@njit(cache=True, inline="always")
def _overlap(e, h, lo, hi):
    """The boxes of geometries e and h overlap."""
    return boxes_overlap(lo, hi, e, lo, hi, h)


@njit(cache=True)
def _exact(G, e, h):
    """Rows e and h collide (their boxes overlap): each one's bounding sphere against the other if a box first."""
    if G[h, G_KIND] >= BOX and _sphere_off_box(G, e, h):
        return False
    if G[e, G_KIND] >= BOX and _sphere_off_box(G, h, e):
        return False
    return pair_collides(G, e, h, min(G[e, G_MARGIN], G[h, G_MARGIN]))


@njit(cache=True, inline="always")
def grid_cells(lo, hi, k, grid):
    """The grid cells box k of (lo, hi) covers: x from i0 to i1, y from j0 to j1 (inclusive), and
    the grid's cells along y (grid: x0, y0, cell size, cells along x, cells along y)."""
    x0, y0, cell, nx, ny = grid[0], grid[1], grid[2], int(grid[3]), int(grid[4])
    i0 = max(int((lo[k, 0] - x0) / cell), 0)
    i1 = min(int((hi[k, 0] - x0) / cell), nx - 1)
    j0 = max(int((lo[k, 1] - y0) / cell), 0)
    j1 = min(int((hi[k, 1] - y0) / cell), ny - 1)
    return i0, i1, j0, j1, ny


@njit(cache=True, inline="always")
def _against_static(g, G, lo, hi, active_pair, grid, cells, items, stamp, token):
    """Row g against the static bodies: the large ones (tables, boards: ``items`` up to
    ``cells[0]``) each, the others in the grid cells its box covers (each body once)."""
    for k in range(cells[0]):
        s = items[k]
        if (active_pair[g, s] != 0) & _overlap(g, s, lo, hi):  # noqa: SIM102  (one branch-free test first: see _overlap)
            if _exact(G, g, s):
                return False
    i0, i1, j0, j1, ny = grid_cells(lo, hi, g, grid)
    for ci in range(i0, i1 + 1):
        for cj in range(j0, j1 + 1):
            c = ci * ny + cj + 1
            for k in range(cells[c], cells[c + 1]):
                s = items[k]
                if (active_pair[g, s] != 0) & _overlap(g, s, lo, hi):  # rare: then each body once
                    if stamp[s] == token:
                        continue
                    stamp[s] = token
                    if _exact(G, g, s):
                        return False
    return True


@njit(cache=True)
def forward_some(q, parents, jR, jp, jtype, jaxis, jq, affected, oR, op, tmp, tmp2):
    """``forward`` for the joints marked ``affected`` only (the others keep their poses)."""
    for j in range(1, parents.shape[0]):
        if not affected[j]:
            continue
        p = parents[j]
        if jtype[j] == REVOLUTE:
            _rot(jaxis[j], q[jq[j]], tmp)
            _mm(jR[j], tmp, tmp2)
            lp0, lp1, lp2 = jp[j, 0], jp[j, 1], jp[j, 2]
        else:
            d = q[jq[j]]
            for a in range(3):
                for b in range(3):
                    tmp2[a, b] = jR[j, a, b]
            lp0 = jp[j, 0] + d * (jR[j, 0, 0] * jaxis[j, 0] + jR[j, 0, 1] * jaxis[j, 1] + jR[j, 0, 2] * jaxis[j, 2])
            lp1 = jp[j, 1] + d * (jR[j, 1, 0] * jaxis[j, 0] + jR[j, 1, 1] * jaxis[j, 1] + jR[j, 1, 2] * jaxis[j, 2])
            lp2 = jp[j, 2] + d * (jR[j, 2, 0] * jaxis[j, 0] + jR[j, 2, 1] * jaxis[j, 1] + jR[j, 2, 2] * jaxis[j, 2])
        for a in range(3):
            for b in range(3):
                oR[j, a, b] = oR[p, a, 0] * tmp2[0, b] + oR[p, a, 1] * tmp2[1, b] + oR[p, a, 2] * tmp2[2, b]
            op[j, a] = op[p, a] + oR[p, a, 0] * lp0 + oR[p, a, 1] * lp1 + oR[p, a, 2] * lp2


@njit(cache=True)
def bisection_order(n_steps):
    """0 .. n_steps, ends first, then the midpoints of ever finer halves (breadth first)."""
    out = np.empty(n_steps + 1, dtype=np.int64)
    out[0] = n_steps
    count = 1
    if n_steps > 0:
        out[1] = 0
        count = 2
    lo = np.empty(n_steps + 1, dtype=np.int64)
    hi = np.empty(n_steps + 1, dtype=np.int64)
    head, tail = 0, 0
    if n_steps > 1:
        lo[0], hi[0] = 0, n_steps
        tail = 1
    while head < tail:
        a, b = lo[head], hi[head]
        head += 1
        m = (a + b) // 2
        out[count] = m
        count += 1
        if m - a > 1:
            lo[tail], hi[tail] = a, m
            tail += 1
        if b - m > 1:
            lo[tail], hi[tail] = m, b
            tail += 1
    return out
