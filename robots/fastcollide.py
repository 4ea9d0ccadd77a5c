"""The fast collision back-end (issue 14): the same checks as a ``CollisionChecker``, compiled.

A :class:`FastChecker` mirrors one coal checker -- the same bodies with the same padding and
placements, the same active pairs and contact margins -- and answers ``is_free(q)`` and, for
a whole edge, ``edge_free(qa, qb)``, and a sampled trajectory, ``polyline_free``, with the
kernels in ``robots/fast_edge.py`` (whole edges, the robot as rigid bodies between the joints
an edge moves) and ``robots/fast_kernel.py`` (forward kinematics, the primitives). Its world
travels as packed arrays (``refresh``) and each set of moving joints gets a plan (``_plan``),
kept by what it depends on across worlds. Cylinders (obstacles, objects) are tested
as the two square prisms, turned by 45 deg about the axis, whose intersection holds the
cylinder: a pair collides only when both do, so the answer stays conservative (at most
r (1 / cos 22.5 deg - 1) = 8 % of the radius beyond the cylinder, at its rim).

coal stays the reference: ``tests/test_fastcollide.py`` compares both on random
configurations of every scene; the fast one never says free where coal says collision.
"""

from __future__ import annotations

import itertools

import coal
import numpy as np

from robots import fast_edge as FE
from robots import fast_kernel as K
from robots import fast_lanes as FL
from robots.collision import TOUCH_TOLERANCE_M, CollisionChecker

_REVOLUTE = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}
_PRISMATIC = {"JointModelPX": (1.0, 0.0, 0.0), "JointModelPY": (0.0, 1.0, 0.0), "JointModelPZ": (0.0, 0.0, 1.0)}
CYLINDER = K.CYL  # a cylinder: two square prisms, 45 deg apart
GRID_CELL_M = 0.25  # the static bodies' grid (a cell holds some 8 cubes of a dense table)
DIRECT_MAX = 48  # up to this many static bodies, each moving one is tested against all of them


class _Chain:
    """The robot's kinematic tree as arrays (one per pinocchio model, shared by its checkers)."""

    def __init__(self, model) -> None:
        n = model.njoints
        self.parents = np.array([max(model.parents[j], 0) for j in range(n)], dtype=np.int64)
        self.R = np.zeros((n, 3, 3))
        self.p = np.zeros((n, 3))
        self.type = np.zeros(n, dtype=np.int64)
        self.axis = np.zeros((n, 3))
        self.q = np.zeros(n, dtype=np.int64)
        for j in range(1, n):
            M = model.jointPlacements[j]
            self.R[j], self.p[j] = M.rotation, M.translation
            jm = model.joints[j].extract()
            name = type(jm).__name__
            self.q[j] = model.idx_qs[j]
            if name in _REVOLUTE:
                self.axis[j] = _REVOLUTE[name]
            elif name == "JointModelRevoluteUnaligned":
                self.axis[j] = np.asarray(jm.axis, float)
            elif name in _PRISMATIC:
                self.type[j], self.axis[j] = K.PRISMATIC, _PRISMATIC[name]
            elif name == "JointModelPrismaticUnaligned":
                self.type[j], self.axis[j] = K.PRISMATIC, np.asarray(jm.axis, float)
            else:
                raise ValueError(f"joint {model.names[j]} is {name}: the fast collision core takes revolute and prismatic joints")


_CHAINS: dict[int, tuple] = {}
_PLAN_IDS = itertools.count(1)  # a plan's set-up is current while the world's last plan is it


def _chain(model) -> _Chain:
    got = _CHAINS.get(id(model))
    if got is None or got[0] is not model:
        got = _CHAINS[id(model)] = (model, _Chain(model))
    return got[1]


