"""Compliance benchmark (thesis 6.1.2, fig. 6.3): the gravity model against MuJoCo.

* prediction: at random collision-free configurations (arms at random within their limits,
  the torso at table 5.2's start) the model's settled TCP (q = q_cmd - K^-1 g(q), robots/compliance.py)
  against where MuJoCo's compliant robot settles;
* fig. 6.3: both arms straight and horizontal, swept in an arc from 60 deg behind the side
  to straight forward: the chest joint's (torso 4) gravity torque against its tilt, and how
  far the tilt leaves a straight line;
* both arms straight forward, horizontal: the TCP sag in MuJoCo, commanded as planned and
  with compensation (the command q + K^-1 g(q));
* ``--png``: the sag over the main table like the reach map -- per point a top grasp's IK
  solution, coloured by how far its TCP sags uncompensated.

The compliant joints are position servos whose gain is the joint's stiffness: the
torque-tilt line is straight by construction, so the fig. 6.3 figure checks the model and
the simulator agree, not the robot; the thesis measured the real one.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from executor.argtypes import PROJECT, positive_int
from executor.progress import Progress
from robots.collision import CollisionChecker
from robots.compliance import Compliance
from robots.ik import IKSolver
from robots.kinematics import Kinematics
from robots.mjcf import empty_scene, settle
from robots.scene import load_scene
from robots.spec import DEFAULT_ROBOT, load_robot
from robots.world import WorldState

HELP = "the compliance model against MuJoCo: prediction, fig. 6.3's torque-tilt line, the sag with the arms forward"
SCENE = PROJECT / "tasks" / "scenes" / "dlr_logo.yaml"
THESIS = {"sag_arms_forward_mm": 30.0, "torque_tilt_linearity_deg": 0.07}


def add_arguments(p) -> None:
    p.add_argument("--robot", default=DEFAULT_ROBOT, help=f"robot name [default: {DEFAULT_ROBOT}]")
    p.add_argument("--configurations", type=positive_int, default=20, help="random configurations for the prediction [default: 20]")
    p.add_argument("--sweep", type=positive_int, default=11, help="arm azimuths in the fig. 6.3 sweep [default: 11]")
    p.add_argument("--png", metavar="FILE", help="write the sag over the main table as a PNG")


def run(args):
    spec = load_robot(args.robot)
    model, kin = Compliance(spec), Kinematics(spec)
    start = load_scene(SCENE).start if spec.name == DEFAULT_ROBOT else next(iter(spec.configurations))
    q0 = spec.configuration(start)
    rng = np.random.default_rng(args.seed)
    figures: dict[str, float] = {}
    print(f"compliance benchmark, {spec.name} (stiffnesses: the profile's physics:, sources there)")

    worst = []
    free = CollisionChecker(spec, empty_scene(spec), WorldState(dict(zip(spec.joint_names, q0, strict=True))), wall=False)
    with Progress(args.configurations, "model vs MuJoCo") as bar:
        for _ in range(args.configurations):
            while True:  # a configuration that touches itself settles against the contact, not the springs
                q = q0.copy()
                for a in spec.arms.values():
                    idx = spec.indices(a.group)
                    q[idx] = rng.uniform(spec.lower[idx], spec.upper[idx])
                if free.is_free(q):
                    break
            predicted, settled = model.stands_at(q), settle(spec, q)
            worst.append(max(float(np.linalg.norm(kin.tcp_pose(predicted, s).translation - kin.tcp_pose(settled, s).translation))
                             for s in spec.arms))  # fmt: skip
            bar.advance()
    figures["prediction_max_error_mm"] = 1000 * max(worst)
    figures["prediction_median_error_mm"] = 1000 * float(np.median(worst))
    print(f"  prediction vs MuJoCo's settled robot, {args.configurations} random configurations: largest TCP difference "
          f"{figures['prediction_max_error_mm']:.3f} mm (median {figures['prediction_median_error_mm']:.3f} mm)  [issue: within 1 mm]")  # fmt: skip

    if spec.couplings:  # a robot with a compliant, coupled chest: thesis fig. 6.3
        _sweep(spec, model, kin, q0, args.sweep, figures)
        _forward(spec, model, kin, q0, figures)
    if args.png:
        _sag_map(spec, model, kin, q0, Path(args.png), figures)
        print(f"  sag map written to {args.png}")
    return figures, THESIS


def straight_arm(spec, kin, q: np.ndarray, side: str, azimuth: float, iterations: int = 40) -> np.ndarray:
    """``q`` with the arm of ``side`` straight (every joint but the two at the shoulder at 0)
    and pointing horizontally at ``azimuth`` [rad, world]: the best of a 10 deg grid over the
    two shoulder joints, refined by Gauss-Newton."""
    arm = spec.arm(side)
    idx = spec.indices(arm.group)
    x = q.copy()
    x[idx] = 0.0
    want = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
    lo, hi = spec.lower[idx[:2]], spec.upper[idx[:2]]

    def direction(v):
        y = x.copy()
        y[idx[:2]] = v
        d = kin.tcp_pose(y, side).translation - kin.frame_pose(y, arm.mount).translation
        return d / np.linalg.norm(d)

    grid = [np.array([a, b]) for a in np.arange(lo[0], hi[0], math.radians(10)) for b in np.arange(lo[1], hi[1], math.radians(10))]
    v = min(grid, key=lambda g: float(np.linalg.norm(direction(g) - want)))
    for _ in range(iterations):
        e = direction(v) - want
        J = np.column_stack([(direction(v + h) - direction(v - h)) / 2e-4 for h in np.eye(2) * 1e-4])
        step = np.linalg.lstsq(J, -e, rcond=None)[0]
        v = np.clip(v + step, lo, hi)
        if np.linalg.norm(step) < 1e-10:
            break
    x[idx[:2]] = v
    if np.linalg.norm(direction(v) - want) > 1e-3:
        raise ValueError(f"the {side} arm cannot point straight at {math.degrees(azimuth):.0f} deg")
    return x


def _both_straight(spec, kin, q0, azimuth_left: float) -> np.ndarray:
    """Both arms straight and horizontal; the coupled joint's sources at 0 and 15 deg (the
    facts sheet's sweep: torso (0, 0, 15 deg), the chest then at -15 deg)."""
    q = q0.copy()
    chest = spec.couplings[0]
    q[[spec.joint_index(j) for j in chest.sources]] = [0.0, math.radians(15.0)][: len(chest.sources)]
    q = spec.apply_couplings(q)
    q = straight_arm(spec, kin, q, "left", azimuth_left)
    return straight_arm(spec, kin, q, "right", -azimuth_left)


