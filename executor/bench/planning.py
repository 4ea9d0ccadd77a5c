"""Planning benchmark: the thesis' planning scenarios, each over N seeded runs.

  one_arm_table         4.2: random carafe positions, right arm, a grasp every 30 deg
  obstacles_case1..4    4.3: tea box among obstacles, the set-up shifted over the table
  shelf                 4.4: tea box between glass and carafe on a shelf board
  cubes_14dof_transit   5.2.1: both arms to the next cube pair (14 DOF, no wall)
  cubes_14dof_wall_transit        the same with the virtual wall (thesis: "14 DOF mit Wand")
  cubes_14dof_transfer  5.2.1: both cubes carried to their slots (14 DOF, no wall)
  cubes_14dof_wall_transfer       the same with the wall
  cubes_2x7_transit     5.2.1: the transits, 2 x 7 DOF with the wall (max of both arms)
  cubes_2x7_transfer    5.2.1: the transfers, 2 x 7 DOF with the wall
  handover              issue 12: a cube handed from the left hand to the right (executor/bench/two_hands.py)
  tray_carry            issue 12: the tray grabbed with both hands and carried (a closed chain)
  panda_pillars         issue 24, the dual Panda's right arm (the one-arm problems vectorised planners
  panda_shelf             are measured on; our own scenes, tasks/scenes/panda/planning_*.yaml): over a
  panda_posts             row of pillars, from a shelf's compartment into the one above, over a wall of
  panda_compartments      short posts, between two compartments side by side, between pillars and a bar
  panda_pillars_posts     of posts above them; one start and goal each, the straight line colliding

Per case: success rate within the deadline, median / p95 / max of planning + smoothing
time and of smoothing alone, path length [rad], waypoints (raw -> smoothed),
trajectory duration, collision checks per second, and the thesis' figure beside ours; and
where a request's time goes (medians of the solved runs): IK, the over-the-top candidates,
the search (the straight line and OMPL), smoothing, timing and verification.
Thesis times include IK and smoothing (and, for 4.2-4.4, execution in simulation).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import cache, partial

import numpy as np
import pinocchio as pin

from executor.argtypes import PROJECT, positive_float, positive_int
from executor.bench import percentile, ratio
from executor.bench.ompl_log import write_log
from executor.bench.two_hands import carry_runs, handover_runs
from executor.progress import Progress
from planners.motion import MotionPlanner
from planners.ompl_backend import PLANNERS
from planners.request import PlanRequest, PlanResult, PoseGoal
from robots.grasping import grasp_poses, place_poses, tcp_T_object
from robots.kinematics import Kinematics
from robots.scene import Scene, load_scene
from robots.spec import RobotSpec, load_robot
from robots.world import Attachment, Pose

HELP = "motion planning on the thesis' scenarios: success, times, path quality"

SCENES = PROJECT / "tasks" / "scenes"


@dataclass(frozen=True)
class Case:
    name: str
    scene: str
    deadline_s: float
    thesis: dict[str, float]
    make: Callable | None  # (ctx, runs, rng, args) -> iterator of (request list) per run
    note: str = ""
    #: a whole coupled step per run instead (executor/bench/two_hands.py): (ctx, case, args, bar, make_req) -> stats
    custom: Callable | None = None

    @property
    def robot(self) -> str:
        """The robot its scene names (robots/scene.py: the default robot where it names none)."""
        return _scene_robot(self.scene)


@cache
def _scene_robot(scene: str) -> str:
    return load_scene(f"{SCENES}/{scene}.yaml").robot


def add_arguments(p) -> None:
    p.add_argument("--runs", type=positive_int, default=10, help="runs per case [default: 10; the thesis used 100]")
    p.add_argument("--cases", default="all", help="comma-separated case names, or 'all' [default: all]")
    p.add_argument("--planner", default="RRTConnect", choices=sorted(PLANNERS), help="OMPL planner [default: RRTConnect]")
    p.add_argument(
        "--search-only",
        action="store_true",
        help="no over-the-top path before the search: the OMPL planner alone (to compare planners)",
    )
    p.add_argument("--resolution", type=positive_float, default=1.0, help="collision-check resolution [deg] [default: 1, as the thesis]")
    p.add_argument("--deadline", type=positive_float, help="override every case's deadline [s]")
    p.add_argument(
        "--ompl-log",
        metavar="DIR",
        help="also write one log per case in OMPL's benchmark log format (ompl_benchmark_statistics turns them into "
        "Planner Arena's database)",
    )
    p.add_argument(
        "--collision",
        default="coal",
        choices=("coal", "fast", "both", "compiled", "fast+compiled"),
        help="collision back-end: coal (the reference), fast (the compiled core, whole edges per call), or both side by side "
        "with the ratio; compiled: the fast core with RRT-Connect and the smoother compiled beside it (planners/rrt_kernel.py), "
        "fast+compiled: those two side by side [default: coal]",
    )


class _Ctx:
    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        self.kin = Kinematics(spec)
        self.scenes: dict[str, Scene] = {}
        self.planners: dict[str, MotionPlanner] = {}

    def scene(self, name: str) -> Scene:
        if name not in self.scenes:
            self.scenes[name] = load_scene(f"{SCENES}/{name}.yaml")
            self.planners[name] = MotionPlanner(self.spec, self.scenes[name])
        return self.scenes[name]


def _req(ctx, args, case, groups, start, goal, state, *, wall, allowed, seed) -> PlanRequest:
    return PlanRequest(
        groups,
        start,
        goal,
        state,
        wall=wall,
        allowed=tuple(allowed),
        resolution_rad=math.radians(args.resolution),
        deadline_s=args.deadline or case.deadline_s,
        planner=args.planner,
        seed=seed,
        over_the_top=not args.search_only,
        collision="fast" if getattr(args, "backend", "coal") == "compiled" else getattr(args, "backend", "coal"),
        search="compiled" if getattr(args, "backend", "coal") == "compiled" else "ompl",
    )


def _one_arm_table(ctx, case, runs, rng, args) -> Iterator[list[PlanRequest]]:
    scene = ctx.scene(case.scene)
    planner = ctx.planners[case.scene]
    q0 = ctx.spec.configuration(scene.start)
    obj = scene.object("carafe")
    support = scene.support_under(obj.pose)
    k = 0
    while k < runs:
        # thesis 4.2: a random position; planned where the IK finds a grasp at all
        x = rng.uniform(support.pose.position[0] - support.size[0] / 2 + 0.06, support.pose.position[0] + support.size[0] / 2 - 0.06)
        y = rng.uniform(-support.size[1] / 2 + 0.06, support.size[1] / 2 - 0.06)
        pose = Pose.from_xyz_yaw(x, y, support.top_z(), 0.0)
        state = scene.initial_state({})
        state.objects["carafe"] = pose
        goal = PoseGoal({"right": grasp_poses(obj, pose, 30.0)})
        req = _req(
            ctx, args, case, (ctx.spec.arm("right").group,), q0, goal, state, wall=False, allowed=[("carafe", "right")], seed=args.seed + k
        )
        if not _reachable(planner, req):
            continue
        k += 1
        yield [req]


def _reachable(planner: MotionPlanner, req: PlanRequest) -> bool:
    side = next(s for s, a in planner.spec.arms.items() if a.group in req.groups)
    ik = planner._ik[side]
    chk = planner.checker(req)
    return any(ik.solve(req.start, p.to_se3(), collision_free=chk.is_free, max_solutions=1).found for p in req.goal.poses[side])


def _shifted(
    ctx, case, runs, rng, args, *, target: str, offsets: list[tuple[float, float, float]], step: float
) -> Iterator[list[PlanRequest]]:
    """The whole set-up (target and obstacles) shifted by random offsets (4.3, 4.4)."""
    scene = ctx.scene(case.scene)
    planner = ctx.planners[case.scene]
    q0 = ctx.spec.configuration(scene.start)
    k = tries = 0
    while k < runs and tries < 50 * runs:
        tries += 1
        dx, dy, dz = offsets[int(rng.integers(len(offsets)))]
        state = scene.initial_state({})
        for name, o in scene.objects.items():
            x, y, z = o.pose.position
            state.objects[name] = Pose((x + dx, y + dy, z + dz), o.pose.quaternion)
        if not all(scene.support_under(p) is not None for p in state.objects.values()):
            continue
        goal = PoseGoal({"right": grasp_poses(scene.object(target), state.objects[target], step)})
        req = _req(
            ctx, args, case, (ctx.spec.arm("right").group,), q0, goal, state, wall=False, allowed=[(target, "right")], seed=args.seed + k
        )
        if not _reachable(planner, req):
            continue
        k += 1
        yield [req]


def _obstacles(ctx, case, runs, rng, args):
    offsets = [(dx, dy, 0.0) for dx in np.arange(0.0, 0.45, 0.1) for dy in np.arange(-0.2, 0.65, 0.1)]
    yield from _shifted(ctx, case, runs, rng, args, target="teabox", offsets=offsets, step=5.0)


def _shelf(ctx, case, runs, rng, args):
    boards = [0.0, 0.29, 0.60]  # lowest three boards (tops 1.074, 1.364, 1.674)
    offsets = [(dx, dy, dz) for dz in boards for dx in (0.0, 0.1) for dy in (-0.1, 0.0, 0.1, 0.2)]
    yield from _shifted(ctx, case, runs, rng, args, target="teabox", offsets=offsets, step=10.0)


DOWN = np.diag([1.0, -1.0, -1.0])  # the hand pointing down, its fingers opening along y
FORWARD = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # pointing forward (+x), fingers along y


def _fixed(ctx, case, runs, rng, args, *, start: tuple[float, float, float], goal: tuple[float, float, float], R: np.ndarray):
    """One start and one goal for the right arm, ``runs`` seeds: the start configuration is the
    IK solution nearest the scene's start (collision-free), the goal the TCP pose."""
    scene = ctx.scene(case.scene)
    planner = ctx.planners[case.scene]
    q0 = ctx.spec.configuration(scene.start)
    group = ctx.spec.arm("right").group
    state = scene.initial_state({})
    goal_set = PoseGoal({"right": (Pose.from_se3(pin.SE3(R, np.array(goal))),)})
    chk = planner.checker(_req(ctx, args, case, (group,), q0, goal_set, state, wall=False, allowed=[], seed=args.seed))
    sol = planner._ik["right"].solve(q0, pin.SE3(R, np.array(start)), collision_free=chk.is_free, max_solutions=1)
    if not sol.found:
        raise ValueError(f"{case.name}: the start pose has no collision-free IK solution")
    q = q0.copy()
    q[ctx.spec.indices(group)] = sol.best
    for k in range(runs):
        yield [_req(ctx, args, case, (group,), q, goal_set, state, wall=False, allowed=[], seed=args.seed + k)]


