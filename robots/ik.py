"""Inverse kinematics for one arm with the torso held fixed.

Two solvers share one interface (:func:`solve`):

* :class:`SRSSolver` -- analytical, for shoulder-elbow-spherical-wrist arms such as
  the LWR III. The elbow angle follows from the shoulder-wrist distance; the one
  redundant degree of freedom, the arm angle psi (the elbow's rotation about the
  shoulder-wrist line), is swept over a grid, as the thesis iterated IKFast's free
  joint (4.2). At every psi the shoulder and the wrist each give two Euler
  branches, so one psi yields up to 8 exact solutions.
* :class:`DLSSolver` -- damped least squares from several seeds; serves any arm.

All solutions lie inside the joint limits and are returned sorted by distance from
the seed configuration; ``collision_free`` filters them through a callback.
"""

from __future__ import annotations

import functools
import itertools
import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robots.kinematics import Kinematics
from robots.spec import RobotSpec
from robots.srs_aot import load as _load_kernel
from robots.world import Pose

log = logging.getLogger(__name__)

srs_solve, KERNEL = _load_kernel()  # compiled ahead of time where built, else numba's JIT

# psi grids tried in turn until one gives a solution [number of samples over 2 pi]
PSI_GRIDS = (36, 360, 2880)


@dataclass(frozen=True)
class IKResult:
    """Solutions (n x 7 arm joint vectors [rad]) sorted by distance to the seed."""

    solutions: np.ndarray
    candidates: int  # how many candidates were examined

    @property
    def found(self) -> bool:
        return len(self.solutions) > 0

    @property
    def best(self) -> np.ndarray | None:
        return self.solutions[0] if len(self.solutions) else None


class SRSSolver:
    """Analytical IK of a 7-DOF shoulder-elbow-spherical-wrist arm, in its mount frame.

    The arm's structure (axes, shoulder/elbow/wrist points) is read from the model at
    q = 0, so any SRS arm in any URDF works; :meth:`applies` says whether one does.
    """

    def __init__(self, spec: RobotSpec, side: str) -> None:
        arm = spec.arm(side)
        self.spec, self.side = spec, side
        self.idx = spec.indices(arm.group)
        self.lower, self.upper = spec.lower[self.idx], spec.upper[self.idx]
        kin = Kinematics.shared(spec)
        model, data = kin.model, kin.data
        q0 = kin.pin_q(spec.neutral())
        q0[kin._to_pin[self.idx]] = 0.0
        self._q0_full = q0
        pin.forwardKinematics(model, data, q0)
        pin.updateFramePlacements(model, data)
        pin.computeJointJacobians(model, data, q0)
        mount = data.oMf[kin.frame_id(arm.mount)]
        Minv = mount.inverse()
        jids = [model.getJointId(j) for j in spec.group(arm.group)]
        self.axes = []
        self.points = []
        for jid in jids:
            J = pin.getJointJacobian(model, data, jid, pin.WORLD)
            col = model.idx_vs[jid]
            w = J[3:, col]
            self.axes.append(Minv.rotation @ (w / np.linalg.norm(w)))
            self.points.append((Minv * data.oMi[jid]).translation.copy())
        self.axes = np.array(self.axes)
        link7 = Minv * data.oMi[jids[6]]
        tcp = Minv * data.oMf[kin.frame_id(arm.tcp)]
        self.R7_0 = link7.rotation.copy()
        self.X_7_tcp = link7.inverse() * tcp  # constant link7 -> TCP transform
        self.S, self.E, self.W = self.points[0], self.points[3], self.points[5]
        self.w_local = link7.inverse() * self.W  # wrist centre in the link7 frame
        self.u0, self.f0 = self.E - self.S, self.W - self.E

    def applies(self, tol: float = 1e-9) -> bool:
        """True when the arm really is SRS: axes meet at shoulder, elbow, wrist."""

        def dist_to_axis(p, k):
            d = p - self.points[k]
            return np.linalg.norm(d - (d @ self.axes[k]) * self.axes[k])

        a = self.axes
        return (
            all(dist_to_axis(self.S, k) < tol for k in (0, 1, 2))
            and dist_to_axis(self.E, 3) < tol
            and all(dist_to_axis(self.W, k) < tol for k in (4, 5, 6))
            and abs(a[0] @ a[1]) < tol
            and abs(a[1] @ a[2]) < tol
            and abs(a[4] @ a[5]) < tol
            and abs(a[5] @ a[6]) < tol
            and abs(a[3] @ self.u0) < tol
            and abs(a[3] @ self.f0) < tol
        )

    def solve_local(self, target: pin.SE3, n_psi: int) -> tuple[np.ndarray, int]:
        """All exact in-limit solutions for a TCP pose in the mount frame -> (k, 7)."""
        sols, _ = self.solve_many(target.rotation[None], target.translation[None], n_psi)
        return sols, 8 * n_psi

    def solve_many(self, R: np.ndarray, p: np.ndarray, n_psi: int) -> tuple[np.ndarray, np.ndarray]:
        """``solve_local`` for many TCP poses (rotations (n, 3, 3), positions (n, 3), mount
        frame) in one call: (solutions, the pose of each), pose after pose as one by one."""
        out = np.empty((8 * n_psi * len(R), 7))
        owner = np.empty(len(out), dtype=np.int64)
        n = srs_solve(
            self.axes, self.S, self.u0, self.f0, self.w_local, self.X_7_tcp.rotation, self.X_7_tcp.translation, self.R7_0,
            self.lower, self.upper, np.ascontiguousarray(R, dtype=float), np.ascontiguousarray(p, dtype=float), n_psi, out, owner,
        )  # fmt: skip
        return out[:n], owner[:n]