def _sweep(spec, model, kin, q0, n: int, figures) -> None:
    """Fig. 6.3: chest torque against its tilt over the arc, and the line's straightness (the
    chest: the robot's coupled joint, torso 4 on Justin)."""
    j4 = spec.joint_index(spec.couplings[0].joint)
    rows = []
    for az in np.linspace(math.radians(150.0), 0.0, n):  # 60 deg behind the side (left arm) to straight forward
        q = _both_straight(spec, kin, q0, float(az))
        tau = float(model.gravity(q)[j4])
        tilt = float(q[j4] - settle(spec, q)[j4])
        rows.append((math.degrees(az), tau, math.degrees(tilt)))
    tau, tilt = np.array([r[1] for r in rows]), np.array([r[2] for r in rows])
    slope, offset = np.polyfit(tau, tilt, 1)
    deviation = float(np.max(np.abs(tilt - (slope * tau + offset))))
    figures.update({"torso4_torque_min_nm": float(tau.min()), "torso4_torque_max_nm": float(tau.max()),
                    "torso4_tilt_min_deg": float(tilt.min()), "torso4_tilt_max_deg": float(tilt.max()),
                    "torso4_linearity_deg": deviation, "torso4_stiffness_fit_nm_rad": float(1.0 / math.radians(slope))})  # fmt: skip
    print("  fig. 6.3: both arms straight and horizontal, swept from 60 deg behind the side to straight forward (torso 0, 0, 15 deg)")
    print(f"    {'azimuth [deg]':>13s} {'torso-4 torque [N m]':>21s} {'tilt [deg]':>11s}")
    for az, t, tl in rows:
        print(f"    {az:13.0f} {t:21.1f} {tl:11.3f}")
    print(f"    torque {tau.min():.0f}..{tau.max():.0f} N m, tilt {tilt.min():.2f}..{tilt.max():.2f} deg; largest deviation from the "
          f"fitted line {deviation:.4f} deg (thesis: within +-{THESIS['torque_tilt_linearity_deg']} deg on the robot); fitted stiffness "
          f"{figures['torso4_stiffness_fit_nm_rad']:.0f} N m/rad")  # fmt: skip