def _cube_pairs(scene: Scene) -> list[tuple[str, str]]:
    """Cube pairs in the thesis' order: by distance to the table centre (5.2.1, fn. 5)."""
    cx, cy = scene.obstacle("table").pose.position[:2]

    def key(n):
        x, y = scene.objects[n].pose.position[:2]
        return math.hypot(x - cx, y - cy)

    left = sorted((n for n, o in scene.objects.items() if o.pose.position[1] > 0), key=key)
    right = sorted((n for n, o in scene.objects.items() if o.pose.position[1] < 0), key=key)
    return list(zip(left, right, strict=False))


def _transit_requests(ctx, case, k, args, *, joint: bool, wall: bool = False):
    scene = ctx.scene(case.scene)
    q0 = ctx.spec.configuration(scene.start)
    pairs = _cube_pairs(scene)
    lc, rc = pairs[(args.seed + k) % len(pairs)]  # seed s starts at pair s: a campaign's one-run seeds cover the pairs
    state = scene.initial_state({})
    goals = {"left": grasp_poses(scene.object(lc)), "right": grasp_poses(scene.object(rc))}
    allowed = [(lc, "left"), (rc, "right")]
    if joint:
        return [_req(ctx, args, case, ctx.spec.arm_groups, q0, PoseGoal(goals), state, wall=wall, allowed=allowed, seed=args.seed + k)]
    return [
        _req(ctx, args, case, (f"{s}_arm",), q0, PoseGoal({s: goals[s]}), state, wall=True, allowed=allowed, seed=args.seed + k)
        for s in ("left", "right")
    ]


