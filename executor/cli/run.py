"""``bimanual run TASK``: validate, then plan and execute every step in the simulator.

The script is validated first (nothing is planned for an invalid script). Two planner
worker processes, one per arm, each keep their own world model, synchronised from
the master before every planning phase (thesis 5.1.3). Every step is classified
parallel / joint / sequential (fig. 5.9), planned, timed, executed and checked; the
table at the end and the JSON report (--report, written also on failure or Ctrl-C)
hold every step's strategy, reason, planning and motion times and outcome.
"""

from __future__ import annotations

import argparse
import json
import math
import signal
import sys
import threading
from collections import Counter
from pathlib import Path

from dsl.errors import DSLError
from executor.argtypes import positive_float, positive_int
from executor.classify import Strategy
from executor.errors import Terminated, check_output_dir, check_output_paths, exit_code_of, handle_sigterm
from executor.load import load_task, with_source
from executor.predict import predict
from executor.progress import Progress
from executor.regions import regions_for
from executor.report import RunReport
from executor.report_text import physics_lines, step_table, two_hands_lines
from executor.runner import Runner
from executor.settings import DEFAULT_DEADLINE_S, DEFAULT_SEARCHES, PHYSICS_SEARCHES, RunSettings
from executor.view import trajectory
from planners.approach import APPROACH_M
from planners.ompl_backend import PLANNERS
from robots.textio import write_atomic

# The thesis' planning figure for the task it ran, quoted only beside that task (scene and script of the same name).
THESIS_PLANNING = {"dlr_logo": "thesis table 6.1: ~20 s per path, 483.5 s in all"}


