"""What each operation asks of its arm: TCP poses or a joint goal, allowed contacts, load."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from dsl.graph import Op, OpKind
from executor.regions import Regions
from robots.grasping import hand_grasp_poses, place_poses
from robots.kinematics import Kinematics
from robots.scene import Scene
from robots.spec import RobotSpec
from robots.world import Pose, WorldState

RETREAT_CLEARANCE_M = 0.05  # beyond the threshold [m]
RETREAT_LIFT_M = 0.05
RETREAT_BACK_OFF_M = (0.08, 0.05, 0.03)  # the fallbacks' distances [m], tried in turn


@dataclass(frozen=True)
class ArmGoal:
    side: str
    poses: tuple[Pose, ...] = ()  # TCP goals (world), alternatives
    configuration: np.ndarray | None = None  # or an arm joint goal [rad]
    allowed: tuple[tuple[str, str], ...] = ()
    carried: str | None = None  # object held during the motion
    moves: bool = True  # False for open / close
    #: poses in order of preference (the first that has a free IK solution wins), each named
    #: for messages; empty: the poses are equal alternatives, the nearest solution wins
    preference: tuple[str, ...] = ()

    def target_y(self, kin: Kinematics, q: np.ndarray, spec: RobotSpec) -> float:
        """TCP y at the goal (the first alternative; poses differ only in rotation)."""
        if self.poses:
            return float(self.poses[0].position[1])
        if self.configuration is not None:
            qq = q.copy()
            qq[spec.indices(spec.arm(self.side).group)] = self.configuration
            return float(kin.tcp_pose(qq, self.side).translation[1])
        return float(kin.tcp_pose(q, self.side).translation[1])


def target_pose(op: Op, scene: Scene, state: WorldState) -> Pose:
    """Where a place puts the object's bottom centre (world)."""
    t = op.target
    assert t is not None
    if t.slot is not None:
        return scene.slot(t.slot).pose
    x, y, z, yaw = t.pose  # type: ignore[misc]
    return Pose.from_xyz_yaw(x, y, z, yaw)


def carried_radius(scene: Scene, state: WorldState, side: str) -> float:
    held = state.held_by(side)
    return scene.object(held).type.footprint_radius if held else 0.0


def arm_goal(
    op: Op, spec: RobotSpec, scene: Scene, state: WorldState, q: np.ndarray, start_q: np.ndarray, kin: Kinematics, regions: Regions
) -> ArmGoal:
    """The goal of one operation for its arm, given the world before it."""
    side = op.arm
    idx = spec.indices(spec.arm(side).group)
    if op.kind is OpKind.GRAB:
        obj = scene.object(op.object)  # type: ignore[arg-type]
        return ArmGoal(side, hand_grasp_poses(spec, obj, state.objects[obj.name]), allowed=((obj.name, side),))
    if op.kind is OpKind.PLACE:
        att = state.attachments[side]
        obj = scene.object(att.object)
        return ArmGoal(side, place_poses(obj, att.tcp_T_object, target_pose(op, scene, state)), carried=obj.name)
    if op.kind is OpKind.MOVE:
        held = state.held_by(side)
        if op.configuration is not None:
            return ArmGoal(side, configuration=spec.configuration(op.configuration)[idx], carried=held)
        x, y, z, yaw = op.pose  # type: ignore[misc]
        R = pin.utils.rotate("z", yaw) @ np.diag([1.0, -1.0, -1.0])  # hand pointing down
        return ArmGoal(side, (Pose.from_se3(pin.SE3(R, np.array([x, y, z]))),), carried=held)
    if op.kind is OpKind.HOME:
        return ArmGoal(side, configuration=start_q[idx], carried=state.held_by(side))
    if op.kind is OpKind.RETREAT:
        return retreat_goal(side, spec, scene, state, q, kin, regions)
    return ArmGoal(side, moves=False)


def retreat_goal(side: str, spec: RobotSpec, scene: Scene, state: WorldState, q: np.ndarray, kin: Kinematics, regions: Regions) -> ArmGoal:
    """Fig. 5.8: leave the shared band sideways (and a little up) before the other arm comes.

    Where that pose is out of reach (an object placed near the robot), the hand backs off
    along its approach axis, straight up, towards the body (its arm's mount) or away from it
    and up, 8, then 5, then 3 cm: the first of these with a free IK solution is the goal
    (issue 20.2).
    """
    tcp = kin.tcp_pose(q, side)
    th = regions.threshold(side, carried_radius(scene, state, side))
    y = th + RETREAT_CLEARANCE_M if side == "left" else th - RETREAT_CLEARANCE_M
    p = tcp.translation.copy()
    sideways = p.copy()
    if (side == "left" and p[1] < y) or (side == "right" and p[1] > y):
        sideways[1] = y
    sideways[2] += RETREAT_LIFT_M
    mount = kin.frame_pose(q, spec.arm(side).mount).translation
    body = np.array([mount[0] - p[0], mount[1] - p[1], 0.0])
    body = body / max(float(np.linalg.norm(body)), 1e-9)
    up = np.array([0.0, 0.0, 1.0])
    candidates = [(f"sideways out of the shared band to y = {sideways[1]:+.2f} m, {RETREAT_LIFT_M * 100:.0f} cm up", sideways)]
    for d in RETREAT_BACK_OFF_M:
        cm = f"{d * 100:.0f} cm"
        candidates += [
            (f"{cm} back along the approach axis", p - d * tcp.rotation[:, 2]),
            (f"{cm} straight up", p + d * up),
            (f"{cm} towards the body and up", p + d * (body + up) / np.sqrt(2)),
            (f"{cm} away from the body and up", p + d * (up - body) / np.sqrt(2)),
        ]
    poses = tuple(Pose.from_se3(pin.SE3(tcp.rotation, np.asarray(x, float))) for _, x in candidates)
    return ArmGoal(side, poses, carried=state.held_by(side), preference=tuple(n for n, _ in candidates))