def _cubes_transit(ctx, case, runs, rng, args, *, joint: bool = True, wall: bool = False):
    """Both arms to the k-th cube pair: 14 DOF (with or without the wall) or 2 x 7 with it."""
    for k in range(runs):
        yield _transit_requests(ctx, case, k, args, joint=joint, wall=wall)


def _cubes_transfer(ctx, case, runs, rng, args, *, joint: bool = True, wall: bool = False):
    """Both cubes of the k-th pair, held, carried to their slots: one 14-DOF request (with or
    without the wall) or one per arm (2 x 7, with the wall), from the grasp the transit reached."""
    scene = ctx.scene(case.scene)
    planner = ctx.planners[case.scene]
    spec, kin = ctx.spec, ctx.kin
    pairs = _cube_pairs(scene)
    slots_l = sorted(n for n in scene.slots if n.startswith("l"))
    slots_r = sorted(n for n in scene.slots if n.startswith("r"))
    for k in range(runs):
        (transit,) = _transit_requests(ctx, case, k, args, joint=True)
        res = planner.plan(transit)  # not timed: it only provides the grasp configuration
        if not res.solved:
            yield []  # counted as a failed attempt (issue 20.16), not left out
            continue
        q = transit.start.copy()
        q[np.concatenate([spec.indices(g) for g in spec.arm_groups])] = res.trajectory.end
        lc, rc = pairs[(args.seed + k) % len(pairs)]
        state = scene.initial_state({})
        goals = {}
        for side, cube, slot in (("left", lc, slots_l[(args.seed + k) % len(slots_l)]), ("right", rc, slots_r[(args.seed + k) % len(slots_r)])):
            X = tcp_T_object(kin.tcp_pose(q, side), scene.object(cube).pose.to_se3())
            state.attachments[side] = Attachment(cube, side, X)
            goals[side] = place_poses(scene.object(cube), X, scene.slot(slot).pose)
        if joint:
            yield [_req(ctx, args, case, ctx.spec.arm_groups, q, PoseGoal(goals), state, wall=wall, allowed=[], seed=args.seed + k)]
        else:
            yield [_req(ctx, args, case, (f"{s}_arm",), q, PoseGoal({s: goals[s]}), state, wall=True, allowed=[], seed=args.seed + k)
                   for s in ("left", "right")]  # fmt: skip


