"""TCP poses for grasping and placing objects, and the held object's relative pose."""

from __future__ import annotations

import pinocchio as pin

from robots.scene import MovableObject, ObjectType
from robots.world import Pose


def grasp_poses(obj: MovableObject, at: Pose | None = None, step_deg: float | None = None, height: float | None = None) -> tuple[Pose, ...]:
    """World TCP poses that grasp ``obj`` standing at ``at`` (default: its own pose).

    One pose per grasp family and rotation step about the object's z axis; ``height``
    (a robot's ``grasp_heights_m`` for this object type) puts the TCP that high above the
    object's bottom.
    """
    base = (at or obj.pose).to_se3()
    return tuple(Pose.from_se3(base * g) for grasp in obj.type.grasps for g in grasp.poses(step_deg, height))


def hand_grasps(spec, otype: ObjectType, step_deg: float | None = None) -> list[pin.SE3]:
    """The TCP poses in the object frame that ``spec``'s hand grasps ``otype`` with: its grasp
    height and yaw step for the type, where its profile gives them (a coarser ``step_deg`` wins)."""
    steps = [x for x in (step_deg, spec.grasp_yaw_steps.get(otype.name)) if x is not None]
    height = spec.grasp_heights.get(otype.name)
    return [g for grasp in otype.grasps for g in grasp.poses(max(steps) if steps else None, height)]


def hand_grasp_poses(spec, obj: MovableObject, at: Pose | None = None) -> tuple[Pose, ...]:
    """World TCP poses that ``spec``'s hand grasps ``obj`` with, standing at ``at`` (default:
    its own pose): :func:`hand_grasps` placed there."""
    base = (at or obj.pose).to_se3()
    return tuple(Pose.from_se3(base * g) for g in hand_grasps(spec, obj.type))


def tcp_T_object(tcp_world: pin.SE3, object_world: pin.SE3) -> Pose:
    """The held object's pose in the TCP frame (kept while carrying it)."""
    return Pose.from_se3(tcp_world.actInv(object_world))


PLACE_YAW_STEP_DEG = 15.0  # a place may turn its object about the vertical in these steps


def place_poses(obj: MovableObject, tcp_T_obj: Pose, target: Pose, yaw_step_deg: float = PLACE_YAW_STEP_DEG, symmetric: bool = True) -> tuple[Pose, ...]:
    """World TCP poses that put a held object down at ``target`` (bottom centre).

    The object may be turned about its z axis in ``yaw_step_deg`` steps (objects in
    this project are rotationally symmetric enough for that), so the arm can choose.
    """
    X = tcp_T_obj.to_se3().inverse()  # object -> TCP
    steps = max(1, round(360.0 / yaw_step_deg)) if symmetric else 1
    out = []
    for k in range(steps):
        rot = pin.SE3(pin.utils.rotate("z", k * yaw_step_deg * 3.141592653589793 / 180.0), pin.SE3.Identity().translation)
        out.append(Pose.from_se3(target.to_se3() * rot * X))
    return tuple(out)


def two_hand_grasp_pairs(obj: MovableObject, at: Pose | None = None, height: float | None = None) -> tuple[tuple[Pose, Pose], ...]:
    """World TCP pose pairs (one per hand, in the order of the type's two end families) that
    hold a two-handed object standing at ``at``: every tilt of one end with every tilt of the other."""
    base = (at or obj.pose).to_se3()
    a, b = obj.type.grasps[:2]
    return tuple((Pose.from_se3(base * ga), Pose.from_se3(base * gb)) for ga in a.poses(None, height) for gb in b.poses(None, height))
