"""Whole edges through the fast core with the robot as rigid bodies (issue 14).

Along an edge only the joints it moves turn, so everything between two of them is one rigid
body: a hand with its fingers hangs rigidly on the wrist when the arm moves. Per edge, forward
kinematics runs once (at the edge's start) and gives every geometry's pose relative to the
moving joint it hangs on (its body's *anchor*); pairs inside one body, and the bodies hanging on
no moving joint (torso, head), are checked once. Per state: one rotation per anchor, the
geometries' poses from it, and a three-level broad phase in front of the exact tests of
``robots/fast_kernel.py`` -- a *tree*'s box (the bodies on one top-level moving joint: an arm),
a body's box, a geometry's box (each the union of the ones below: no pair is ever culled that
the geometries' boxes would let through).

The tables travel packed -- three flat arrays for the world (floats, integers, the active-pair
matrix as bytes) and two for the edge's plan -- because a numba call costs ~0.1 us per array
argument: 35 arrays were 3 us a call, more than checking a dozen states (robots/fastcollide.py packs them).
"""

from __future__ import annotations

import math

import numpy as np

from robots import fast_kernel as K
from robots import fast_lanes as FL
from robots.dls_kernel import _rotation as _rot
from robots.jit import njit

# world slots: floats
(F_JR, F_JP, F_JAXIS, F_GR, F_GP, F_G, F_GRID, F_OR, F_OP, F_LO, F_HI, F_TMP) = range(12)
# world slots: integers
(I_PARENTS, I_JTYPE, I_JQ, I_GJOINT, I_MOVING, I_MMPAIRS, I_CELLS, I_ITEMS, I_STAMP, I_TOKEN, I_CHECKED, I_LAST, I_LANES) = range(12, 25)
WORLD = (12, 25)  # a world pack: float slots, all slots
# I_LANES: [1: edges of MIN_STATES states or more go through robots/fast_lanes.py, 0: state by state;
#           the candidates a batch may write]
# plan slots: floats (P_L .. P_LA: the lanes' rows, robots/fast_lanes.py)
(P_PRER, P_PREP, P_AR, P_AP, P_RELR, P_RELP, P_GLO, P_GHI, P_TLO, P_THI, P_FIXQ, P_L, P_LB, P_LT, P_LA) = range(15)
# plan slots: integers
(Q_COLS, Q_ANC_JOINT, Q_ANC_COL, Q_ANC_PAR, Q_GRP_START, Q_GRP_ITEMS, Q_TREE_START, Q_TREE_ITEMS, Q_ONCE, Q_GP, Q_GP_START, Q_GP_ITEMS,
 Q_STILL, Q_FIXED, Q_STATE, Q_SLOT) = range(15, 31)  # fmt: skip
PLAN = (15, 31)  # a plan pack: float slots, all slots
# Q_STATE: [the plan's id, 1 when its set-up is current, 1 when what it checks once is free,
#           1 when the still geometries' lane rows are current]
# Q_SLOT: each geometry's lane row (the grouped ones in grp_items' order, then the still ones; -1: static)

# The edge kernel (_set_up, edge_free, polyline_free) is compiled by a call after each
# definition rather than by a decorator: mutmut leaves decorated functions alone, and `make
# mutation` mutates these three with numba's JIT off (tests/mutation/kernel.py). The same
# compiled code either way.


@njit(cache=True)
def _f1(F, N, s):
    o, n = N[2 * s], N[2 * s + 1]
    return F[o : o + n]


@njit(cache=True)
def _f3(F, N, s):
    o, n = N[2 * s], N[2 * s + 1]
    return F[o : o + 3 * n].reshape((n, 3))


@njit(cache=True)
def _f33(F, N, s):
    o, n = N[2 * s], N[2 * s + 1]
    return F[o : o + 9 * n].reshape((n, 3, 3))


@njit(cache=True)
def _i1(N, s):
    o, n = N[2 * s], N[2 * s + 1]
    return N[o : o + n]


