"""Writing a run's pages: the 3-D replay (HTML) and the per-arm timeline (PNG), from a trajectory document."""

from __future__ import annotations

from pathlib import Path


def robot_and_scene(doc: dict, where: str):
    from executor.errors import InputError
    from executor.view import trajectory
    from robots.errors import RobotsError
    from robots.scene import load_scene
    from robots.spec import load_robot

    try:
        spec = load_robot(doc["robot"])
    except RobotsError as exc:
        raise InputError(f"{where}: the trajectory's robot: {exc}") from None
    trajectory.check_robot(doc, spec, where)
    scene_path = Path(str(doc.get("scene", "")))
    if not scene_path.is_file():
        raise InputError(f"{where}: the trajectory's scene file is not there: {scene_path}")
    return spec, load_scene(scene_path)


def write_replay(doc: dict, where: str, out: str | Path, report: dict | None = None) -> Path:
    from executor.view.page import page_data, write_page

    spec, scene = robot_and_scene(doc, where)
    size = write_page(out, page_data(spec, scene, doc, report))
    return Path(out).resolve() if size else Path(out)


def write_timeline_png(doc: dict, where: str, out: str | Path) -> None:
    from executor.view.page import motion_by_arm
    from executor.view.timeline import draw_timeline

    spec, _ = robot_and_scene(doc, where)
    steps = [dict(s) for s in doc["steps"]]
    motion_by_arm(spec, doc["frames"], steps)
    draw_timeline(steps, out, title=Path(str(doc.get("task", "run"))).name)
