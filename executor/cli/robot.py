"""``bimanual robot``: print the robot model -- groups, limits, configurations, frames, bodies."""

from __future__ import annotations

import argparse

import numpy as np

from robots.collision import CollisionChecker
from robots.kinematics import Kinematics
from robots.scene import load_scene
from robots.spec import DEFAULT_ROBOT, RobotSpec, load_robot


def add_parser(sub) -> None:
    p = sub.add_parser(
        "robot",
        help="the robot model at a glance: groups, joints, arms, configurations",
        description="Print a robot's groups, joints with limits, couplings, named configurations "
        "(checked for limits, couplings and -- with --scene -- collisions), TCP frames and collision bodies.",
    )
    p.add_argument("--robot", default=DEFAULT_ROBOT, help=f"robot name (a folder under robots/) or profile path [default: {DEFAULT_ROBOT}]")
    p.add_argument("--scene", help="also check every named configuration for collisions in this scene file")
    p.add_argument(
        "--mjcf",
        metavar="OUT",
        help="write the MuJoCo model physics runs (generated from the URDF, the profile's physics: and -- with --scene -- "
        "the scene: supports, obstacles, objects as free bodies) as MJCF XML, for inspection",
    )
    p.add_argument(
        "--sag",
        metavar="CONFIG",
        help="print how far each TCP sags under gravity at a named configuration (the compliance model K^-1 g(q), "
        "thesis 6.1.2) and where MuJoCo's compliant robot settles, without and with compensation",
    )
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    spec = load_robot(args.robot)
    scene = load_scene(args.scene) if args.scene else None
    if args.mjcf or args.sag:
        from executor.errors import UsageError

        if args.sag and args.sag not in spec.configurations:
            raise UsageError(f"unknown configuration {args.sag!r}; {spec.name} has: {', '.join(spec.configurations)}")
        if args.mjcf:
            from robots.mjcf import build, empty_scene
            from robots.textio import write_atomic

            q = spec.configuration(args.sag) if args.sag else spec.neutral()
            objects = {n: o.pose for n, o in scene.objects.items()} if scene else {}
            write_atomic(args.mjcf, build(spec, scene or empty_scene(spec), objects, q).to_xml())
            print(f"MuJoCo model of {spec.name}{' in ' + scene.name if scene else ''} written to {args.mjcf}")
        if args.sag:
            print(sag_report(spec, args.sag))
        return 0
    print(summary(spec, scene))
    return 0


def sag_report(spec: RobotSpec, config: str) -> str:
    """The TCP sag at a configuration: the compliance model's, and MuJoCo's settled robot
    commanded without and with compensation (robots/compliance.py, robots/mjcf.py)."""
    from robots.compliance import Compliance
    from robots.mjcf import settle

    model = Compliance(spec)
    q = spec.configuration(config)
    predicted = model.tcp_sag(q)
    plain = settle(spec, q)
    compensated = settle(spec, q + model.compensation(q))
    kin = Kinematics(spec)
    out = [f"{spec.name} at {config}: TCP sag under gravity [mm] (x, y, z; |d|)",
           f"  {'arm':6s} {'model':>30s} {'MuJoCo':>30s} {'MuJoCo compensated':>30s}"]  # fmt: skip
    for side in spec.arms:
        nominal = kin.tcp_pose(q, side).translation
        cols = [predicted[side], kin.tcp_pose(plain, side).translation - nominal, kin.tcp_pose(compensated, side).translation - nominal]
        out.append(f"  {side:6s} " + " ".join(f"{_vec_mm(v):>30s}" for v in cols))
    tau = model.gravity(q)
    worst = int(np.argmax(np.abs(model.compliance * tau)))
    out.append(f"  largest joint deflection: {spec.joint_names[worst]} {np.degrees(model.compliance[worst] * tau[worst]):.3f} deg "
               f"(gravity torque {tau[worst]:.1f} N m, stiffness {spec.physics.stiffness[worst]:.0f} N m/rad)")  # fmt: skip
    return "\n".join(out)