@njit(cache=True)
def _i2(N, s):
    o, n = N[2 * s], N[2 * s + 1]
    return N[o : o + 2 * n].reshape((n, 2))


@njit(cache=True)
def _grow(lo, hi, k, glo, ghi, g):
    for a in range(3):
        lo[k, a] = min(lo[k, a], glo[g, a])
        hi[k, a] = max(hi[k, a], ghi[g, a])


@njit(cache=True)
def _empty(lo, hi, k):
    for a in range(3):
        lo[k, a] = math.inf
        hi[k, a] = -math.inf


@njit(cache=True)
def _fl(F, N, s, cols):
    o, n = N[2 * s], N[2 * s + 1]
    return F[o : o + cols * FL.LANES * n].reshape((n, cols, FL.LANES))


@njit(cache=True)
def _fg(F, N, s):
    o, n = N[2 * s], N[2 * s + 1]
    return F[o : o + K.GEOM_COLS * n].reshape((n, K.GEOM_COLS))


@njit(cache=True)
def _world(F, N):
    """The geometry rows and the static bodies' lookup (list, grid, stamps) of a world pack."""
    return _fg(F, N, F_G), _f1(F, N, F_GRID), _i1(N, I_CELLS), _i1(N, I_ITEMS), _i1(N, I_STAMP), _i1(N, I_TOKEN)


def _set_up(qa, q_full, F, N, B, PF, PN):
    """Forward kinematics at qa; each anchor's pose relative to its parent anchor and each
    geometry's relative to its anchor; the still bodies' box; then what stays the same along
    every edge of the plan, checked: pairs inside a body, the still bodies against the static
    ones. True when those are free."""
    parents, jtype, jq, gjoint, moving = _i1(N, I_PARENTS), _i1(N, I_JTYPE), _i1(N, I_JQ), _i1(N, I_GJOINT), _i1(N, I_MOVING)
    jR, jp, jaxis, gR, gp = _f33(F, N, F_JR), _f3(F, N, F_JP), _f3(F, N, F_JAXIS), _f33(F, N, F_GR), _f3(F, N, F_GP)
    G, grid, cells, items, stamp, token = _world(F, N)
    oR, op, lo, hi, tmp = _f33(F, N, F_OR), _f3(F, N, F_OP), _f3(F, N, F_LO), _f3(F, N, F_HI), _f33(F, N, F_TMP)
    m = G.shape[0]
    active = B.reshape((m, m))
    cols, anc_joint, anc_par, grp_start, grp_items = (
        _i1(PN, Q_COLS),
        _i1(PN, Q_ANC_JOINT),
        _i1(PN, Q_ANC_PAR),
        _i1(PN, Q_GRP_START),
        _i1(PN, Q_GRP_ITEMS),
    )
    once, still = _i2(PN, Q_ONCE), _i1(PN, Q_STILL)
    preR, prep, relR, relp = _f33(PF, PN, P_PRER), _f3(PF, PN, P_PREP), _f33(PF, PN, P_RELR), _f3(PF, PN, P_RELP)
    glo, ghi = _f3(PF, PN, P_GLO), _f3(PF, PN, P_GHI)
    rot = tmp[2]
    vec = tmp[5, 0]
    q = q_full.copy()
    for i in range(cols.shape[0]):
        q[cols[i]] = qa[i]
    K.forward(q, parents, jR, jp, jtype, jaxis, jq, oR, op, tmp[3], tmp[4])
    K.place(oR, op, gjoint, gR, gp, moving, G)
    for k in range(anc_joint.shape[0]):
        j = anc_joint[k]
        P = parents[j]
        A = anc_par[k]
        for r in range(3):  # the parent's pose times the joint's placement, relative to the parent anchor
            for c in range(3):
                rot[r, c] = oR[P, r, 0] * jR[j, 0, c] + oR[P, r, 1] * jR[j, 1, c] + oR[P, r, 2] * jR[j, 2, c]
            vec[r] = op[P, r] + oR[P, r, 0] * jp[j, 0] + oR[P, r, 1] * jp[j, 1] + oR[P, r, 2] * jp[j, 2]
        if A < 0:
            for r in range(3):
                for c in range(3):
                    preR[k, r, c] = rot[r, c]
                prep[k, r] = vec[r]
        else:
            a = anc_joint[A]
            for r in range(3):
                for c in range(3):
                    preR[k, r, c] = oR[a, 0, r] * rot[0, c] + oR[a, 1, r] * rot[1, c] + oR[a, 2, r] * rot[2, c]
                prep[k, r] = oR[a, 0, r] * (vec[0] - op[a, 0]) + oR[a, 1, r] * (vec[1] - op[a, 1]) + oR[a, 2, r] * (vec[2] - op[a, 2])
        for x in range(grp_start[k], grp_start[k + 1]):
            g = grp_items[x]
            for r in range(3):
                for c in range(3):
                    relR[g, r, c] = oR[j, 0, r] * G[g, c] + oR[j, 1, r] * G[g, 3 + c] + oR[j, 2, r] * G[g, 6 + c]
                relp[g, r] = (
                    oR[j, 0, r] * (G[g, K.G_P] - op[j, 0])
                    + oR[j, 1, r] * (G[g, K.G_P + 1] - op[j, 1])
                    + oR[j, 2, r] * (G[g, K.G_P + 2] - op[j, 2])
                )
    for g in range(m):
        if moving[g]:
            K.aabb(G, g, lo, hi)
    na = anc_joint.shape[0]
    _empty(glo, ghi, na)  # the still bodies' box: fixed along the edge
    for x in range(still.shape[0]):
        _grow(glo, ghi, na, lo, hi, still[x])
    for x in range(once.shape[0]):
        e, h = once[x, 0], once[x, 1]
        if K._overlap(e, h, lo, hi):  # noqa: SIM102
            if K._exact(G, e, h):
                return False
    for x in range(still.shape[0]):
        token[0] += 1
        if not K._against_static(still[x], G, lo, hi, active, grid, cells, items, stamp, token[0]):
            return False
    return True


