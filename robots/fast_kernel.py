"""Compiled core of the fast collision checker (numba): forward kinematics, primitive tests,
whole edges (robots/fastcollide.py builds its tables; coal stays the reference).

Primitives: sphere, capsule (a segment and a radius), box (an oriented box). A pair collides
when its signed distance is below the pair's margin (coal's security margin: 0, or minus the
contact tolerance where a movable object is involved):

* sphere / capsule against sphere / capsule: the exact distance between the segments minus
  the radii;
* capsule / sphere against box: the exact distance from the segment to the box (a convex
  function of the segment's parameter, minimised by golden-section search to 1e-9 of its
  length) minus the radius; a segment inside the box counts as penetrating by its radius;
* box against box: the separating-axis test (15 axes) on the boxes grown by a positive
  margin or shrunk by |margin| / (2 sqrt 3) each for a negative one -- the shrink that no
  axis's projection can lose more than |margin| from, so a penetration deeper than |margin|
  is never missed (conservative).

Everything is conservative against coal: where coal says collision at a margin, so does this.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from robots.dls_kernel import _rotation as _rot  # the same axis-angle rotation as the numerical IK's

SPHERE, CAPSULE, BOX, CYL = 0, 1, 2, 3
REVOLUTE, PRISMATIC = 0, 1
SQRT3 = math.sqrt(3.0)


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
def place(oR, op, gjoint, gR, gp, moving, wR, wp):
    """World pose of every moving geometry (static ones keep the pose they were given)."""
    for g in range(gjoint.shape[0]):
        if not moving[g]:
            continue
        j = gjoint[g]
        for a in range(3):
            for b in range(3):
                wR[g, a, b] = oR[j, a, 0] * gR[g, 0, b] + oR[j, a, 1] * gR[g, 1, b] + oR[j, a, 2] * gR[g, 2, b]
            wp[g, a] = op[j, a] + oR[j, a, 0] * gp[g, 0] + oR[j, a, 1] * gp[g, 1] + oR[j, a, 2] * gp[g, 2]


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


# The primitive layer takes its arrays whole with indices (rotation R[r], centre C[c]) and
# scalars, never views: a view made per call (``wR[i]``) cost ~20 ns each, a capsule pair
# ~260 ns where its arithmetic is 9 ns. ``ws`` is scratch indexed directly for the same reason.


@njit(cache=True)
def _seg_box2(a0, a1, a2, b0, b1, b2, R, r, C, c, h0, h1, h2, ws):
    """Squared distance from segment a-b (world) to the box (rotation R[r], centre C[c], half
    sizes h), exact: along the segment the squared distance is a quadratic between the
    parameters where the point crosses a face's plane; each piece is minimised in closed form.
    ws[0:3] the start in the box frame, ws[3:6] the direction, ws[6:9] h, ws[10:18] the breaks."""
    x0, x1, x2 = a0 - C[c, 0], a1 - C[c, 1], a2 - C[c, 2]
    y0, y1, y2 = b0 - C[c, 0], b1 - C[c, 1], b2 - C[c, 2]
    for i in range(3):
        ws[i] = R[r, 0, i] * x0 + R[r, 1, i] * x1 + R[r, 2, i] * x2
        ws[3 + i] = R[r, 0, i] * y0 + R[r, 1, i] * y1 + R[r, 2, i] * y2 - ws[i]
    ws[6], ws[7], ws[8] = h0, h1, h2
    ws[10] = 0.0
    ws[11] = 1.0
    n = 2
    for i in range(3):
        if abs(ws[3 + i]) > 1e-15:
            for sgn in (-1.0, 1.0):
                t = (sgn * ws[6 + i] - ws[i]) / ws[3 + i]
                if 0.0 < t < 1.0:
                    ws[10 + n] = t
                    n += 1
    for x in range(1, n):  # insertion sort of at most 8 values
        v = ws[10 + x]
        y = x - 1
        while y >= 0 and ws[10 + y] > v:
            ws[10 + y + 1] = ws[10 + y]
            y -= 1
        ws[10 + y + 1] = v
    A0, A1, A2, D0, D1, D2 = ws[0], ws[1], ws[2], ws[3], ws[4], ws[5]
    best = min(_point_box2(A0, A1, A2, h0, h1, h2), _point_box2(A0 + D0, A1 + D1, A2 + D2, h0, h1, h2))
    for k in range(n - 1):
        t0, t1 = ws[10 + k], ws[10 + k + 1]
        tm = 0.5 * (t0 + t1)
        num = 0.0
        den = 0.0
        for i in range(3):
            pm = ws[i] + tm * ws[3 + i]
            if pm > ws[6 + i]:
                num += (ws[i] - ws[6 + i]) * ws[3 + i]
                den += ws[3 + i] * ws[3 + i]
            elif pm < -ws[6 + i]:
                num += (ws[i] + ws[6 + i]) * ws[3 + i]
                den += ws[3 + i] * ws[3 + i]
        t = min(max(-num / den, t0), t1) if den > 0.0 else tm
        best = min(best, _point_box2(A0 + t * D0, A1 + t * D1, A2 + t * D2, h0, h1, h2))
    return best


@njit(cache=True)
def _box_box(R1, r1, C1, c1, h10, h11, h12, R2, r2, C2, c2, h20, h21, h22, ws):
    """True when two oriented boxes overlap (separating-axis test, 15 axes). ws[20:29] the
    relative rotation, ws[29:38] its absolute values, ws[38:41] the offset, ws[41:47] the sizes."""
    ws[41], ws[42], ws[43], ws[44], ws[45], ws[46] = h10, h11, h12, h20, h21, h22
    for i in range(3):
        for j in range(3):
            v = R1[r1, 0, i] * R2[r2, 0, j] + R1[r1, 1, i] * R2[r2, 1, j] + R1[r1, 2, i] * R2[r2, 2, j]
            ws[20 + 3 * i + j] = v
            ws[29 + 3 * i + j] = abs(v) + 1e-12
    d0, d1, d2 = C2[c2, 0] - C1[c1, 0], C2[c2, 1] - C1[c1, 1], C2[c2, 2] - C1[c1, 2]
    for i in range(3):
        ws[38 + i] = R1[r1, 0, i] * d0 + R1[r1, 1, i] * d1 + R1[r1, 2, i] * d2
    for i in range(3):
        if abs(ws[38 + i]) > ws[41 + i] + h20 * ws[29 + 3 * i] + h21 * ws[29 + 3 * i + 1] + h22 * ws[29 + 3 * i + 2]:
            return False
    for j in range(3):
        if (
            abs(ws[38] * ws[20 + j] + ws[39] * ws[23 + j] + ws[40] * ws[26 + j])
            > h10 * ws[29 + j] + h11 * ws[32 + j] + h12 * ws[35 + j] + ws[44 + j]
        ):
            return False
    for i in range(3):
        i1, i2 = (i + 1) % 3, (i + 2) % 3
        for j in range(3):
            j1, j2 = (j + 1) % 3, (j + 2) % 3
            ra = ws[41 + i1] * ws[29 + 3 * i2 + j] + ws[41 + i2] * ws[29 + 3 * i1 + j]
            rb = ws[44 + j1] * ws[29 + 3 * i + j2] + ws[44 + j2] * ws[29 + 3 * i + j1]
            if abs(ws[38 + i2] * ws[20 + 3 * i1 + j] - ws[38 + i1] * ws[20 + 3 * i2 + j]) > ra + rb:
                return False
    return True


@njit(cache=True)
def _prim(ki, i, Ri, ri, kj, j, Rj, rj, size, wp, margin, ws):
    """Primitives i and j (sphere, capsule, box: kinds ki, kj; rotations Ri[ri], Rj[rj]; centres
    wp[i], wp[j]; sizes size[i], size[j]) closer than ``margin`` (coal's convention)."""
    if ki == BOX and kj == BOX:
        s = margin if margin > 0.0 else margin / (2.0 * SQRT3)
        return _box_box(Ri, ri, wp, i, max(size[i, 0] + s, 0.0), max(size[i, 1] + s, 0.0), max(size[i, 2] + s, 0.0),
                        Rj, rj, wp, j, max(size[j, 0] + s, 0.0), max(size[j, 1] + s, 0.0), max(size[j, 2] + s, 0.0), ws)  # fmt: skip
    if ki == BOX:  # the capsule or sphere first: swap
        return _prim(kj, j, Rj, rj, ki, i, Ri, ri, size, wp, margin, ws)
    hl = size[i, 1] if ki == CAPSULE else 0.0
    a0, a1, a2 = wp[i, 0] - Ri[ri, 0, 2] * hl, wp[i, 1] - Ri[ri, 1, 2] * hl, wp[i, 2] - Ri[ri, 2, 2] * hl
    b0, b1, b2 = wp[i, 0] + Ri[ri, 0, 2] * hl, wp[i, 1] + Ri[ri, 1, 2] * hl, wp[i, 2] + Ri[ri, 2, 2] * hl
    if kj != BOX:
        hm = size[j, 1] if kj == CAPSULE else 0.0
        r = size[i, 0] + size[j, 0] + margin
        if r <= 0.0:
            return False
        d2 = _seg_seg(a0, a1, a2, b0, b1, b2, wp[j, 0] - Rj[rj, 0, 2] * hm, wp[j, 1] - Rj[rj, 1, 2] * hm, wp[j, 2] - Rj[rj, 2, 2] * hm,
                      wp[j, 0] + Rj[rj, 0, 2] * hm, wp[j, 1] + Rj[rj, 1, 2] * hm, wp[j, 2] + Rj[rj, 2, 2] * hm)  # fmt: skip
        return d2 < r * r
    d2 = _seg_box2(a0, a1, a2, b0, b1, b2, Rj, rj, wp, j, size[j, 0], size[j, 1], size[j, 2], ws)
    if d2 == 0.0:  # the segment reaches into the box: it penetrates by at least its radius
        return -size[i, 0] < margin
    r = size[i, 0] + margin
    return r > 0.0 and d2 < r * r


_C45 = math.cos(math.pi / 4)


@njit(cache=True)
def _turned(R, i, out, k):
    """R[i] turned by 45 deg about its own z axis into out[k] (a cylinder's second prism)."""
    for a in range(3):
        out[k, a, 0] = _C45 * R[i, a, 0] + _C45 * R[i, a, 1]
        out[k, a, 1] = -_C45 * R[i, a, 0] + _C45 * R[i, a, 1]
        out[k, a, 2] = R[i, a, 2]


@njit(cache=True)
def pair_collides(i, j, margin, kind, size, wR, wp, ws, turned):
    """The pair's primitives closer than ``margin``; a cylinder (kind 3) collides only where both
    of its prisms do (their intersection holds it: conservative). ``turned``: (2, 3, 3) scratch."""
    ki, kj = kind[i], kind[j]
    if ki != CYL and kj != CYL:
        return _prim(ki, i, wR, i, kj, j, wR, j, size, wp, margin, ws)
    _turned(wR, i, turned, 0)
    _turned(wR, j, turned, 1)
    ai = BOX if ki == CYL else ki
    aj = BOX if kj == CYL else kj
    for vi in range(2 if ki == CYL else 1):
        for vj in range(2 if kj == CYL else 1):
            hit = _prim(ai, i, turned if vi else wR, 0 if vi else i, aj, j, turned if vj else wR, 1 if vj else j, size, wp, margin, ws)
            if not hit:
                return False
    return True


@njit(cache=True, inline="always")
def _sphere_off_box(e, r, h, wR, wp, size):
    """The sphere (centre wp[e], radius r) lies wholly outside box h (rotation wR[h], centre wp[h], half sizes size[h])."""
    d0, d1, d2 = wp[e, 0] - wp[h, 0], wp[e, 1] - wp[h, 1], wp[e, 2] - wp[h, 2]
    x = wR[h, 0, 0] * d0 + wR[h, 1, 0] * d1 + wR[h, 2, 0] * d2
    y = wR[h, 0, 1] * d0 + wR[h, 1, 1] * d1 + wR[h, 2, 1] * d2
    z = wR[h, 0, 2] * d0 + wR[h, 1, 2] * d1 + wR[h, 2, 2] * d2
    return _point_box2(x, y, z, size[h, 0], size[h, 1], size[h, 2]) > r * r


@njit(cache=True, inline="always")
def aabb(g, kind, size, wR, wp, lo, hi):
    """The world AABB of geometry g (a cylinder as its square prisms: within r sqrt 2 of the axis)."""
    k = kind[g]
    for a in range(3):
        if k == SPHERE:
            e = size[g, 0]
        elif k == CAPSULE:
            e = size[g, 0] + abs(wR[g, a, 2]) * size[g, 1]
        elif k == BOX:
            e = abs(wR[g, a, 0]) * size[g, 0] + abs(wR[g, a, 1]) * size[g, 1] + abs(wR[g, a, 2]) * size[g, 2]
        else:
            e = abs(wR[g, a, 2]) * size[g, 2] + math.sqrt(max(1.0 - wR[g, a, 2] * wR[g, a, 2], 0.0)) * size[g, 0] * 1.4142135623730951
        lo[g, a] = wp[g, a] - e
        hi[g, a] = wp[g, a] + e


@njit(cache=True, inline="always")
def _overlap(e, h, lo, hi):
    """The boxes of e and h overlap; without branches (a mispredicted branch per test cost 10x)."""
    return (
        (hi[e, 0] >= lo[h, 0])
        & (hi[h, 0] >= lo[e, 0])
        & (hi[e, 1] >= lo[h, 1])
        & (hi[h, 1] >= lo[e, 1])
        & (hi[e, 2] >= lo[h, 2])
        & (hi[h, 2] >= lo[e, 2])
    )


@njit(cache=True)
def _exact(e, h, kind, size, radius, wR, wp, margin_of, ws, turned):
    """The pair collides (its boxes overlap): the other's bounding sphere against a box first."""
    if kind[h] >= BOX and _sphere_off_box(e, radius[e], h, wR, wp, size):
        return False
    if kind[e] >= BOX and _sphere_off_box(h, radius[h], e, wR, wp, size):
        return False
    return pair_collides(e, h, min(margin_of[e], margin_of[h]), kind, size, wR, wp, ws, turned)


@njit(cache=True, inline="always")
def _against_static(g, kind, size, radius, wR, wp, lo, hi, active_pair, margin_of, grid, cells, items, stamp, token, ws, turned):
    """Geometry g against the static bodies: the large ones (tables, boards: ``items`` up to
    ``cells[0]``) each, the others in the grid cells its box covers (each body once)."""
    for k in range(cells[0]):
        s = items[k]
        if active_pair[g, s] & _overlap(g, s, lo, hi):  # noqa: SIM102  (one branch-free test first: see _overlap)
            if _exact(g, s, kind, size, radius, wR, wp, margin_of, ws, turned):
                return False
    x0, y0, cell, nx, ny = grid[0], grid[1], grid[2], int(grid[3]), int(grid[4])
    i0 = max(int((lo[g, 0] - x0) / cell), 0)
    i1 = min(int((hi[g, 0] - x0) / cell), nx - 1)
    j0 = max(int((lo[g, 1] - y0) / cell), 0)
    j1 = min(int((hi[g, 1] - y0) / cell), ny - 1)
    for ci in range(i0, i1 + 1):
        for cj in range(j0, j1 + 1):
            c = ci * ny + cj + 1
            for k in range(cells[c], cells[c + 1]):
                s = items[k]
                if active_pair[g, s] & _overlap(g, s, lo, hi):  # rare: then each body once
                    if stamp[s] == token:
                        continue
                    stamp[s] = token
                    if _exact(g, s, kind, size, radius, wR, wp, margin_of, ws, turned):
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