_AXES = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}


class DLSSolver:
    """Damped-least-squares IK on the arm joints from several seeds (any serial arm).

    The chain (each arm joint's placement in its parent joint's frame, its axis, the TCP's
    placement) is read from the model once; the iterations run compiled
    (``robots/dls_kernel.py``). Seeds: the current arm values, then ``restarts`` random
    configurations within the limits (seeded: the same call gives the same solutions).
    """

    def __init__(self, spec: RobotSpec, side: str, *, damping: float = 0.002, max_iter: int = 40, restarts: int = 64) -> None:
        self.spec, self.side = spec, side
        self.arm = spec.arm(side)
        self.idx = spec.indices(self.arm.group)
        self.kin = Kinematics.shared(spec)
        self.damping, self.max_iter, self.restarts = damping, max_iter, restarts
        model = spec.model
        jids = [model.getJointId(j) for j in spec.group(self.arm.group)]
        for a, b in itertools.pairwise(jids):
            if model.parents[b] != a:
                raise ValueError(f"{self.arm.group} is not a serial chain (joint {model.names[b]} does not follow {model.names[a]})")
        self._parent = model.parents[jids[0]]
        self.joint_R = np.array([model.jointPlacements[j].rotation for j in jids])
        self.joint_p = np.array([model.jointPlacements[j].translation for j in jids])
        axes = []
        for j in jids:
            jm = model.joints[j].extract()
            name = type(jm).__name__
            if name == "JointModelRevoluteUnaligned":
                axes.append(np.asarray(jm.axis, float))
            elif name in _AXES:
                axes.append(np.array(_AXES[name]))
            else:
                raise ValueError(f"joint {model.names[j]} is {name}: the numerical IK takes revolute joints only")
        self.axes = np.array(axes)
        tcp = model.frames[model.getFrameId(self.arm.tcp)]
        if tcp.parentJoint != jids[-1]:
            raise ValueError(f"TCP frame {self.arm.tcp} does not hang on the arm's last joint")
        self.tcp_R, self.tcp_p = np.ascontiguousarray(tcp.placement.rotation), np.ascontiguousarray(tcp.placement.translation)
        self.lower, self.upper = spec.lower[self.idx].copy(), spec.upper[self.idx].copy()

    def frames(self, q_full: np.ndarray) -> tuple[pin.SE3, pin.SE3]:
        """(TCP pose, the arm's base joint pose) in the world at q_full: one forward kinematics."""
        kin = self.kin
        pin.forwardKinematics(kin.model, kin.data, kin.pin_q(q_full))
        tcp = pin.updateFramePlacement(kin.model, kin.data, kin.frame_id(self.arm.tcp)).copy()
        return tcp, kin.data.oMi[self._parent].copy()

    def solve(
        self, q_full: np.ndarray, target_world: pin.SE3, rng: np.random.Generator | None, tol: float = 1e-9, base: pin.SE3 | None = None
    ) -> tuple[np.ndarray, int]:
        """At most one solution (the first seed that converges to ``tol`` m and rad), and the
        seeds tried; ``rng`` None: the current arm values alone (a local solve). ``base``: the
        arm's base joint pose at q_full where the caller has it (``frames``)."""
        from robots.dls_kernel import dls_solve

        if base is None:
            kin = self.kin
            pin.forwardKinematics(kin.model, kin.data, kin.pin_q(q_full))
            base = kin.data.oMi[self._parent]
        seeds = np.clip(q_full[self.idx], self.lower, self.upper)[None]
        if rng is not None:
            seeds = np.vstack([seeds, rng.uniform(self.lower, self.upper, (self.restarts, len(self.idx)))])
        out = np.empty((1, len(self.idx)))
        n, tried = dls_solve(
            np.ascontiguousarray(base.rotation), np.ascontiguousarray(base.translation), self.joint_R, self.joint_p, self.axes,
            self.tcp_R, self.tcp_p, self.lower, self.upper, np.ascontiguousarray(target_world.rotation),
            np.ascontiguousarray(target_world.translation), seeds, self.max_iter, tol, tol, self.damping, out,
        )  # fmt: skip
        return out[:n].copy(), tried

    def move(
        self, q_full: np.ndarray, target: pin.SE3, *, weight: float, tol_p: float, tol_r: float, damping: float, max_iter: int, margin: float = 0.0
    ) -> np.ndarray | None:
        """The arm values damped least squares reaches from ``q_full``'s towards ``target``, the
        orientation rows weighted by ``weight``, within ``tol_p`` [m] and ``tol_r`` [rad] (None
        if not), ``margin`` inside the joint limits (compiled: robots/dls_kernel.dls_move)."""
        from robots.dls_kernel import dls_move

        kin = Kinematics.shared(self.spec)  # this thread's
        pin.forwardKinematics(kin.model, kin.data, kin.pin_q(q_full))
        base = kin.data.oMi[self._parent]
        q = q_full[self.idx].astype(float)
        ok = dls_move(
            np.ascontiguousarray(base.rotation), np.ascontiguousarray(base.translation), self.joint_R, self.joint_p, self.axes,
            self.tcp_R, self.tcp_p, self.lower + margin, self.upper - margin, np.ascontiguousarray(target.rotation),
            np.ascontiguousarray(target.translation), q, max_iter, tol_p, tol_r, weight, damping,
        )  # fmt: skip
        return q if ok else None


