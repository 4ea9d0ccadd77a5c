"""The replay page: one self-contained HTML file (three.js inlined, no network at view time).

The robot is drawn from its URDF's collision primitives and moved by forward kinematics
in the page (the kinematic tree and the joint values of every frame are embedded); the
scene's obstacles, objects (moving with the hand that holds them), slots, the virtual
wall and the two threshold bands are drawn from the scene file. The page's clock runs
through every step as planning (wall-clock) then motion (simulated), as the thesis'
executor did them one after the other.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from executor.regions import regions_for
from robots.scene import Scene
from robots.spec import RobotSpec

HERE = Path(__file__).resolve().parent
TEMPLATE = HERE / "page.html"
THREE = HERE / "vendor" / "three.bundle.min.js"
VIEWER = HERE / "viewer.js"  # the 3-D view, shared with the server's command page
MOVING_EPS = 1e-6  # [rad] an arm whose joints change less than this between frames stands still


def _m(M: pin.SE3) -> list[float]:
    """A transform as 16 numbers, column-major (three.js Matrix4.fromArray)."""
    return [round(float(v), 6) for v in M.homogeneous.T.reshape(-1)]


def robot_model(spec: RobotSpec) -> dict[str, Any]:
    """The kinematic tree and the collision primitives, as the page's FK needs them."""
    model = spec.model
    joints = []
    for i in range(1, model.njoints):
        jm = model.joints[i]
        kind = jm.shortname()
        if kind in ("JointModelRX", "JointModelRY", "JointModelRZ"):
            axis, typ = [1.0 * (kind[-1] == a) for a in "XYZ"], "R"
        elif kind == "JointModelRevoluteUnaligned":
            axis, typ = [float(v) for v in jm.extract().axis], "R"
        elif kind in ("JointModelPX", "JointModelPY", "JointModelPZ"):
            axis, typ = [1.0 * (kind[-1] == a) for a in "XYZ"], "P"
        elif kind == "JointModelPrismaticUnaligned":
            axis, typ = [float(v) for v in jm.extract().axis], "P"
        else:
            raise ValueError(f"joint {model.names[i]}: {kind} cannot be drawn")
        joints.append(
            {
                "name": model.names[i],
                "parent": int(model.parents[i]) - 1,  # -1: the base
                "placement": _m(model.jointPlacements[i]),
                "axis": axis,
                "type": typ,
                "q": spec.joint_index(model.names[i]),
            }
        )
    hand_links = {link: side for side, a in spec.arms.items() for link in a.hand_links}
    geoms = []
    for go in spec.geometry.geometryObjects:
        g = go.geometry
        link = model.frames[go.parentFrame].name
        if hasattr(g, "halfSide"):
            shape, size = "box", [2 * float(v) for v in g.halfSide]
        elif type(g).__name__ == "Sphere":
            shape, size = "sphere", [float(g.radius)]
        else:
            shape = "capsule" if type(g).__name__ == "Capsule" or spec.cylinders_as_capsules else "cylinder"
            size = [float(g.radius), 2 * float(g.halfLength)]
        part = "hand" if link in hand_links else "arm" if any(link.startswith(s) for s in spec.arms) else "body"
        geoms.append(
            {"link": link, "joint": int(go.parentJoint) - 1, "placement": _m(go.placement), "shape": shape, "size": size, "part": part}
        )
    return {"name": spec.name, "joints": joints, "geoms": geoms}