CASES = [
    Case("one_arm_table", "table_carafe", 1.0, {"mean_plan_smooth_execute_s": 11.97, "waypoints": 89}, _one_arm_table),
    *[
        Case(f"obstacles_case{i}", f"obstacles_case{i}", 1.0, {"mean_plan_smooth_execute_s": t, "waypoints": w}, _obstacles)
        for i, t, w in ((1, 16.78, 125), (2, 14.26, 100), (3, 16.95, 119), (4, 22.06, 75))
    ],
    Case(
        "shelf",
        "shelf",
        10.0,
        {"mean_plan_smooth_execute_s": 42.0, "waypoints": 186},
        _shelf,
        "a narrow passage between the boards: 10 s deadline",
    ),
    # thesis tables 5.3/5.4 (60 s deadline): planning and motion means, success per path
    Case(
        "cubes_14dof_transit",
        "cubes_22",
        2.0,
        {"mean_plan_s": 23.57, "success_rate": 0.79, "mean_motion_s": 1.16},
        _cubes_transit,
        "thesis: 14 DOF without wall, 60 s deadline",
    ),
    Case(
        "cubes_14dof_wall_transit",
        "cubes_22",
        2.0,
        {"mean_plan_s": 24.08, "success_rate": 0.821, "mean_motion_s": 1.26},
        partial(_cubes_transit, wall=True),
        "thesis: 14 DOF with wall, 60 s deadline",
    ),
    Case(
        "cubes_14dof_transfer",
        "cubes_22",
        2.0,
        {"mean_plan_s": 26.21, "success_rate": 0.97, "mean_motion_s": 1.91},
        _cubes_transfer,
        "thesis: 14 DOF without wall, 60 s deadline",
    ),
    Case(
        "cubes_14dof_wall_transfer",
        "cubes_22",
        2.0,
        {"mean_plan_s": 25.36, "success_rate": 0.975, "mean_motion_s": 1.74},
        partial(_cubes_transfer, wall=True),
        "thesis: 14 DOF with wall, 60 s deadline",
    ),
    Case(
        "cubes_2x7_transit",
        "cubes_22",
        2.0,
        {"mean_plan_s": 17.35, "success_rate": 1.0, "mean_motion_s": 0.75},
        partial(_cubes_transit, joint=False),
        "thesis: 2 x 7 DOF with wall, 60 s",
    ),
    Case(
        "cubes_2x7_transfer",
        "cubes_22",
        2.0,
        {"mean_plan_s": 16.73, "success_rate": 1.0, "mean_motion_s": 0.74},
        partial(_cubes_transfer, joint=False),
        "thesis: 2 x 7 DOF with wall, 60 s",
    ),
    Case(
        "handover",
        "handoff",
        5.0,
        {},
        None,
        "issue 12: meeting-pose search + 14-DOF approach + back-off; no thesis figure",
        custom=handover_runs,
    ),
    Case(
        "tray_carry",
        "tray",
        5.0,
        {},
        None,
        "issue 12: grasp pair + 14-DOF approach + closed-chain carry; no thesis figure",
        custom=carry_runs,
    ),
    # issue 24: one-arm problems of the kind vectorised planners are measured on, for the dual
    # Panda's right arm (its left arm standing ready); no thesis figure
    *[
        Case(f"panda_{name}", f"panda/planning_{name}", 2.0, {}, partial(_fixed, start=a, goal=b, R=R), note)
        for name, a, b, R, note in (
            ("pillars", (0.40, -0.30, 0.88), (0.72, -0.30, 0.88), DOWN, "over a row of pillars 0.10 m apart"),
            ("shelf", (0.66, -0.30, 0.97), (0.66, -0.30, 1.23), FORWARD, "a shelf's lower compartment to the one above"),
            ("posts", (0.40, -0.30, 0.88), (0.72, -0.30, 0.88), DOWN, "over a wall of short posts"),
            ("compartments", (0.66, -0.44, 1.11), (0.66, -0.10, 1.11), FORWARD, "compartment to compartment, side by side"),
            ("pillars_posts", (0.40, -0.30, 0.88), (0.72, -0.30, 0.88), DOWN, "between the pillars' tops and a bar of posts"),
        )
    ],
]