_set_up = njit(cache=True)(_set_up)  # pragma: no mutate


@njit(cache=True)
def _lanes(Q, F, N, B, PF, PN):
    """The first row of Q (states: values of the plan's columns) that collides, -1 when none
    does, -2 when a batch had more candidates than it holds: robots/fast_lanes.py, LANES
    states at a time (the plan's set-up current and free)."""
    jtype, jaxis = _i1(N, I_JTYPE), _f3(F, N, F_JAXIS)
    G, grid, cells, items, stamp, token = _world(F, N)
    lo, hi, checked, lanes = _f3(F, N, F_LO), _f3(F, N, F_HI), _i1(N, I_CHECKED), _i1(N, I_LANES)
    m = G.shape[0]
    anc_joint, anc_col, anc_par = _i1(PN, Q_ANC_JOINT), _i1(PN, Q_ANC_COL), _i1(PN, Q_ANC_PAR)
    grp_start, grp_items, tree_start, tree_items = _i1(PN, Q_GRP_START), _i1(PN, Q_GRP_ITEMS), _i1(PN, Q_TREE_START), _i1(PN, Q_TREE_ITEMS)
    gpairs, gp_start, gp_items = _i2(PN, Q_GP), _i1(PN, Q_GP_START), _i2(PN, Q_GP_ITEMS)
    preR, prep, relR, relp = _f33(PF, PN, P_PRER), _f3(PF, PN, P_PREP), _f33(PF, PN, P_RELR), _f3(PF, PN, P_RELP)
    glo, ghi, state = _f3(PF, PN, P_GLO), _f3(PF, PN, P_GHI), _i1(PN, Q_STATE)
    L, LB = _fl(PF, PN, P_L, FL.L_COLS), _fl(PF, PN, P_LB, 6)
    na = anc_joint.shape[0]
    if state[3] == 0:
        FL.fill_still(G, lo, hi, _i1(PN, Q_STILL), grp_start[na], L, LB, glo, ghi, na)
        state[3] = 1
    k, n = FL.first_colliding(
        Q, jtype, jaxis, G, lo, hi, grid, cells, items, stamp, token, B.reshape((m, m)),
        anc_joint, anc_col, anc_par, grp_start, grp_items, tree_start, tree_items, gpairs, gp_start, gp_items,
        preR, prep, relR, relp, _i1(PN, Q_SLOT), L, LB, _fl(PF, PN, P_LT, 6), _fl(PF, PN, P_LA, 12), lanes[1],
    )  # fmt: skip
    checked[0] += n
    return k