class FastChecker:
    """The fast twin of a coal :class:`CollisionChecker` (call :meth:`refresh` after it retargets)."""

    def __init__(self, checker: CollisionChecker, lanes: bool | None = None) -> None:
        self.ref = checker
        self._lanes = FL.ENABLED if lanes is None else (lanes and FL.AVAILABLE)  # without the built library: state by state
        self._candidates = FL.CANDIDATES
        self.chain = _chain(checker.model)
        mj = checker._moving_joints  # is_free's columns: the joints the checker's groups move (None: all)
        names = checker.spec.joint_names
        self._moving_idx = np.array([i for i, j in enumerate(names) if mj is None or checker.model.getJointId(j) in mj], dtype=np.int64)
        self._target = None
        self.N = np.zeros(1, dtype=np.int64)
        self._checked = 0
        self._templates: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}  # plans by what they depend on
        self._shapes()
        self.refresh()

    def _shapes(self) -> None:
        """Each geometry's primitive (kind, sizes, bounding radius): fixed for the checker's life."""
        gos = self.ref.geometry_model.geometryObjects
        m = len(gos)
        self.kind = np.zeros(m, dtype=np.int64)
        self.size = np.zeros((m, 3))
        self.radius = np.zeros(m)
        for g, go in enumerate(gos):
            geom = go.geometry
            if isinstance(geom, coal.Sphere):
                self.kind[g], self.size[g, 0] = K.SPHERE, geom.radius
                self.radius[g] = geom.radius
            elif isinstance(geom, coal.Capsule):
                self.kind[g], self.size[g, :2] = K.CAPSULE, (geom.radius, geom.halfLength)
                self.radius[g] = geom.radius + geom.halfLength
            elif isinstance(geom, coal.Box):
                self.kind[g], self.size[g] = K.BOX, geom.halfSide
                self.radius[g] = float(np.linalg.norm(geom.halfSide))
            elif isinstance(geom, coal.Cylinder):
                self.kind[g], self.size[g] = CYLINDER, (geom.radius, geom.radius, geom.halfLength)
                self.radius[g] = float(np.hypot(geom.radius, geom.halfLength))
            else:
                raise ValueError(f"{go.name}: {type(geom).__name__} is not a primitive the fast core knows")
        is_object = np.array([b.kind == "object" for b in self.ref.bodies])
        # contacts with a movable object are tolerated up to TOUCH_TOLERANCE_M (coal's margins)
        self.margin_of = np.where(is_object, -TOUCH_TOLERANCE_M, 0.0)
        self.gjoint = np.array([go.parentJoint for go in gos], dtype=np.int64)
        self.gR = np.array([go.placement.rotation for go in gos]).reshape(m, 3, 3)
        self.gp = np.array([go.placement.translation for go in gos]).reshape(m, 3)
        self._objects = [int(j) for j, _ in self.ref._objects]  # what a world moves

    def refresh(self) -> None:
        """Copy the reference checker's world: placements, attachments, active pairs (the
        placements only when objects moved or changed hands)."""
        chk = self.ref
        if self._target is not None and self._target == chk.target:
            return
        gos = chk.geometry_model.geometryObjects
        m = len(gos)
        if self._target is None or self._target[:2] != chk.target[:2]:
            for g in self._objects:
                go = gos[g]
                self.gjoint[g] = go.parentJoint
                self.gR[g], self.gp[g] = go.placement.rotation, go.placement.translation
            self.moving = self.gjoint != 0
            # one row per geometry (robots/fast_kernel.py): world rotation, centre, sizes, bounding
            # radius, margin, kind; the static bodies' poses are their placements
            G = np.zeros((m, K.GEOM_COLS))
            G[:, :9] = self.gR.reshape(m, 9)
            G[:, K.G_P : K.G_P + 3] = self.gp
            G[:, K.G_SIZE : K.G_SIZE + 3] = self.size
            G[:, K.G_RADIUS], G[:, K.G_MARGIN], G[:, K.G_KIND] = self.radius, self.margin_of, self.kind
            self.lo, self.hi = np.zeros((m, 3)), np.zeros((m, 3))
            for g in range(m):  # every box once (the static ones never again)
                K.aabb(G, g, self.lo, self.hi)
            self._grid(m)
            self.G = G
        self.pairs = np.ascontiguousarray(chk.pairs.astype(np.int64))
        self.active_pair = np.zeros((m, m), dtype=np.bool_)
        if len(self.pairs):
            self.active_pair[self.pairs[:, 0], self.pairs[:, 1]] = True
            self.active_pair[self.pairs[:, 1], self.pairs[:, 0]] = True
        mm = self.moving[self.pairs[:, 0]] & self.moving[self.pairs[:, 1]] if len(self.pairs) else np.zeros(0, dtype=bool)
        self.mm_pairs = np.ascontiguousarray(self.pairs[mm]) if len(self.pairs) else np.zeros((0, 2), dtype=np.int64)
        c = self.chain
        nj = len(c.parents)
        count = self.n_checks
        self.F, self.N = _pack(
            [c.R, c.p, c.axis, self.gR, self.gp, self.G, self.grid, np.zeros((nj, 3, 3)), np.zeros((nj, 3)), self.lo, self.hi, np.zeros((8, 3, 3))],
            [c.parents, c.type, c.q, self.gjoint, self.moving.astype(np.int64), self.mm_pairs, self.cells, self.items,
             np.zeros(m, dtype=np.int64), np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64),
             np.array([int(self._lanes), self._candidates], dtype=np.int64)],
            FE.WORLD,
        )  # fmt: skip
        self.B = np.ascontiguousarray(self.active_pair.astype(np.uint8).ravel())
        self._checked = int(self.N[2 * FE.I_CHECKED])
        self.n_checks = count
        self._plans: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}
        self._target = chk.target

    def _grid(self, m: int) -> None:
        """The static bodies for the moving ones to look up: up to DIRECT_MAX of them all in a
        list checked each time; beyond, the large ones (over two cells across: tables, boards,
        the wall) in that list and the others in a uniform grid over x, y (cells of GRID_CELL_M;
        a body in every cell its box covers). ``cells`` holds the list's length first, then each
        cell's start in ``items``."""
        static = np.flatnonzero(~self.moving)
        extent = (self.hi - self.lo)[:, :2].max(axis=1) if m else np.zeros(0)
        if len(static) <= DIRECT_MAX:  # few: a branch-free test of each is cheaper than any lookup
            large, small = [int(s) for s in static], []
        else:
            large = [int(s) for s in static if extent[s] > 2 * GRID_CELL_M]
            small = [int(s) for s in static if extent[s] <= 2 * GRID_CELL_M]
        if small:
            x0, y0 = float(self.lo[small, 0].min()), float(self.lo[small, 1].min())
            x1, y1 = float(self.hi[small, 0].max()), float(self.hi[small, 1].max())
        else:
            x0 = y0 = 0.0
            x1 = y1 = GRID_CELL_M
        nx = max(1, int(np.ceil((x1 - x0) / GRID_CELL_M)))
        ny = max(1, int(np.ceil((y1 - y0) / GRID_CELL_M)))
        buckets: list[list[int]] = [[] for _ in range(nx * ny)]
        for s in small:
            i0, i1 = int((self.lo[s, 0] - x0) / GRID_CELL_M), min(int((self.hi[s, 0] - x0) / GRID_CELL_M), nx - 1)
            j0, j1 = int((self.lo[s, 1] - y0) / GRID_CELL_M), min(int((self.hi[s, 1] - y0) / GRID_CELL_M), ny - 1)
            for i in range(i0, i1 + 1):
                for j in range(j0, j1 + 1):
                    buckets[i * ny + j].append(s)
        self.grid = np.array([x0, y0, GRID_CELL_M, float(nx), float(ny)])
        counts = np.array([len(b) for b in buckets], dtype=np.int64)
        self.cells = np.zeros(nx * ny + 2, dtype=np.int64)
        self.cells[0] = len(large)
        self.cells[1] = len(large)
        self.cells[2:] = len(large) + np.cumsum(counts)
        self.items = np.array(large + [s for b in buckets for s in b], dtype=np.int64)

    def _plan(self, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The edge plan for the pinocchio q columns ``cols`` (robots/fast_edge.py): the moving
        joints (anchors, parents first), the rigid bodies hanging on each, the trees (bodies on
        one top-level moving joint), the pairs checked once (inside a body; among the still
        bodies) and the pairs of bodies with the pairs of geometries between them."""
        c = self.chain
        nj, m = len(c.parents), len(self.kind)
        col_of = {int(v): i for i, v in enumerate(cols)}
        anchor = np.zeros(nj, dtype=np.int64)  # the nearest moving joint at or above; 0: none
        for j in range(1, nj):
            anchor[j] = j if int(c.q[j]) in col_of else anchor[c.parents[j]]
        anchors = [j for j in range(1, nj) if anchor[j] == j]
        k_of = {j: k for k, j in enumerate(anchors)}
        na = len(anchors)
        anc_par = [k_of[anchor[c.parents[j]]] if anchor[c.parents[j]] else -1 for j in anchors]
        root: list[int] = []
        for k in range(na):
            root.append(k if anc_par[k] < 0 else root[anc_par[k]])
        roots = sorted(set(root))
        tree_items = [k for r in roots for k in range(na) if root[k] == r]
        tree_start = np.cumsum([0] + [root.count(r) for r in roots])
        grp = np.full(m, -1, dtype=np.int64)  # a static body: -1; a still one: na
        for g in np.flatnonzero(self.moving):
            a = anchor[self.gjoint[g]]
            grp[g] = k_of[a] if a else na
        members = [np.flatnonzero(grp == k) for k in range(na)]
        once, between = [], {}
        for e, h in self.mm_pairs:
            ga, gb = grp[e], grp[h]
            if ga == gb:
                once.append((e, h))
            else:
                between.setdefault((min(ga, gb), max(ga, gb)), []).append((e, h))
        keys = sorted(between)
        pairs2 = lambda rows: np.array(rows, dtype=np.int64).reshape(-1, 2)  # noqa: E731
        z33, z3 = np.zeros((na, 3, 3)), np.zeros((na, 3))
        fixed = np.array([v for v in range(self.ref.model.nq) if v not in col_of], dtype=np.int64)
        still = np.flatnonzero(grp == na)
        slot = np.full(m, -1, dtype=np.int64)  # each geometry's lane row (robots/fast_lanes.py)
        grouped = np.concatenate([*members, still]).astype(np.int64)
        slot[grouped] = np.arange(len(grouped))
        lanes = lambda n, cols: np.zeros((n, cols, FL.LANES))  # noqa: E731
        return _pack(
            [z33, z3, z33, z3, np.zeros((m, 3, 3)), np.zeros((m, 3)), np.zeros((na + 1, 3)), np.zeros((na + 1, 3)),
             np.zeros((len(roots), 3)), np.zeros((len(roots), 3)), np.zeros(len(fixed)),
             lanes(len(grouped), FL.L_COLS), lanes(na + 1, 6), lanes(len(roots), 6), lanes(na, 12)],
            [np.asarray(cols, dtype=np.int64), np.array(anchors, dtype=np.int64), np.array([col_of[int(c.q[j])] for j in anchors], dtype=np.int64),
             np.array(anc_par, dtype=np.int64), np.cumsum([0] + [len(x) for x in members]).astype(np.int64),
             np.concatenate([*members, np.zeros(0, dtype=np.int64)]).astype(np.int64), tree_start.astype(np.int64),
             np.array(tree_items, dtype=np.int64), pairs2(once), pairs2(keys), np.cumsum([0] + [len(between[k]) for k in keys]).astype(np.int64),
             pairs2([p for k in keys for p in between[k]]), still.astype(np.int64), fixed,
             np.zeros(4, dtype=np.int64), slot],
            FE.PLAN,
        )  # fmt: skip

    def _plan_for(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = idx.tobytes()
        plan = self._plans.get(key)
        if plan is None:
            cols = np.asarray(self.ref._to_pin[idx] if not self.ref._identity else idx, dtype=np.int64)
            # a plan depends on the columns, on what hangs where and on the moving pairs: the
            # same for every world with the same attachments and allowed contacts
            tkey = (cols.tobytes(), self.gjoint.tobytes(), self.mm_pairs.tobytes())
            template = self._templates.get(tkey)
            if template is None:
                if len(self._templates) >= 64:
                    self._templates.clear()
                template = self._templates[tkey] = self._plan(cols)
            PF, PN = template[0].copy(), template[1].copy()
            o = PN[2 * FE.Q_STATE]
            PN[o : o + 4] = (next(_PLAN_IDS), 0, 0, 0)  # its own id, not set up
            plan = self._plans[key] = (PF, PN)
        return plan

    @property
    def lanes(self) -> bool:
        """Edges of robots/fast_lanes.MIN_STATES states or more go through the SIMD lanes (the
        default where the lanes library is built); False: every state through the scalar
        kernel -- the same verdicts."""
        return self._lanes

    @lanes.setter
    def lanes(self, value: bool) -> None:
        self._lanes = bool(value) and FL.AVAILABLE
        self.N[self.N[2 * FE.I_LANES]] = int(self._lanes)

    @property
    def lane_candidates(self) -> int:
        """The (pair, lanes) candidates a batch of lanes may hold; past them the edge goes state by state."""
        return self._candidates

    @lane_candidates.setter
    def lane_candidates(self, value: int) -> None:
        self._candidates = int(value)
        self.N[self.N[2 * FE.I_LANES] + 1] = self._candidates

    @property
    def n_checks(self) -> int:
        """States checked since the last reset (``n_checks = 0``)."""
        return int(self.N[self._checked])

    @n_checks.setter
    def n_checks(self, value: int) -> None:
        self.N[self._checked] = value

    def contacts(self, q: np.ndarray):
        """The colliding pairs, as coal reports them (for messages)."""
        return self.ref.contacts(q)

    def is_free(self, q: np.ndarray) -> bool:
        """True when the whole-robot joint vector q [rad] is collision-free (the reference's order)."""
        x = q[self._moving_idx]
        return self.edge_free(q, self._moving_idx, x, x, 0.0)

    def edge_free(self, q_full: np.ndarray, idx: np.ndarray, qa: np.ndarray, qb: np.ndarray, resolution: float) -> bool:
        """Every state between qa and qb (values of the joints ``idx`` of q_full) at ``resolution``
        [rad, the largest joint step; 0: qa alone] free, in bisection order; stops at the first collision."""
        PF, PN = self._plan_for(idx)
        full = self.ref._pin_q(q_full)
        return bool(
            # skip_start given: numba dispatches a call that leaves out a default argument through
            # Python (2.3 us a call more, measured: most of a one-state check's 6 us)
            FE.edge_free(np.asarray(qa, dtype=float), np.asarray(qb, dtype=float), full, float(resolution), self.F, self.N, self.B, PF, PN, False)
        )

    def polyline_free(self, q_full: np.ndarray, idx: np.ndarray, P: np.ndarray, resolution: float) -> int:
        """The first k whose edge P[k - 1] -> P[k] (rows: values of the joints ``idx``) collides
        at ``resolution`` (0: P[0] itself), -1 when all are free: a sampled trajectory in one call."""
        PF, PN = self._plan_for(idx)
        return int(
            FE.polyline_free(
                np.ascontiguousarray(P, dtype=float), self.ref._pin_q(q_full), float(resolution), self.F, self.N, self.B, PF, PN
            )
        )


def _pack(floats: list[np.ndarray], ints: list[np.ndarray], layout: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Flat float and integer arrays holding ``floats`` then ``ints`` (slot s's offset at
    N[2 s], its first dimension at N[2 s + 1]); every array is copied in. ``layout``: WORLD or PLAN."""
    if (len(floats), len(floats) + len(ints)) != layout:
        raise ValueError(f"a pack of {layout[0]} float and {layout[1] - layout[0]} integer slots given {len(floats)} and {len(ints)}")
    n_slots = layout[1]
    head = 2 * n_slots
    F = np.zeros(max(1, sum(a.size for a in floats)))
    N = np.zeros(head + sum(a.size for a in ints), dtype=np.int64)
    o = 0
    for s, a in enumerate(floats):
        N[2 * s], N[2 * s + 1] = o, a.shape[0]
        F[o : o + a.size] = a.ravel()
        o += a.size
    o = head
    for s, a in enumerate(ints, start=len(floats)):
        N[2 * s], N[2 * s + 1] = o, a.shape[0]
        N[o : o + a.size] = a.ravel()
        o += a.size
    return F, N
