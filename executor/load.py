"""Load a task script with everything it names: program, scene, robot, operation graph."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from dsl import ast
from dsl.confine import outside
from dsl.errors import Diagnostic, DSLError
from dsl.graph import OpGraph
from dsl.lower import lower
from dsl.parser import parse, parse_file
from executor.sceneinfo import scene_info
from robots.errors import InputFileError
from robots.scene import Scene, load_scene
from robots.spec import RobotSpec, load_robot
from robots.textio import read_text
from robots.world import WorldState


@dataclass
class LoadedTask:
    path: Path
    program: ast.Program
    scene: Scene
    spec: RobotSpec
    graph: OpGraph
    warnings: list[Diagnostic]


def load_task(
    path: str | Path, text: str | None = None, root: Path | None = None, held: dict[str, str] | None = None, world: WorldState | None = None
) -> LoadedTask:
    """Parse, check and lower; DSLError with every diagnostic, or InputFileError for the scene.

    ``text``: the script's text, as if it were the file at ``path`` (a server's submission).
    ``root``: the scene and every include must lie inside this folder.
    ``held``: what each hand holds when the script starts (a served robot's world).
    ``world``: where the objects stand when it starts (a served robot's): `objects on SUPPORT` reads it.
    """
    path = Path(path)
    program = parse_file(path) if text is None else parse(text, str(path))
    h = program.header
    scene, scene_path = _scene(path, text, h, root)
    spec, robot = _robot(path, text, h, scene, root)
    graph, diags = lower(program, scene_info(scene, spec, world), str(scene_path), robot, root=root, held=held)
    errors = [d for d in diags if d.severity == "error"]
    if errors:
        raise DSLError(diags)
    return LoadedTask(path, program, scene, spec, graph, [d for d in diags if d.severity != "error"])


def _fail(path: Path, text: str | None, span: ast.Span, message: str, hint: str = "") -> DSLError:
    return DSLError([Diagnostic(span, message, hint, source_line=_src(path, text, span.line))])


def _scene(path: Path, text: str | None, h, root: Path | None) -> tuple[Scene, Path]:
    """The script's scene (inside ``root``, where given), or one diagnostic at its line."""
    if h.scene is None:
        raise _fail(
            path,
            text,
            ast.Span(str(path), 1, 1, 1, 2),
            "the script names no scene",
            'add a first line such as: scene "scenes/cubes_22.yaml"',
        )
    span = h.scene_span or h.span
    scene_path = (path.parent / h.scene).resolve()
    if problem := outside(path.parent / h.scene, root, "scene", h.scene):
        raise _fail(path, text, span, problem, f"scenes must lie under {root.resolve()}")
    try:
        return load_scene(scene_path), scene_path
    except InputFileError:
        if not scene_path.exists():
            raise _fail(path, text, span, f"scene file not found: {h.scene}", f"paths are relative to {path.parent}") from None
        raise


def _robot(path: Path, text: str | None, h, scene: Scene, root: Path | None) -> tuple[RobotSpec, str]:
    """The robot (the script's `robot` line must agree with the scene), or one diagnostic at its line."""
    robot = h.robot or scene.robot
    span = h.robot_span or h.span
    if h.robot and h.robot != scene.robot:  # 20.9: one message at the robot line, not an unknown configuration later
        raise _fail(path, text, span, f"robot {h.robot} contradicts the scene: {scene.name} ({h.scene}) is laid out for {scene.robot}",
                    f"write `robot {scene.robot}`, leave the robot line out, or choose a scene made for {h.robot}")  # fmt: skip
    outside = robot_outside(robot, root)
    if outside:  # 20.11: a scene inside the root names a robot profile outside it
        where = h.robot_span if h.robot else (h.scene_span or h.span)
        raise _fail(path, text, where, outside, "name a robot (justin, panda_dual) or a profile under the root")
    try:
        return load_robot(robot), robot
    except Exception as exc:
        raise _fail(path, text, span, str(exc)) from None


def robot_outside(robot: str, root: Path | None) -> str | None:
    """Why a robot given as a profile path may not be loaded under ``root`` (None: it may).

    A robot is named (a folder under ``robots/``) or given as a profile path; with a root
    (a server's) the path must lie inside it, as scenes and includes must.
    """
    if Path(robot).suffix not in (".yaml", ".yml"):
        return None
    return outside(robot, root, "robot profile")


def _src(path: Path, text: str | None, n: int) -> str:
    if text is None:
        return _line(path, n)
    lines = text.splitlines()
    return lines[n - 1] if 0 < n <= len(lines) else ""


def _line(path: Path, n: int) -> str:
    try:
        lines = read_text(path).splitlines()
    except (OSError, ValueError):
        return ""
    return lines[n - 1] if 0 < n <= len(lines) else ""


def with_source(d: Diagnostic) -> Diagnostic:
    if d.source_line:
        return d
    return dataclasses.replace(d, source_line=_line(Path(d.span.file), d.span.line))