@njit(cache=True)
def _polyline_states(P, resolution):
    """Every state polyline_free checks after P[0], as rows, and the edge each belongs to:
    each edge's states but its start, in bisection order."""
    counts = np.empty(P.shape[0], dtype=np.int64)
    total = 0
    for k in range(1, P.shape[0]):
        span = 0.0
        for i in range(P.shape[1]):
            span += (P[k, i] - P[k - 1, i]) ** 2
        counts[k] = max(1, math.ceil(math.sqrt(span) / resolution))
        total += counts[k]
    Q = np.empty((total, P.shape[1]))
    edge = np.empty(total, dtype=np.int64)
    r = 0
    for k in range(1, P.shape[0]):
        steps = K.bisection_order(counts[k])
        rows = FL.edge_states(P[k - 1], P[k], steps[steps != 0], counts[k])
        Q[r : r + rows.shape[0]] = rows
        edge[r : r + rows.shape[0]] = k
        r += rows.shape[0]
    return Q, edge


@njit(cache=True)
def _ready(qa, q_full, F, N, B, PF, PN):
    """The plan's set-up current (done again only when the joints the edge does not move
    changed or another plan used the world's scratch since) and free."""
    fixed, fixq, state, last = _i1(PN, Q_FIXED), _f1(PF, PN, P_FIXQ), _i1(PN, Q_STATE), _i1(N, I_LAST)
    current = last[0] == state[0] and state[1] == 1
    if current:
        for x in range(fixed.shape[0]):
            if q_full[fixed[x]] != fixq[x]:
                current = False
                break
    if not current:
        for x in range(fixed.shape[0]):
            fixq[x] = q_full[fixed[x]]
        last[0] = state[0]
        state[1] = 1
        state[2] = 1 if _set_up(qa, q_full, F, N, B, PF, PN) else 0
        state[3] = 0
    return state[2] == 1


