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


@njit(cache=True)
def _seg_box2(a0, a1, a2, b0, b1, b2, R, c, h, ws):
    """Squared distance from segment a-b (world) to the box (rotation R, centre c, half sizes h),
    exact: along the segment the squared distance is a quadratic between the parameters where
    the point crosses a face's plane; each piece is minimised in closed form."""
    A = ws[0:3]
    D = ws[3:6]
    T = ws[6:14]
    for i in range(3):
        A[i] = R[0, i] * (a0 - c[0]) + R[1, i] * (a1 - c[1]) + R[2, i] * (a2 - c[2])
        D[i] = R[0, i] * (b0 - c[0]) + R[1, i] * (b1 - c[1]) + R[2, i] * (b2 - c[2]) - A[i]
    n = 0
    T[n] = 0.0
    n += 1
    T[n] = 1.0
    n += 1
    for i in range(3):
        if abs(D[i]) > 1e-15:
            for sgn in (-1.0, 1.0):
                t = (sgn * h[i] - A[i]) / D[i]
                if 0.0 < t < 1.0:
                    T[n] = t
                    n += 1
    for x in range(1, n):  # insertion sort of at most 8 values
        v = T[x]
        y = x - 1
        while y >= 0 and T[y] > v:
            T[y + 1] = T[y]
            y -= 1
        T[y + 1] = v
    best = 1e300
    for k in range(n - 1):
        t0, t1 = T[k], T[k + 1]
        tm = 0.5 * (t0 + t1)
        num = 0.0
        den = 0.0
        for i in range(3):
            pm = A[i] + tm * D[i]
            if pm > h[i]:
                num += (A[i] - h[i]) * D[i]
                den += D[i] * D[i]
            elif pm < -h[i]:
                num += (A[i] + h[i]) * D[i]
                den += D[i] * D[i]
        t = min(max(-num / den, t0), t1) if den > 0.0 else tm
        f = _point_box2(A[0] + t * D[0], A[1] + t * D[1], A[2] + t * D[2], h[0], h[1], h[2])
        if f < best:
            best = f
    f = _point_box2(A[0], A[1], A[2], h[0], h[1], h[2])
    if f < best:
        best = f
    f = _point_box2(A[0] + D[0], A[1] + D[1], A[2] + D[2], h[0], h[1], h[2])
    if f < best:
        best = f
    return best


@njit(cache=True)
def _box_box(R1, c1, h1, R2, c2, h2, ws):
    """True when two oriented boxes overlap (separating-axis test, 15 axes)."""
    Rr = ws[16:25]
    Ab = ws[25:34]
    t = ws[34:37]
    for i in range(3):
        for j in range(3):
            v = R1[0, i] * R2[0, j] + R1[1, i] * R2[1, j] + R1[2, i] * R2[2, j]
            Rr[3 * i + j] = v
            Ab[3 * i + j] = abs(v) + 1e-12
    for i in range(3):
        t[i] = R1[0, i] * (c2[0] - c1[0]) + R1[1, i] * (c2[1] - c1[1]) + R1[2, i] * (c2[2] - c1[2])
    for i in range(3):
        if abs(t[i]) > h1[i] + h2[0] * Ab[3 * i] + h2[1] * Ab[3 * i + 1] + h2[2] * Ab[3 * i + 2]:
            return False
    for j in range(3):
        if abs(t[0] * Rr[j] + t[1] * Rr[3 + j] + t[2] * Rr[6 + j]) > h1[0] * Ab[j] + h1[1] * Ab[3 + j] + h1[2] * Ab[6 + j] + h2[j]:
            return False
    for i in range(3):
        i1, i2 = (i + 1) % 3, (i + 2) % 3
        for j in range(3):
            j1, j2 = (j + 1) % 3, (j + 2) % 3
            ra = h1[i1] * Ab[3 * i2 + j] + h1[i2] * Ab[3 * i1 + j]
            rb = h2[j1] * Ab[3 * i + j2] + h2[j2] * Ab[3 * i + j1]
            if abs(t[i2] * Rr[3 * i1 + j] - t[i1] * Rr[3 * i2 + j]) > ra + rb:
                return False
    return True