class IKSolver:
    """IK for one arm of a robot: analytical where the arm is SRS, else numerical."""

    def __init__(self, spec: RobotSpec, side: str, method: str | None = None) -> None:
        self.spec, self.side = spec, side
        self.arm = spec.arm(side)
        self.idx = spec.indices(self.arm.group)
        self.kin = Kinematics.shared(spec)
        self.srs = SRSSolver(spec, side) if (method or self.arm.ik) == "srs" else None
        if self.srs is not None and not self.srs.applies():
            log.warning("%s arm is not shoulder-elbow-spherical-wrist: using the numerical IK", side)
            self.srs = None
        self.method = "srs" if self.srs is not None else "dls"

    @functools.cached_property
    def dls(self) -> DLSSolver:
        """The numerical solver, built when first needed (SRS arms never need it)."""
        return DLSSolver(self.spec, self.side)

    def solve(
        self,
        q_full: np.ndarray,
        target_world: pin.SE3,
        *,
        collision_free: Callable[[np.ndarray], bool] | None = None,
        max_solutions: int | None = None,
        seed: int = 0,
        coarse: bool = False,
    ) -> IKResult:
        """Solutions for the arm's TCP at ``target_world``; torso and the rest from ``q_full``.

        Args:
            q_full: whole-robot joint vector [rad]; its arm values are the seed.
            target_world: TCP pose in the world frame.
            collision_free: optional test of a whole-robot vector; failing solutions are dropped.
            max_solutions: keep at most this many (nearest first).
            seed: random seed of the numerical solver's restarts.
            coarse: the analytical solver samples the self-motion on its first grid only (36
                angles) instead of refining where it finds none there: a caller that asks
                many poses and needs only the nearest solutions saves the costly refinements.
        """
        q_seed = q_full[self.idx]
        if self.srs is not None:
            mount = self.kin.frame_pose(q_full, self.arm.mount)
            local = mount.actInv(target_world)
            cand = 0
            sols = np.empty((0, 7))
            for n in PSI_GRIDS[:1] if coarse else PSI_GRIDS:
                sols, c = self.srs.solve_local(local, n)
                cand += c
                if len(sols):
                    break
        else:
            sols, cand = self.dls.solve(q_full, target_world, np.random.default_rng(seed))
        if len(sols):
            sols = sols[np.argsort(np.linalg.norm(sols - q_seed, axis=1), kind="stable")]
        if collision_free is not None and len(sols):
            keep = []
            q = q_full.copy()
            for s in sols:
                q[self.idx] = s
                if collision_free(q):
                    keep.append(s)
                    if max_solutions and len(keep) >= max_solutions:
                        break
            sols = np.array(keep) if keep else np.empty((0, len(self.idx)))
        if max_solutions is not None:
            sols = sols[:max_solutions]
        return IKResult(sols, cand)

    def local(self, q_full: np.ndarray, target_world: pin.SE3, base: pin.SE3 | None = None) -> np.ndarray | None:
        """The solution damped least squares reaches from the arm's own values in ``q_full``
        (None if it does not converge within the limits): the posture kept, for a target near
        the arm's pose -- a hand lifted a little -- at a fraction of a full solve's cost.
        ``base``: from :meth:`frames` at q_full, where the caller has it."""
        sols, _ = self.dls.solve(q_full, target_world, None, base=base)
        return sols[0] if len(sols) else None

    def frames(self, q_full: np.ndarray) -> tuple[pin.SE3, pin.SE3]:
        """(TCP pose, the arm's base joint pose) at q_full, for :meth:`local`."""
        return self.dls.frames(q_full)

    def nearest(
        self,
        q_full: np.ndarray,
        targets: Sequence[pin.SE3] | Sequence[Pose],
        *,
        collision_free: Callable[[np.ndarray], bool],
        per_target: int,
        total: int,
    ) -> tuple[list[np.ndarray], list[int]]:
        """The ``total`` collision-free solutions nearest the seed over all ``targets``, at most
        ``per_target`` of each -- what solving each target (coarse) with ``max_solutions =
        per_target`` and keeping the nearest ``total`` of all gives, with far fewer collision
        checks: every target's candidates first, then checked nearest first until enough.

        Returns (solutions nearest first, the targets with no free solution; that list is
        complete when fewer than ``total`` were found, as every candidate was checked then).
        ``targets``: world poses, as pinocchio transforms or :class:`Pose` (the analytical
        solver takes them all in one call)."""
        q_seed = q_full[self.idx]
        if self.srs is not None:
            if all(isinstance(t, Pose) for t in targets):
                R, p = Pose.stack(targets)
            else:
                R, p = np.array([t.rotation for t in targets]).reshape(-1, 3, 3), np.array([t.translation for t in targets]).reshape(-1, 3)
            mount = self.kin.frame_pose(q_full, self.arm.mount)
            Rm = mount.rotation  # the poses in the mount frame: Rm^T R, Rm^T (p - pm)
            sols, target = self.srs.solve_many(np.einsum("ji,njk->nik", Rm, R), (p - mount.translation) @ Rm, PSI_GRIDS[0])
        else:
            se3 = [t.to_se3() if isinstance(t, Pose) else t for t in targets]
            per = [self.dls.solve(q_full, t, np.random.default_rng(0))[0] for t in se3]
            sols = np.concatenate([s for s in per if len(s)]) if any(len(s) for s in per) else np.empty((0, len(self.idx)))
            target = np.concatenate([np.full(len(s), k, dtype=np.int64) for k, s in enumerate(per)] + [np.empty(0, np.int64)])
        kept: list[np.ndarray] = []
        count = [0] * len(targets)
        if len(sols):
            d = np.linalg.norm(sols - q_seed, axis=1)
            q = q_full.copy()
            for i in np.lexsort((target, d)):  # nearest first; ties by target, then the solver's order
                k = target[i]
                if count[k] >= per_target:
                    continue
                q[self.idx] = sols[i]
                if collision_free(q):
                    kept.append(sols[i])
                    count[k] += 1
                    if len(kept) >= total:
                        break
        return kept, [k for k in range(len(targets)) if count[k] == 0]


def warm_up(solve=None) -> None:
    """Load the kernel (JIT: compile or load from numba's cache) before timing anything;
    ``solve``: another build of it (planners/warm.py compiles the JIT one where the AOT serves)."""
    z = np.zeros(3)
    eye = np.eye(3)
    axes = np.array([[0, 0, 1.0], [0, 1.0, 0], [0, 0, 1.0], [1.0, 0, 0], [0, 0, 1.0], [0, 1.0, 0], [1.0, 0, 0]])
    u0, f0 = np.array([0, 0, 0.4]), np.array([0, 0, 0.39])
    target = np.array([[0, 0, 0.7]])
    (solve or srs_solve)(
        axes, z, u0, f0, z, eye, z, eye, -np.ones(7), np.ones(7), eye[None], target, 2, np.empty((16, 7)), np.empty(16, np.int64)
    )