def _run_case(ctx, case, args, bar) -> tuple[dict[str, float], list[dict]]:
    """A case's figures and its runs' records (none for a coupled step's custom runs)."""
    if case.custom is not None:
        return case.custom(ctx, case, args, bar, _make_req(args)), []
    records = []
    for record in case_runs(ctx, case, args):
        records.append(record)
        bar.advance(note=case.name)
    return _case_stats(records), records


def _make_req(args):
    def make_req(ctx, case, groups, start, goal, state, *, wall, allowed, seed):
        return _req(ctx, args, case, groups, start, goal, state, wall=wall, allowed=allowed, seed=seed)

    return make_req


def case_runs(ctx, case, args) -> Iterator[dict]:
    """``args.runs`` seeded runs of a (non-custom) case, one record each: solved, the time it
    took (a failure counted at its deadline), and the solved run's path figures."""
    rng = np.random.default_rng(args.seed)
    planner = ctx.planners.get(case.scene) or (ctx.scene(case.scene) and ctx.planners[case.scene])
    for reqs in case.make(ctx, case, args.runs, rng, args):
        yield plan_run(planner, reqs, case.deadline_s)


def plan_run(planner: MotionPlanner, reqs: list[PlanRequest], deadline_s: float) -> dict:
    """One run of a case: its requests planned one after another (2 x 7: the slower arm's time,
    thesis 5.2.1.3). No requests: a run that could not be set up, a failed attempt (20.16)."""
    if not reqs:
        return {"solved": False, "status": "set-up failed", "time_s": deadline_s, "checks": 0, "busy_s": 0.0}
    results: list[PlanResult] = []
    busy = 0.0
    for req in reqs:
        t0 = time.perf_counter()
        results.append(planner.plan(req))
        busy += time.perf_counter() - t0
    solved = all(r.solved for r in results)
    status = next((str(r.status) for r in results if not r.solved), str(results[0].status))
    record = {"solved": solved, "status": status, "checks": sum(r.collision_checks for r in results), "busy_s": busy,
              "statuses": [str(r.status) for r in results], "time_s": max(r.deadline_s for r in reqs)}  # fmt: skip
    if solved:
        record.update(
            time_s=max(r.timings.plan_smooth_s for r in results),
            smooth_s=max(r.timings.smoothing_s for r in results),
            pieces={k: max(getattr(r.timings, k) for r in results) for k in PIECES},
            path_length_rad=sum(r.path_length_rad for r in results),
            raw_waypoints=sum(r.raw_waypoints for r in results),
            waypoints=sum(len(r.path) for r in results),
            duration_s=max(r.trajectory.duration for r in results),
            straight_line=all(r.straight_line for r in results),
            over_the_top=any(r.path_source == "over the top" for r in results),
        )
    return record