def scene_model(spec: RobotSpec, scene: Scene) -> dict[str, Any]:
    regions = regions_for(spec, scene)
    table = [o for o in scene.obstacles if o.support]
    x0 = min((o.pose.position[0] - o.size[0] / 2 for o in table if o.shape == "box"), default=0.3)
    x1 = max((o.pose.position[0] + o.size[0] / 2 for o in table if o.shape == "box"), default=1.1)
    return {
        "name": scene.name,
        "obstacles": [
            {"name": o.name, "shape": o.shape, "size": list(o.size), "matrix": _m(o.pose.to_se3()), "support": o.support}
            for o in scene.obstacles
        ],
        "objects": {
            n: {"type": o.type.name, "shape": o.type.shape, "size": list(o.type.size), "offset": _m(o.type.center_offset())}
            for n, o in scene.objects.items()
        },
        "slots": [{"name": s.name, "pose": [*s.pose.position, s.pose.yaw]} for s in scene.slots.values()],
        "wall": {"matrix": _m(scene.wall.pose()), "size": list(scene.wall.size), "enabled": scene.wall.enabled},
        "bands": {
            "wall_y": regions.wall_y,
            "th_left": regions.threshold("left"),
            "th_right": regions.threshold("right"),
            "x": [x0, x1],
            "z": [
                float(scene.wall.pose().translation[2] - scene.wall.size[2] / 2),
                float(scene.wall.pose().translation[2] + scene.wall.size[2] / 2),
            ],
        },
    }


def motion_by_arm(spec: RobotSpec, frames: list[dict], steps: list[dict]) -> None:
    """Each step's per-arm motion interval [t0, t1] on the frames' clock, from the joint values."""
    t = np.array([f["t_s"] for f in frames])
    q = np.array([f["q"] for f in frames])
    for st in steps:
        st["motion_by_arm"] = {}
        inside = np.flatnonzero((t >= st.get("t_start_s", 0.0) - 1e-9) & (t <= st.get("t_end_s", 0.0) + 1e-9))
        if len(inside) < 2:
            continue
        for side, arm in spec.arms.items():
            idx = spec.indices(arm.group)
            d = np.max(np.abs(np.diff(q[inside][:, idx], axis=0)), axis=1)
            moving = np.flatnonzero(d > MOVING_EPS)
            if len(moving):
                st["motion_by_arm"][side] = [float(t[inside[moving[0]]]), float(t[inside[moving[-1] + 1]])]


def page_data(spec: RobotSpec, scene: Scene, doc: dict[str, Any], report: dict[str, Any] | None = None) -> dict[str, Any]:
    frames = doc["frames"]
    steps = [dict(s) for s in doc["steps"]]
    motion_by_arm(spec, frames, steps)
    # objects: a key frame only where the pose changes (held ones move every frame)
    tracks: dict[str, dict[str, list]] = {}
    for k, f in enumerate(frames):
        for name, pose in (f.get("objects") or {}).items():
            tr = tracks.setdefault(name, {"k": [], "p": []})
            if not tr["p"] or tr["p"][-1] != pose:
                tr["k"].append(k)
                tr["p"].append([round(v, 5) for v in pose])
    held = [f.get("held_by") or {} for f in frames]
    return {
        "version": doc["version"],
        "task": doc.get("task", ""),
        "seed": doc.get("seed"),
        "robot": robot_model(spec),
        "scene": scene_model(spec, scene),
        "t": [f["t_s"] for f in frames],
        "q": [[round(v, 5) for v in f["q"]] for f in frames],
        "tracks": tracks,
        "held": held,
        "steps": steps,
        "totals": (report or {}).get("totals"),
        # a physics run: the planned TCP paths (the frames hold the measured motion), drawn as ghost lines
        "ghosts": {side: [f["plan_tcp"][side] for f in frames if f.get("plan_tcp")] for side in spec.arms} if any("plan_tcp" in f for f in frames) else {},
        "success": (report or {}).get("success"),
        # a physics run: where a grasp slipped, an object fell or was pushed, a link touched something
        "marks": [m for st in steps for m in (st.get("physics") or {}).get("marks", [])],
    }


def write_page(path: str | Path, data: dict[str, Any]) -> int:
    """Write the self-contained page; its size in bytes."""
    from robots.textio import write_atomic

    html = TEMPLATE.read_text(encoding="utf-8")
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")  # never closes the script element
    html = html.replace("/*__THREE__*/", THREE.read_text(encoding="utf-8")).replace("/*__VIEWER__*/", VIEWER.read_text(encoding="utf-8"))
    html = html.replace("/*__DATA__*/null", payload)
    write_atomic(path, html)
    return len(html.encode())
