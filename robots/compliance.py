"""The compliance model of thesis 6.1.2: joints are linear springs between command and link.

A position servo of stiffness K holds its joint where K (q_cmd - q) = g(q), g being the
generalized gravity (pinocchio, with what the hands carry), so the robot stands at

    q = q_cmd - K^-1 g(q)                       (the sag: a fixed point, 2-3 iterations)

and a command q_cmd = q + K^-1 g(q) puts it exactly at q (compensation: no iteration, g is
evaluated where the robot is meant to stand; in motion, K^-1 times the torques of the inverse
dynamics, so that the springs also carry the arms' inertia). Only joints with a position servo between
command and link deflect here -- the fingers are force-limited, not springs, and stay out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robots.spec import RobotSpec

GRAVITY = np.array([0.0, 0.0, -9.81])


@dataclass(frozen=True)
class Payload:
    """A mass a hand carries: ``mass_kg`` with its centre ``tcp_com`` in the TCP frame [m]."""

    side: str
    mass_kg: float
    tcp_com: np.ndarray


class Compliance:
    def __init__(self, spec: RobotSpec) -> None:
        if spec.physics is None:
            raise ValueError(f"robot {spec.name} has no physics: section in its profile (stiffness per joint)")
        self.spec = spec
        self.model = spec.model
        self.data = self.model.createData()
        hands = [i for a in spec.arms.values() for i in spec.indices(a.hand)]
        self.springs = np.ones(spec.nq, dtype=bool)
        self.springs[hands] = False
        self.compliance = np.where(self.springs, 1.0 / spec.physics.stiffness, 0.0)  # [rad/(N m)]
        self.tcp = {s: self.model.getFrameId(a.tcp) for s, a in spec.arms.items()}

    def gravity(self, q: np.ndarray, payloads: tuple[Payload, ...] = (), v: np.ndarray | None = None, a: np.ndarray | None = None) -> np.ndarray:
        """Joint torques that hold the robot (and its payloads) still at ``q`` [N m]; with the
        velocities ``v`` and accelerations ``a``, the torques that move it so (inverse dynamics;
        a payload's own inertia left out: it is small beside an arm's)."""
        if v is None or a is None:
            tau = pin.computeGeneralizedGravity(self.model, self.data, q).copy()
        else:
            tau = pin.rnea(self.model, self.data, q, v, a).copy()
        if payloads:
            pin.framesForwardKinematics(self.model, self.data, q)
            pin.computeJointJacobians(self.model, self.data, q)
            for p in payloads:
                f = self.tcp[p.side]
                J = pin.getFrameJacobian(self.model, self.data, f, pin.LOCAL_WORLD_ALIGNED)
                r = self.data.oMf[f].rotation @ p.tcp_com  # TCP origin -> payload centre, world axes
                Jc = J[:3] - pin.skew(r) @ J[3:]  # the payload centre's linear Jacobian
                tau -= Jc.T @ (p.mass_kg * GRAVITY)
        return tau

    def compensation(self, q: np.ndarray, payloads: tuple[Payload, ...] = (), v: np.ndarray | None = None, a: np.ndarray | None = None) -> np.ndarray:
        """What to add to a command so that the robot stands at ``q``: K^-1 g(q) [rad] (moving
        with ``v`` and ``a``: K^-1 times the inverse dynamics' torques)."""
        return self.compliance * self.gravity(q, payloads, v, a)

    def stands_at(self, q_cmd: np.ndarray, payloads: tuple[Payload, ...] = (), iterations: int = 3) -> np.ndarray:
        """Where the robot stands under the command ``q_cmd`` (fixed point of q = q_cmd - K^-1 g(q))."""
        q = q_cmd.copy()
        for _ in range(iterations):
            q = q_cmd - self.compensation(q, payloads)
        return q

    def tcp_sag(self, q_cmd: np.ndarray, payloads: tuple[Payload, ...] = ()) -> dict[str, np.ndarray]:
        """Per arm: where its TCP stands minus where the command puts it [m, world axes]."""
        pin.framesForwardKinematics(self.model, self.data, q_cmd)
        nominal = {s: self.data.oMf[f].translation.copy() for s, f in self.tcp.items()}
        pin.framesForwardKinematics(self.model, self.data, self.stands_at(q_cmd, payloads))
        return {s: self.data.oMf[f].translation - nominal[s] for s, f in self.tcp.items()}