def _vec_mm(v) -> str:
    v = np.asarray(v) * 1000
    return f"({v[0]:+5.1f}, {v[1]:+5.1f}, {v[2]:+5.1f}; {np.linalg.norm(v):4.1f})"


def _deg(v: float) -> str:
    return f"{np.degrees(v):7.2f}"


def summary(spec: RobotSpec, scene=None) -> str:
    kin = Kinematics(spec)
    out = [f"robot {spec.name}: {spec.description}", f"  profile {spec.profile_path}", f"  URDF    {spec.urdf_path}", ""]
    out.append(f"groups ({len(spec.groups)}), joints with limits [deg] and velocity [deg/s]:")
    for g, joints in spec.groups.items():
        out.append(f"  {g} ({len(joints)})")
        if g.endswith("hand"):
            i = spec.joint_index(joints[0])
            out.append(
                f"    {joints[0]} .. {joints[-1]}: e.g. [{_deg(spec.lower[i])}, {_deg(spec.upper[i])}], {np.degrees(spec.velocity[i]):.0f} deg/s"
            )
            continue
        for j in joints:
            i = spec.joint_index(j)
            out.append(f"    {j:14s} [{_deg(spec.lower[i])}, {_deg(spec.upper[i])}]  v {np.degrees(spec.velocity[i]):5.1f}")
    out.append(f"  acceleration {np.degrees(spec.acceleration[0]):.0f} deg/s^2, jerk {np.degrees(spec.jerk[0]):.0f} deg/s^3 (every joint)")
    out.append("")
    out.append("couplings:")
    for c in spec.couplings:
        out.append(f"  {c.joint} = {c.gain:+g} * ({' + '.join(c.sources)})")
    out.append("")
    out.append("arms:")
    for side, a in spec.arms.items():
        out.append(f"  {side}: group {a.group}, hand {a.hand}, IK frame {a.mount}, TCP {a.tcp}, IK {a.ik}")
    out.append("")
    checker = CollisionChecker(spec, scene, scene.initial_state({}), wall=False) if scene else None
    where = f" and collision-free in {scene.name}" if scene else ""
    out.append(f"named configurations (within limits, coupled{where}):")
    for name in spec.configurations:
        q = spec.configuration(name)
        bad = spec.limit_violations(q)
        coupled = spec.coupling_error(q) < 1e-9
        status = "ok" if not bad and coupled else "INVALID: " + "; ".join(bad + ([] if coupled else ["coupling violated"]))
        if checker is not None:
            contacts = checker.contacts(q)
            status += ", collision-free" if not contacts else f", contacts: {', '.join(map(str, contacts[:4]))}"
        tcps = "  ".join(f"{s} TCP ({', '.join(f'{v:.3f}' for v in kin.tcp_pose(q, s).translation)})" for s in spec.arms)
        out.append(f"  {name:14s} {status}")
        out.append(f"  {'':14s} {tcps}")
    out.append("")
    bodies = [(spec.model.frames[g.parentFrame].name, type(g.geometry).__name__, g.geometry) for g in spec.geometry.geometryObjects]
    out.append(
        f"collision bodies ({len(bodies)}; padding {spec.padding_m * 1000:.0f} mm, cylinders as capsules: {spec.cylinders_as_capsules}):"
    )
    for link, kind, g in bodies:
        if kind == "Box":
            dims = "box " + " x ".join(f"{2 * v:.3f}" for v in g.halfSide)
        elif kind == "Cylinder":
            dims = f"{'capsule' if spec.cylinders_as_capsules else 'cylinder'} r {g.radius:.3f} l {2 * g.halfLength:.3f}"
        else:
            dims = kind.lower()
        out.append(f"  {link:16s} {dims}")
    out.append(f"  never checked: parent/child links, one hand's bodies among themselves, and {len(spec.disabled_pairs)} profile pairs")
    return "\n".join(out)