def _forward(spec, model, kin, q0, figures) -> None:
    """Both arms straight forward, horizontal: the sag, uncompensated and compensated."""
    q = _both_straight(spec, kin, q0, 0.0)
    plain, compensated = settle(spec, q), settle(spec, q + model.compensation(q))
    for label, qq in (("uncompensated", plain), ("compensated", compensated)):
        sag = max(float(np.linalg.norm(kin.tcp_pose(qq, s).translation - kin.tcp_pose(q, s).translation)) for s in spec.arms)
        figures[f"sag_arms_forward_{label}_mm"] = 1000 * sag
    print(f"  both arms straight forward, horizontal: TCP sag {figures['sag_arms_forward_uncompensated_mm']:.1f} mm uncompensated "
          f"(thesis: up to {THESIS['sag_arms_forward_mm']:.0f} mm; issue: 20-40 mm), "
          f"{figures['sag_arms_forward_compensated_mm']:.2f} mm compensated (issue: at most 2 mm)")  # fmt: skip


def _sag_map(spec, model, kin, q0, out: Path, figures, grid: float = 0.04) -> None:
    """The uncompensated TCP sag of a top grasp 10 cm above the main table, per arm's half."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scene = load_scene(SCENE)
    table = scene.obstacle("table")
    R = np.diag([1.0, -1.0, -1.0])
    xs = np.arange(table.pose.position[0] - table.size[0] / 2, table.pose.position[0] + table.size[0] / 2 + 1e-9, grid)
    ys = np.arange(table.pose.position[1] - table.size[1] / 2, table.pose.position[1] + table.size[1] / 2 + 1e-9, grid)
    sag = np.full((len(ys), len(xs)), np.nan)
    import pinocchio as pin

    solvers = {s: IKSolver(spec, s) for s in spec.arms}
    with Progress(len(xs) * len(ys), "sag map") as bar:
        for i, y in enumerate(ys):
            side = "left" if y >= 0 else "right"
            for k, x in enumerate(xs):
                T = pin.SE3(R, np.array([x, y, table.top_z() + 0.10]))
                res = solvers[side].solve(q0, T, max_solutions=1)
                if res.found:
                    q = q0.copy()
                    q[spec.indices(spec.arm(side).group)] = res.best
                    sag[i, k] = 1000 * float(np.linalg.norm(model.tcp_sag(q)[side]))
                bar.advance()
    figures["sag_map_max_mm"] = float(np.nanmax(sag)) if np.isfinite(sag).any() else float("nan")
    fig, ax = plt.subplots(figsize=(6, 7))
    im = ax.imshow(sag, origin="lower", extent=(xs[0] - grid / 2, xs[-1] + grid / 2, ys[0] - grid / 2, ys[-1] + grid / 2), cmap="viridis")
    fig.colorbar(im, ax=ax, label="TCP sag, uncompensated [mm]")
    ax.set_xlabel("x [m] (forward)")
    ax.set_ylabel("y [m] (left)")
    ax.set_title(f"{spec.name}: gravity sag of a top grasp 10 cm above the table\n(blank: out of reach)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