def edge_free(qa, qb, q_full, resolution, F, N, B, PF, PN, skip_start=False):
    """Every state of the edge qa -> qb free: n + 1 states, n = ceil(|qb - qa| / resolution), the
    Euclidean length as OMPL's motion validator and planners.smoothing.segment_states measure it,
    so that both back-ends check the very same states (at least 1; a single state when
    resolution <= 0), in bisection order, stopping at the first collision. qa, qb: values of the
    plan's columns of pinocchio's q (the rest from q_full). ``skip_start``: qa is known free (the
    end of the edge before it, in a polyline) and is not checked again."""
    jtype, jaxis = _i1(N, I_JTYPE), _f3(F, N, F_JAXIS)
    G, grid, cells, items, stamp, token = _world(F, N)
    lo, hi, tmp, checked = _f3(F, N, F_LO), _f3(F, N, F_HI), _f33(F, N, F_TMP), _i1(N, I_CHECKED)
    m = G.shape[0]
    active = B.reshape((m, m))
    cols, anc_joint, anc_col, anc_par = _i1(PN, Q_COLS), _i1(PN, Q_ANC_JOINT), _i1(PN, Q_ANC_COL), _i1(PN, Q_ANC_PAR)
    grp_start, grp_items, tree_start, tree_items = _i1(PN, Q_GRP_START), _i1(PN, Q_GRP_ITEMS), _i1(PN, Q_TREE_START), _i1(PN, Q_TREE_ITEMS)
    gpairs, gp_start, gp_items = _i2(PN, Q_GP), _i1(PN, Q_GP_START), _i2(PN, Q_GP_ITEMS)
    preR, prep, aR, ap = _f33(PF, PN, P_PRER), _f3(PF, PN, P_PREP), _f33(PF, PN, P_AR), _f3(PF, PN, P_AP)
    relR, relp = _f33(PF, PN, P_RELR), _f3(PF, PN, P_RELP)
    glo, ghi, tlo, thi = _f3(PF, PN, P_GLO), _f3(PF, PN, P_GHI), _f3(PF, PN, P_TLO), _f3(PF, PN, P_THI)
    na, nt = anc_joint.shape[0], tree_start.shape[0] - 1
    rot = tmp[2]
    base = tmp[3]
    vec = tmp[5, 0]

    span = 0.0
    for i in range(cols.shape[0]):
        span += (qb[i] - qa[i]) ** 2
    n_steps = 0 if resolution <= 0.0 else max(1, math.ceil(math.sqrt(span) / resolution))

    if not _ready(qa, q_full, F, N, B, PF, PN):
        checked[0] += 1
        return False
    # the first state (the edge's end: bisection order) alone, the rest in SIMD lanes where they
    # are on (robots/fast_lanes.py): an edge whose end collides costs one state, not a batch
    lanes = _i1(N, I_LANES)
    go_lanes = n_steps + 1 >= FL.MIN_STATES and lanes[0] != 0
    steps = K.bisection_order(n_steps)
    for st in range(steps.shape[0]):
        if skip_start and steps[st] == 0 and n_steps > 0:
            continue
        if go_lanes and st > 0:
            rest = steps[st:]
            if skip_start:
                rest = rest[rest != 0]
            k = _lanes(FL.edge_states(qa, qb, rest, n_steps), F, N, B, PF, PN)
            if k != -2:
                return k == -1
            go_lanes = False  # more candidates than a batch holds (a dense clutter): on state by state
        u = steps[st] / n_steps if n_steps > 0 else 0.0
        checked[0] += 1
        for k in range(na):  # the anchors, parents first
            j = anc_joint[k]
            A = anc_par[k]
            i = anc_col[k]
            v = qa[i] + u * (qb[i] - qa[i])
            if A < 0:
                for r in range(3):
                    for c in range(3):
                        base[r, c] = preR[k, r, c]
                    vec[r] = prep[k, r]
            else:
                for r in range(3):
                    for c in range(3):
                        base[r, c] = aR[A, r, 0] * preR[k, 0, c] + aR[A, r, 1] * preR[k, 1, c] + aR[A, r, 2] * preR[k, 2, c]
                    vec[r] = ap[A, r] + aR[A, r, 0] * prep[k, 0] + aR[A, r, 1] * prep[k, 1] + aR[A, r, 2] * prep[k, 2]
            if jtype[j] == K.REVOLUTE:
                _rot(jaxis[j], v, rot)
                for r in range(3):
                    for c in range(3):
                        aR[k, r, c] = base[r, 0] * rot[0, c] + base[r, 1] * rot[1, c] + base[r, 2] * rot[2, c]
                    ap[k, r] = vec[r]
            else:
                for r in range(3):
                    for c in range(3):
                        aR[k, r, c] = base[r, c]
                    ap[k, r] = vec[r] + v * (base[r, 0] * jaxis[j, 0] + base[r, 1] * jaxis[j, 1] + base[r, 2] * jaxis[j, 2])
            _empty(glo, ghi, k)
            for x in range(grp_start[k], grp_start[k + 1]):  # the body's geometries and its box
                g = grp_items[x]
                for r in range(3):
                    for c in range(3):
                        G[g, 3 * r + c] = aR[k, r, 0] * relR[g, 0, c] + aR[k, r, 1] * relR[g, 1, c] + aR[k, r, 2] * relR[g, 2, c]
                    G[g, K.G_P + r] = ap[k, r] + aR[k, r, 0] * relp[g, 0] + aR[k, r, 1] * relp[g, 1] + aR[k, r, 2] * relp[g, 2]
                K.aabb(G, g, lo, hi)
                _grow(glo, ghi, k, lo, hi, g)
        for t in range(nt):
            _empty(tlo, thi, t)
            for x in range(tree_start[t], tree_start[t + 1]):
                _grow(tlo, thi, t, glo, ghi, tree_items[x])
        for x in range(gpairs.shape[0]):  # bodies against bodies: their boxes, then their pairs
            if K.boxes_overlap(glo, ghi, gpairs[x, 0], glo, ghi, gpairs[x, 1]):
                for y in range(gp_start[x], gp_start[x + 1]):
                    e, h = gp_items[y, 0], gp_items[y, 1]
                    if K._overlap(e, h, lo, hi):  # noqa: SIM102
                        if K._exact(G, e, h):
                            return False
        for t in range(nt):  # the large static bodies: tree, body, geometry
            for x in range(cells[0]):
                s = items[x]
                if not K.boxes_overlap(tlo, thi, t, lo, hi, s):
                    continue
                for y in range(tree_start[t], tree_start[t + 1]):
                    k = tree_items[y]
                    if not K.boxes_overlap(glo, ghi, k, lo, hi, s):
                        continue
                    for z in range(grp_start[k], grp_start[k + 1]):
                        g = grp_items[z]
                        if (active[g, s] != 0) & K._overlap(g, s, lo, hi):  # noqa: SIM102
                            if K._exact(G, g, s):
                                return False
        if items.shape[0] > cells[0]:  # the small ones in the grid: per body, the cells its box covers
            for k in range(na):
                if grp_start[k] == grp_start[k + 1]:
                    continue
                token[0] += 1
                i0, i1, j0, j1, ny = K.grid_cells(glo, ghi, k, grid)
                for ci in range(i0, i1 + 1):
                    for cj in range(j0, j1 + 1):
                        c = ci * ny + cj + 1
                        for x in range(cells[c], cells[c + 1]):
                            s = items[x]
                            if stamp[s] == token[0] or not K.boxes_overlap(glo, ghi, k, lo, hi, s):
                                continue
                            stamp[s] = token[0]
                            for z in range(grp_start[k], grp_start[k + 1]):
                                g = grp_items[z]
                                if (active[g, s] != 0) & K._overlap(g, s, lo, hi):  # noqa: SIM102
                                    if K._exact(G, g, s):
                                        return False
    return True


edge_free = njit(cache=True)(edge_free)  # pragma: no mutate


def polyline_free(P, q_full, resolution, F, N, B, PF, PN):
    """The first k with the edge P[k - 1] -> P[k] colliding at the resolution (0: P[0] itself
    collides), or -1 when the whole polyline is free. Each vertex is checked once: an edge's
    start is the end of the edge before it, found free there (a trajectory's samples, closer
    than the resolution, were each checked twice: half the states). Where the lanes are on,
    the states after P[0] go through them, LANES at a time across the edges."""
    if not edge_free(P[0], P[0], q_full, 0.0, F, N, B, PF, PN):
        return 0
    if _i1(N, I_LANES)[0] != 0 and resolution > 0.0 and P.shape[0] > FL.MIN_STATES:  # the rest in SIMD lanes
        Q, edge = _polyline_states(P, resolution)
        k = _lanes(Q, F, N, B, PF, PN)
        if k != -2:
            return -1 if k == -1 else edge[k]
    for k in range(1, P.shape[0]):
        if not edge_free(P[k - 1], P[k], q_full, resolution, F, N, B, PF, PN, True):
            return k
    return -1


polyline_free = njit(cache=True)(polyline_free)  # pragma: no mutate