#: where a request's time goes (planners.request.Timings), in the order a request spends it
PIECES = {"ik_s": "IK", "lift_s": "over the top", "planning_s": "search", "smoothing_s": "smoothing", "timing_s": "timing + verification"}


def _case_stats(records: list[dict]) -> dict:
    """A case's figures: success, the solved runs' medians / p95 / max (and every run's median,
    a failure at its deadline), smoothing's share, path quality, how the paths were found."""
    ok = [r for r in records if r["solved"]]
    plan_s, smooth_s = [r["time_s"] for r in ok], [r["smooth_s"] for r in ok]
    lengths, raw_wp, wp, durations = ([r[k] for r in ok] for k in ("path_length_rad", "raw_waypoints", "waypoints", "duration_s"))
    every = [r["time_s"] for r in records]
    statuses: dict[str, int] = {}
    for r in records:
        for s in r.get("statuses", [r["status"]]):
            statuses[s] = statuses.get(s, 0) + 1
    busy, checks = sum(r["busy_s"] for r in records), sum(r["checks"] for r in records)
    attempted, straight, over = len(records), sum(r["straight_line"] for r in ok), sum(r["over_the_top"] for r in ok)
    checks_per_s = checks / busy if busy > 0 else float("nan")
    ok = len(ok)
    total_plan = sum(plan_s)
    return {
        "runs": attempted,
        "success_rate": ok / attempted if attempted else float("nan"),
        "median_plan_smooth_s": percentile(plan_s, 50),
        "median_all_runs_s": percentile(every, 50),
        "p95_plan_smooth_s": percentile(plan_s, 95),
        "max_plan_smooth_s": max(plan_s) if plan_s else float("nan"),
        "median_smooth_s": percentile(smooth_s, 50),
        "p95_smooth_s": percentile(smooth_s, 95),
        "max_smooth_s": max(smooth_s) if smooth_s else float("nan"),
        "smoothing_share": (sum(smooth_s) / total_plan) if total_plan > 0 else float("nan"),
        "median_path_length_rad": percentile(lengths, 50),
        "median_raw_waypoints": percentile(raw_wp, 50),
        "median_waypoints": percentile(wp, 50),
        "median_duration_s": percentile(durations, 50),
        "straight_line_share": straight / ok if ok else float("nan"),
        "over_the_top_share": over / ok if ok else float("nan"),
        "checks_per_s": checks_per_s,
        **{f"median_{k}": percentile([r["pieces"][k] for r in records if r["solved"]], 50) for k in PIECES},
        "_statuses": statuses,  # type: ignore[dict-item]
    }