@njit(cache=True)
def _prim(ki, si, Ri, ci, kj, sj, Rj, cj, margin, ws):
    """Two primitives (sphere, capsule, box) closer than ``margin`` (coal's convention)."""
    if ki == BOX and kj == BOX:
        s = margin if margin > 0.0 else margin / (2.0 * SQRT3)
        hi_ = ws[40:43]
        hj_ = ws[43:46]
        for k in range(3):
            hi_[k] = max(si[k] + s, 0.0)
            hj_[k] = max(sj[k] + s, 0.0)
        return _box_box(Ri, ci, hi_, Rj, cj, hj_, ws)
    if ki == BOX:  # the capsule or sphere first: swap
        ki, si, Ri, ci, kj, sj, Rj, cj = kj, sj, Rj, cj, ki, si, Ri, ci
    hl = si[1] if ki == CAPSULE else 0.0
    a0, a1, a2 = ci[0] - Ri[0, 2] * hl, ci[1] - Ri[1, 2] * hl, ci[2] - Ri[2, 2] * hl
    b0, b1, b2 = ci[0] + Ri[0, 2] * hl, ci[1] + Ri[1, 2] * hl, ci[2] + Ri[2, 2] * hl
    if kj != BOX:
        hm = sj[1] if kj == CAPSULE else 0.0
        r = si[0] + sj[0] + margin
        if r <= 0.0:
            return False
        d2 = _seg_seg(a0, a1, a2, b0, b1, b2, cj[0] - Rj[0, 2] * hm, cj[1] - Rj[1, 2] * hm, cj[2] - Rj[2, 2] * hm,
                      cj[0] + Rj[0, 2] * hm, cj[1] + Rj[1, 2] * hm, cj[2] + Rj[2, 2] * hm)  # fmt: skip
        return d2 < r * r
    d2 = _seg_box2(a0, a1, a2, b0, b1, b2, Rj, cj, sj, ws)
    if d2 == 0.0:  # the segment reaches into the box: it penetrates by at least its radius
        return -si[0] < margin
    r = si[0] + margin
    return r > 0.0 and d2 < r * r


_C45 = math.cos(math.pi / 4)


@njit(cache=True)
def _turned(R, out):
    """R turned by 45 deg about its own z axis (a cylinder's second prism)."""
    for a in range(3):
        out[a, 0] = _C45 * R[a, 0] + _C45 * R[a, 1]
        out[a, 1] = -_C45 * R[a, 0] + _C45 * R[a, 1]
        out[a, 2] = R[a, 2]


@njit(cache=True)
def pair_collides(i, j, margin, kind, size, wR, wp, ws, turned):
    """The pair's primitives closer than ``margin``; a cylinder (kind 3) collides only where both
    of its prisms do (their intersection holds it: conservative). ``turned``: (2, 3, 3) scratch."""
    ki, kj = kind[i], kind[j]
    if ki != CYL and kj != CYL:
        return _prim(ki, size[i], wR[i], wp[i], kj, size[j], wR[j], wp[j], margin, ws)
    _turned(wR[i], turned[0])
    _turned(wR[j], turned[1])
    ai = BOX if ki == CYL else ki
    aj = BOX if kj == CYL else kj
    for vi in range(2 if ki == CYL else 1):
        for vj in range(2 if kj == CYL else 1):
            if not _prim(ai, size[i], turned[0] if vi else wR[i], wp[i], aj, size[j], turned[1] if vj else wR[j], wp[j], margin, ws):
                return False
    return True