def add_parser(sub) -> None:
    p = sub.add_parser(
        "run", help="plan and execute a task in the simulator", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("task", help="task script, e.g. tasks/dlr_logo.task")
    p.add_argument("--seed", type=int, default=1, help="random seed: the same seed gives the same plans [default: 1]")
    p.add_argument(
        "--strategy",
        choices=["auto", "parallel", "joint", "sequential"],
        default="auto",
        help="auto (fig. 5.9) or force every two-arm step [default: auto]",
    )
    p.add_argument("--planner", choices=sorted(PLANNERS), default="RRTConnect", help="OMPL planner [default: RRTConnect]")
    p.add_argument(
        "--deadline",
        type=float,
        default=DEFAULT_DEADLINE_S,
        help=f"planning deadline per step [s] unless the script sets one [default: {DEFAULT_DEADLINE_S:g}]",
    )
    p.add_argument("--resolution", type=positive_float, default=1.0, help="collision-check resolution [deg] [default: 1]")
    p.add_argument(
        "--timing",
        choices=["continuous", "segments"],
        default="continuous",
        help="continuous: the arms pass the corners of their paths at speed (blends, checked for collisions); "
        "segments: every straight piece from rest to rest (the arm stops at every corner) [default: continuous]",
    )
    p.add_argument(
        "--collision",
        choices=["coal", "fast"],
        default="fast",
        help="collision checks while planning: fast (the compiled core, whole edges per call, the same states and "
        "contact tolerance as coal) or coal (the reference); every executed motion is re-checked with coal by the "
        "simulator either way [default: fast]",
    )
    p.add_argument(
        "--search",
        choices=["ompl", "compiled"],
        default="ompl",
        help="where the planner searches: ompl (the --planner through OMPL, its edges checked by the collision back-end) or "
        "compiled (RRT-Connect and the smoother each in one compiled call beside the fast core: needs --planner RRTConnect "
        "and --collision fast) [default: ompl]",
    )
    p.add_argument(
        "--searches",
        type=positive_int,
        default=None,
        help="a motion that needs the search (the straight line and the over-the-top paths collide) is searched this many "
        "times, each with its own seed, and the shortest timed motion runs -- unless the first is within 25 %% of the "
        f"straight line's time already; 1: the first path found [default: {DEFAULT_SEARCHES}; {PHYSICS_SEARCHES} with --sim physics]",
    )
    _simulator_options(p)
    _output_options(p)
    p.set_defaults(handler=run)


def _simulator_options(p) -> None:
    """Where the motions run: the kinematic simulator or MuJoCo, and how."""
    p.add_argument(
        "--sim",
        choices=["kinematic", "physics"],
        default="kinematic",
        help="kinematic: the ideal robot (rigid joints, held objects follow the hand, exact placements) -- fast; "
        "physics: MuJoCo, the robot sags under gravity (its joints are springs), hands hold by friction, objects can "
        "slip, fall or be pushed, and every step starts from the world physics measured [default: kinematic]",
    )
    p.add_argument(
        "--no-compensate",
        dest="compensate",
        action="store_false",
        help="with --sim physics: command the plan as it is, so the robot sags (by default the command adds the "
        "model's gravity deflection K^-1 g(q), so the robot stands where the plan says, thesis 6.1.2)",
    )
    p.add_argument(
        "--grasp",
        choices=["friction", "weld"],
        default="friction",
        help="with --sim physics: friction (the fingers hold what they squeeze; it can slip or fall) or weld, an "
        "ablation: a grabbed object is welded to the hand until it is let go -- what holding by friction costs, "
        "measured [default: friction]",
    )
    p.add_argument(
        "--physics-scene",
        metavar="YAML",
        help="with --sim physics: the world physics runs in, if not the one planned in (same objects; e.g. a table "
        "that stands higher than the planner believes)",
    )


def _output_options(p) -> None:
    """What the run writes and prints, and how it paces itself."""
    p.add_argument("--report", metavar="FILE", help="write the run report (JSON) here, also when the run fails")
    p.add_argument("--trajectory", metavar="FILE", help="write time-stamped joint values and every object's pose, 20 frames/s (JSON)")
    p.add_argument("--replay", metavar="HTML", help="write the run's 3-D replay page: one self-contained HTML file (also on failure)")
    p.add_argument("--timeline", metavar="PNG", help="write the per-arm timeline (planning and motion, by strategy) as PNG")
    p.add_argument(
        "--export",
        metavar="DIR",
        help="write every executed motion as a ROS trajectory_msgs/JointTrajectory (YAML) and as CSV, 100 Hz (also on failure)",
    )
    p.add_argument("--explain", action="store_true", help="print the wall, the thresholds and every step's reasoning first")
    p.add_argument(
        "--plan-ahead",
        action="store_true",
        help="plan the next step (any strategy) while this one executes, from the world it will leave (thesis 7.1); "
        "used only if that world comes about. It pays off when execution takes time: with --realtime",
    )
    p.add_argument(
        "--realtime",
        action="store_true",
        help="execute at the robot's speed: every motion takes its duration of wall-clock time, as on the real robot",
    )
    p.add_argument("--verbose", action="store_true", help="show the planners' own log lines")


def run(args: argparse.Namespace) -> int:
    if threading.current_thread() is not threading.main_thread():
        return _run(args)  # signals belong to the main thread
    saved = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return _run(args)
    finally:  # in-process callers (tests, the server) get their handlers back
        for sig, handler in saved.items():
            signal.signal(sig, handler)


def _run(args: argparse.Namespace) -> int:
    if args.deadline <= 0 or not math.isfinite(args.deadline):
        from executor.errors import UsageError

        raise UsageError("--deadline must be a positive number of seconds")
    if args.search == "compiled" and (args.planner, args.collision) != ("RRTConnect", "fast"):
        from executor.errors import UsageError

        raise UsageError(f"--search compiled is RRT-Connect on the fast collision core: it needs --planner RRTConnect and --collision fast "
                         f"(given {args.planner} and {args.collision})")  # fmt: skip
    check_output_paths(report=args.report, trajectory=args.trajectory, replay=args.replay, timeline=args.timeline)
    if args.export:
        check_output_dir("--export", args.export)
    got = _validated(args)
    if isinstance(got, int):
        return got
    task, predictions = got
    sim = _simulator(args, task)
    bar = Progress(len(task.graph.steps), f"running {Path(args.task).name}" + (" in physics" if sim else ""))
    runner = Runner(task, _settings(args), on_step=lambda rep: bar.advance(note=f"{rep.strategy} {rep.status}"), predictions=predictions,
                    simulator=sim)  # fmt: skip
    code, interrupted = 1, ""
    try:
        report = runner.run()
        code = 0 if report.success else 1
    except KeyboardInterrupt as exc:
        report = runner.report
        code, interrupted = exit_code_of(exc), _signal_name(exc)
        report.notes.append(f"interrupted ({interrupted}): the report holds the steps finished so far")
    finally:
        _ignore_signals()  # a second Ctrl-C must not cut the report in half
        bar.close()
        failed, replay, exported = _write_outputs(args, task, runner)
    _summary(args, task, report, interrupted, replay, exported, bool(runner.frames))
    return code or failed


def _validated(args: argparse.Namespace):
    """The task and validation's predictions, or the exit code of a script that is invalid (or interrupted)."""
    try:
        task = load_task(args.task)
        if args.sim == "physics":  # planned with the grasps physics needs
            from executor.physics import physics_task

            task = physics_task(task)
    except DSLError as exc:
        for d in exc.diagnostics:
            print(with_source(d).render(), file=sys.stderr)
        print(f"{args.task}: invalid; nothing was planned", file=sys.stderr)
        return 1
    handle_sigterm()
    try:
        forced = None if args.strategy == "auto" else Strategy(args.strategy)
        predictions, kin = predict(task.graph, task.spec, task.scene, forced=forced)
    except KeyboardInterrupt as exc:  # still validating: an empty report says so
        what = _signal_name(exc)
        if args.report:
            report = RunReport(str(task.path), args.seed, args.strategy, args.planner, interrupted=True, timing=args.timing)
            report.notes.append(f"interrupted ({what}) while validating: nothing was planned")
            report.write(args.report)
        print(f"INTERRUPTED ({what}) while validating; nothing was planned", file=sys.stderr)
        return exit_code_of(exc)
    for d in [d for d in kin if d.severity != "error"] + [d for d in kin if d.severity == "error"]:
        print(with_source(d).render(), file=sys.stderr)
    if any(d.severity == "error" for d in kin):
        print(f"{args.task}: kinematically invalid; nothing was planned", file=sys.stderr)
        return 1
    if args.explain:
        print(regions_for(task.spec, task.scene).describe())
        for p in predictions:
            print(f"  step {p.step.index:3d} line {p.step.span.line:3d}: {p.step.describe()}: {p.decision.strategy} -- {p.decision.reason}")
    return task, predictions


def _simulator(args: argparse.Namespace, task):
    """The physics simulator of ``--sim physics`` (None: the runner's kinematic one)."""
    from executor.errors import UsageError

    physics_only = [f for f, v in (("--no-compensate", not args.compensate), ("--physics-scene", args.physics_scene),
                                   ("--grasp weld", args.grasp == "weld")) if v]  # fmt: skip
    if args.sim != "physics":
        if physics_only:
            raise UsageError(f"{', '.join(physics_only)} needs --sim physics")
        return None
    if args.plan_ahead:
        raise UsageError("--plan-ahead plans from the world a step will leave, which physics only measures afterwards: "
                         "use it with --sim kinematic")  # fmt: skip
    from executor.physics import PhysicsSimulator
    from robots.scene import load_scene

    scene = load_scene(args.physics_scene) if args.physics_scene else None
    return PhysicsSimulator(task.spec, task.scene, math.radians(args.resolution), compensate=args.compensate, physics_scene=scene,
                            record=bool(args.trajectory or args.replay or args.timeline), grasp=args.grasp)  # fmt: skip


def _settings(args: argparse.Namespace) -> RunSettings:
    return RunSettings(seed=args.seed, strategy=args.strategy, planner=args.planner, deadline_s=args.deadline,
                       resolution_rad=math.radians(args.resolution), record=bool(args.trajectory or args.replay or args.timeline),
                       verbose=args.verbose, plan_ahead=args.plan_ahead, timing=args.timing, collision=args.collision,
                       realtime=args.realtime, keep_motions=bool(args.export),
                       approach_m=APPROACH_M if args.sim == "physics" else 0.0, search=args.search,
                       searches=args.searches)  # fmt: skip


def _write_outputs(args: argparse.Namespace, task, runner: Runner) -> tuple[int, Path | None, int]:
    """The report first, then the trajectory, the page, the timeline and the export: an exit code
    (1 where one of them could not be written), the replay's path and how many motions went out."""
    code, replay, exported = 0, None, 0
    if args.report:
        runner.report.write(args.report)
    doc = trajectory.document(task, runner.report, runner.frames, args.seed)
    if args.trajectory:
        write_atomic(args.trajectory, json.dumps(doc) + "\n")
    if (args.replay or args.timeline) and runner.frames:
        from executor.view.write import write_replay, write_timeline_png

        try:  # the report is written already: a page that cannot be written costs only the page
            if args.replay:
                replay = write_replay(doc, str(task.path), args.replay, runner.report.to_json())
            if args.timeline:
                write_timeline_png(doc, str(task.path), args.timeline)
        except OSError as exc:
            print(f"error: cannot write the replay or timeline: {exc.strerror or exc}", file=sys.stderr)
            code = 1
    if args.export:
        try:
            exported = _export(runner, task, Path(args.export))
        except OSError as exc:
            print(f"error: cannot write the exported motions: {exc.strerror or exc}", file=sys.stderr)
            code = 1
    return code, replay, exported


def _summary(args: argparse.Namespace, task, report: RunReport, interrupted: str, replay, exported: int, moved: bool) -> None:
    """The end-of-run table, the strategies and timing in a line each, the verdict, what was written."""
    print(step_table(report))
    t = report.totals()
    by = t["by_strategy"]
    used = ", ".join(f"{k} {v['steps']}" for k, v in by.items())
    one = Counter(s.strategy for s in report.steps if s.strategy not in by)
    label = {"single": "one arm", "hand": "hands only"}
    extra = "".join(f"; {label.get(k, k)} {n}" for k, n in sorted(one.items(), key=lambda kv: kv[0] != "single") if k)
    print(f"strategies used: {used}{extra}")
    corners, stops = sum(s.corners for s in report.steps), sum(s.corner_stops for s in report.steps)
    dev = max((s.max_deviation_rad for s in report.steps), default=0.0)
    print(f"timing {report.timing}: {corners} path corners, the arm stops at {stops}; largest blend deviation {dev:.3f} rad")
    for line in two_hands_lines(report):
        print(line)
    for line in physics_lines(report):
        print(line)
    print(
        f"plan-ahead (thesis 7.1): {report.plan_ahead_saved_s:.2f} s of planning ran while the simulator executed the step before; "
        f"on a robot moving in real time it would save up to {report.plan_ahead_saving_s:.2f} s of waiting"
    )
    if args.realtime and report.steps:
        motion, first = sum(s.execution_s for s in report.steps), report.steps[0].planning_s
        print(
            f"real time: wall-clock {report.wall_s:.2f} s for {motion:.2f} s of motion and {first:.2f} s of planning the first step "
            f"({report.wall_s / (motion + first) - 1:+.1%}; the rest of the planning {'ran during motion' if args.plan_ahead else 'waited'})"
        )
    steps = len(task.graph.steps)
    verdict = (
        f"INTERRUPTED ({interrupted}) after {len(report.steps)} of {steps} steps"
        if interrupted
        else "SUCCESS"
        if report.success
        else "FAILED"
    )
    thesis = THESIS_PLANNING.get(task.scene.name) if task.path.stem == task.scene.name else None
    print(f"{verdict}: {args.task}, seed {args.seed}, total planning {t['planning_s']:.2f} s" + (f" ({thesis})" if thesis else ""))
    if args.report:
        print(f"report written to {args.report}")
    if replay is not None:
        print(f"replay written to {replay} (open it in a browser; it needs no network)")
    if args.timeline and moved:
        print(f"timeline written to {args.timeline}")
    if args.export:
        print(f"{exported} motions exported to {args.export} (ROS JointTrajectory YAML and CSV, 100 Hz; the arms' and the hands' fingers')")


def _export(runner, task, out: Path) -> int:
    """Every executed motion as step<index>_<k>.yaml / .csv (executor/export.py)."""
    from executor.export import write_motion

    out.mkdir(parents=True, exist_ok=True)
    count: Counter = Counter()
    ops = {s.index: s.describe() for s in task.graph.steps}
    hands = {task.spec.joint_names[i]: a.hand for a in task.spec.arms.values() for i in task.spec.indices(a.hand)}
    for index, traj in runner.motions:
        count[index] += 1
        hand = hands.get(traj.joint_names[0])  # a hand's fingers (issue 20.15): their own file, in order
        name = f"step{index:03d}_{count[index]}" + (f"_{hand}" if hand else "")
        what = f"{hand} fingers, {traj.duration:.2f} s" if hand else f"motion {count[index]}"
        write_motion(out, name, traj.joint_names, traj.times, traj.positions, traj.velocities, traj.accelerations,
                     note=f"step {index}: {ops.get(index, '')}, {what}")  # fmt: skip
    return sum(count.values())


def _ignore_signals() -> None:
    if threading.current_thread() is not threading.main_thread():
        return
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)


def _signal_name(exc: KeyboardInterrupt) -> str:
    return "SIGTERM" if isinstance(exc, Terminated) else "Ctrl-C"