def run(args):
    ctxs: dict[str, _Ctx] = {}

    def ctx_for(robot: str) -> _Ctx:
        if robot not in ctxs:
            ctxs[robot] = _Ctx(load_robot(robot))
        return ctxs[robot]

    names = [c.name for c in CASES]
    chosen = CASES if args.cases == "all" else []
    if args.cases != "all":
        for n in args.cases.split(","):
            match = [c for c in CASES if c.name == n.strip()]
            if not match:
                from executor.errors import UsageError

                raise UsageError(f"unknown case {n!r}; available: {', '.join(names)}")
            chosen += match
    figures: dict[str, float] = {}
    thesis: dict[str, float] = {}
    rows, logs = [], []
    backends = {"both": ["coal", "fast"], "fast+compiled": ["fast", "compiled"]}.get(args.collision, [args.collision])
    # every compiled kernel loaded before anything is timed (the corners' IK, and the fast core), per robot
    for case in {c.robot: c for c in reversed(chosen)}.values():
        ctx = ctx_for(case.robot)
        ctx.scene(case.scene)
        ctx.planners[case.scene].warm_up("coal" if backends == ["coal"] else "fast")
    with Progress(len(chosen) * args.runs * len(backends), "planning benchmark") as bar:
        for case in chosen:
            ctx = ctx_for(case.robot)
            ctx.scene(case.scene)
            for backend in backends:
                args.backend = backend
                t0 = time.perf_counter()
                stats, records = _run_case(ctx, case, args, bar)
                if args.ompl_log and records:
                    logs.append(write_log(args.ompl_log, f"{case.name}" + ("" if backend == "coal" else f"_{backend}"), records,
                                          planner=args.planner, seed=args.seed, deadline_s=args.deadline or case.deadline_s,
                                          total_s=time.perf_counter() - t0, setup=f"{case.name}: {case.note or case.scene}; {backend}"))  # fmt: skip
                statuses = stats.pop("_statuses")
                prefix = f"{case.name}." if backend == "coal" else f"{case.name}.{backend}."
                for k, v in stats.items():
                    figures[f"{prefix}{k}"] = v
                rows.append((case, stats, statuses, backend))
            for k, v in case.thesis.items():
                thesis[f"{case.name}.{k}"] = v
    _print_table(args, backends, rows, figures)
    if logs:
        print(f"OMPL benchmark logs: {', '.join(str(p) for p in logs)}\n  (ompl_benchmark_statistics -d bench.db {args.ompl_log}/*.log "
              f"builds the database Planner Arena reads; coupled cases have no log)")  # fmt: skip
    return figures, thesis


