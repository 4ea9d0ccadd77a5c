"""Plan one arm's grasp with the planning API directly (no task script).

python examples/plan_one_arm.py
"""

from pathlib import Path

from planners.motion import MotionPlanner
from planners.request import PlanRequest, PoseGoal
from robots.grasping import grasp_poses
from robots.scene import load_scene
from robots.spec import load_robot

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    spec = load_robot("justin")
    scene = load_scene(ROOT / "tasks/scenes/obstacles_case1.yaml")
    planner = MotionPlanner(spec, scene)
    teabox = scene.object("teabox")
    request = PlanRequest(
        groups=("right_arm",),
        start=spec.configuration(scene.start),
        goal=PoseGoal({"right": grasp_poses(teabox, step_deg=5.0)}),  # a grasp every 5 deg (thesis 4.3)
        state=scene.initial_state({}),
        allowed=(("teabox", "right"),),  # the hand may touch what it grasps
        deadline_s=2.0,
        seed=1,
    )
    result = planner.plan(request)
    print(
        f"{result.status}: {len(result.path)} waypoints, {result.path_length_rad:.2f} rad, "
        f"planned in {result.timings.plan_smooth_s:.3f} s, motion {result.trajectory.duration:.2f} s"
    )


if __name__ == "__main__":
    main()