@njit(cache=True, inline="always")
def _sphere_off_box(c, r, R, p, h):
    """The sphere (centre c, radius r) lies wholly outside the box (rotation R, centre p, half sizes h)."""
    x = R[0, 0] * (c[0] - p[0]) + R[1, 0] * (c[1] - p[1]) + R[2, 0] * (c[2] - p[2])
    y = R[0, 1] * (c[0] - p[0]) + R[1, 1] * (c[1] - p[1]) + R[2, 1] * (c[2] - p[2])
    z = R[0, 2] * (c[0] - p[0]) + R[1, 2] * (c[1] - p[1]) + R[2, 2] * (c[2] - p[2])
    return _point_box2(x, y, z, h[0], h[1], h[2]) > r * r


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
    if kind[h] >= BOX and _sphere_off_box(wp[e], radius[e], wR[h], wp[h], size[h]):
        return False
    if kind[e] >= BOX and _sphere_off_box(wp[h], radius[h], wR[e], wp[e], size[e]):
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
def bodies_free(update, kind, size, radius, wR, wp, lo, hi, active_pair, margin_of, mm_pairs, grid, cells, items, stamp, token, ws, turned):
    """The geometries marked ``update`` (their boxes recomputed) against the static bodies (a
    uniform grid over x, y: the cost follows the bodies near the robot, not how many the scene
    has) and every active pair of moving geometries with one of them among it."""
    n = kind.shape[0]
    for g in range(n):
        if update[g]:
            aabb(g, kind, size, wR, wp, lo, hi)
    for k in range(mm_pairs.shape[0]):
        e, h = mm_pairs[k, 0], mm_pairs[k, 1]
        if (update[e] | update[h]) & _overlap(e, h, lo, hi):  # noqa: SIM102  (one branch-free test first: see _overlap)
            if _exact(e, h, kind, size, radius, wR, wp, margin_of, ws, turned):
                return False
    for g in range(n):
        if update[g]:
            token[0] += 1
            if not _against_static(
                g, kind, size, radius, wR, wp, lo, hi, active_pair, margin_of, grid, cells, items, stamp, token[0], ws, turned
            ):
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
def state_free(q, parents, jR, jp, jtype, jaxis, jq, gjoint, gR, gp, moving, kind, size, radius, lo, hi, active_pair, margin_of, mm_pairs,
               grid, cells, items, stamp, token, oR, op, wR, wp, tmp, tmp2):  # fmt: skip
    """No active pair collides at pinocchio's q: forward kinematics, then every moving body."""
    forward(q, parents, jR, jp, jtype, jaxis, jq, oR, op, tmp, tmp2)
    place(oR, op, gjoint, gR, gp, moving, wR, wp)
    ws = np.empty(48)
    turned = np.empty((2, 3, 3))
    return bodies_free(
        moving, kind, size, radius, wR, wp, lo, hi, active_pair, margin_of, mm_pairs, grid, cells, items, stamp, token, ws, turned
    )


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


@njit(cache=True)
def edge_free(qa, qb, n_steps, cols, q_full, parents, jR, jp, jtype, jaxis, jq, gjoint, gR, gp, moving, kind, size, radius, lo, hi,
              active_pair, margin_of, mm_pairs, grid, cells, items, stamp, token, oR, op, wR, wp, tmp, tmp2, checked):  # fmt: skip
    """Every state of the edge qa -> qb at n_steps + 1 points free, visited in bisection order
    (ends first, then the midpoints of ever finer halves), stopping at the first collision.
    ``cols``: the pinocchio q indices the edge's values go to (the rest from q_full). Only the
    joints the edge moves, and what hangs on them, are recomputed per state; the bodies that
    stand still along it are checked once."""
    q = q_full.copy()
    nj = parents.shape[0]
    affected = np.zeros(nj, dtype=np.bool_)
    for j in range(1, nj):
        for c in range(cols.shape[0]):
            if jq[j] == cols[c]:
                affected[j] = True
        if affected[parents[j]]:
            affected[j] = True
    ng = gjoint.shape[0]
    update = np.zeros(ng, dtype=np.bool_)
    still = np.zeros(ng, dtype=np.bool_)
    for g in range(ng):
        update[g] = moving[g] and affected[gjoint[g]]
        still[g] = moving[g] and not update[g]
    forward(q, parents, jR, jp, jtype, jaxis, jq, oR, op, tmp, tmp2)
    place(oR, op, gjoint, gR, gp, moving, wR, wp)
    for g in range(ng):
        if still[g]:
            aabb(g, kind, size, wR, wp, lo, hi)
    steps = bisection_order(n_steps)
    ws = np.empty(48)
    turned = np.empty((2, 3, 3))
    for c in range(steps.shape[0]):
        u = steps[c] / n_steps if n_steps > 0 else 0.0
        for i in range(cols.shape[0]):
            q[cols[i]] = qa[i] + u * (qb[i] - qa[i])
        checked[0] += 1
        forward_some(q, parents, jR, jp, jtype, jaxis, jq, affected, oR, op, tmp, tmp2)
        place(oR, op, gjoint, gR, gp, update, wR, wp)
        # what stands still along the edge, once (pairs among them never change)
        if c == 0 and not bodies_free(
            still, kind, size, radius, wR, wp, lo, hi, active_pair, margin_of, mm_pairs, grid, cells, items, stamp, token, ws, turned
        ):
            return False
        if not bodies_free(
            update, kind, size, radius, wR, wp, lo, hi, active_pair, margin_of, mm_pairs, grid, cells, items, stamp, token, ws, turned
        ):
            return False
    return True