def _print_table(args, backends: list[str], rows: list, figures: dict[str, float]) -> None:
    """One row per case (and back-end), its outcomes and notes; fast vs coal where both ran."""
    first = "" if args.search_only else " (after the straight line and the over-the-top path)"
    print(
        f"planning benchmark: {args.planner}{first}, resolution {args.resolution:g} deg, {args.runs} runs per case, seed {args.seed}, "
        f"collision {' and '.join(backends)}"
    )
    print(
        f"{'case':26s} {'ok':>6s} {'plan+smooth median/p95/max [s]':>32s} {'smooth med':>10s} {'share':>6s} {'len':>6s} {'wp':>9s} {'motion':>7s} {'checks/s':>9s}  thesis"
    )
    by_case: dict[str, dict[str, dict]] = {}
    for case, s, statuses, backend in rows:
        by_case.setdefault(case.name, {})[backend] = s
        th = case.thesis
        tfig = th.get("mean_plan_smooth_execute_s", th.get("mean_plan_s", float("nan")))
        thesis_col = f"{tfig:g} s ({ratio(s['median_plan_smooth_s'], tfig)})" if math.isfinite(tfig) else "-"
        f = lambda key, spec, width=0, s=s: format(s[key], spec) if math.isfinite(s[key]) else "-".rjust(width)  # noqa: E731  (a coupled step has no smoothing)
        wp = f"{s['median_raw_waypoints']:3.0f}->{s['median_waypoints']:<3.0f}" if math.isfinite(s["median_waypoints"]) else "-".rjust(9)
        label = case.name if len(backends) == 1 else f"{case.name} [{backend}]"
        print(
            f"{label:26s} {s['success_rate']:6.0%} {f('median_plan_smooth_s', '10.4f', 10)} /{f('p95_plan_smooth_s', '8.4f', 8)} /"
            f"{f('max_plan_smooth_s', '8.4f', 8)} {f('median_smooth_s', '10.4f', 10)} {f('smoothing_share', '6.0%', 6)} "
            f"{f('median_path_length_rad', '6.2f', 6)} {wp} {f('median_duration_s', '6.2f', 6)}s {f('checks_per_s', '9,.0f', 9)}  {thesis_col}"
        )
        if any(k != "solved" for k in statuses):
            print(f"{'':26s} outcomes: {', '.join(f'{k} {v}' for k, v in sorted(statuses.items()))}")
            print(f"{'':26s} median over all {s['runs']} runs, a failure at its {case.deadline_s:g} s deadline: "
                  f"{f('median_all_runs_s', '.4f')} s (the median above: the solved runs only)")  # fmt: skip
        pieces = [(label, s.get(f"median_{k}", float("nan"))) for k, label in PIECES.items()]
        if all(math.isfinite(v) for _, v in pieces):
            print(f"{'':26s} where a request's time goes (medians): " + ", ".join(f"{label} {v * 1000:.2f} ms" for label, v in pieces))
        if math.isfinite(s.get("max_chain_error_mm", float("nan"))):
            print(f"{'':26s} executed in the simulator: the closed chain off by at most {s['max_chain_error_mm']:.2g} mm and "
                  f"{s['max_chain_error_deg']:.2g} deg (limit 1 mm, 0.5 deg)")  # fmt: skip
        if case.note and case.custom is not None:
            print(f"{'':26s} {case.note}")
        elif case.note:
            print(f"{'':26s} {case.note}; straight line solved {s['straight_line_share']:.0%} of the runs")
        if s["over_the_top_share"] > 0:
            print(
                f"{'':26s} over the top (one or two corners above the middle, no search): {s['over_the_top_share']:.0%} of the solved runs"
            )
        if backend == "compiled" and "fast" in by_case.get(case.name, {}):
            c = by_case[case.name]["fast"]
            r = c["median_plan_smooth_s"] / s["median_plan_smooth_s"] if s["median_plan_smooth_s"] > 0 else float("nan")
            figures[f"{case.name}.compiled_vs_fast"] = r
            print(f"{'':26s} compiled search vs OMPL's (both on the fast core): plan + smooth median {r:.2f}x as fast; success "
                  f"{s['success_rate']:.0%} vs {c['success_rate']:.0%}; motion {s['median_duration_s']:.2f} s vs {c['median_duration_s']:.2f} s")  # fmt: skip
        if backend == "fast" and "coal" in by_case.get(case.name, {}):
            c = by_case[case.name]["coal"]
            r = c["median_plan_smooth_s"] / s["median_plan_smooth_s"] if s["median_plan_smooth_s"] > 0 else float("nan")
            figures[f"{case.name}.fast_vs_coal"] = r
            print(
                f"{'':26s} fast vs coal: plan + smooth median {r:.2f}x as fast; success {s['success_rate']:.0%} vs {c['success_rate']:.0%}"
            )
