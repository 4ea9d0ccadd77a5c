"""The replay page and the timeline (issue 8), end to end.

A short two-arm task runs with --trajectory, --replay and --timeline; the page is opened
in headless Chromium (Debian's package, driven by playwright): the robot and the table
are drawn, the arms move between the first and the last frame, the step label changes,
and the page logs no JavaScript error. Broken trajectory files give one error line.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from executor.cli import main
from executor.view import trajectory

ROOT = Path(__file__).resolve().parent.parent
TASK = ROOT / "tests" / "tasks" / "two_arm_short.task"
BACKGROUND = (233, 237, 242)  # the page's 3-D background, #e9edf2


def chromium_path() -> str | None:
    for name in (os.environ.get("BIMANUAL_CHROMIUM", ""), "chromium", "chromium-browser"):
        path = shutil.which(name) if name else None
        if path:
            return path
    return None


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("replay")
    r = subprocess.run(
        [sys.executable, "-m", "executor.cli", "run", str(TASK), "--seed", "1", "--trajectory", str(d / "t.json"),
         "--report", str(d / "r.json"), "--replay", str(d / "run.html"), "--timeline", str(d / "timeline.png")],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert f"replay written to {d / 'run.html'}" in r.stdout and f"timeline written to {d / 'timeline.png'}" in r.stdout
    return d


def test_files_written(run_dir):
    html = (run_dir / "run.html").read_text()
    assert (run_dir / "timeline.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # offline: nothing is fetched at view time
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)=", html)
    assert "https://" not in re.sub(r"/\*.*?\*/", "", html[:4000], flags=re.S)
    doc = trajectory.load(run_dir / "t.json")
    assert doc["format"] == "bimanual-trajectory" and doc["version"] == 1 and doc["robot"] == "justin"
    assert [s["strategy"] for s in doc["steps"]] == [s["strategy"] for s in json.loads((run_dir / "r.json").read_text())["steps"]]
    ends = [(s["t_start_s"], s["t_end_s"]) for s in doc["steps"]]
    assert all(a <= b for a, b in ends) and all(ends[k][1] <= ends[k + 1][0] + 1e-9 for k in range(len(ends) - 1))
    assert abs(ends[-1][1] - doc["frames"][-1]["t_s"]) < 1e-4  # frame times are written to 0.1 ms


def test_view_rewrites_the_same_page(run_dir, tmp_path, capsys):
    out = tmp_path / "again.html"
    assert main(["view", str(run_dir / "t.json"), "--report", str(run_dir / "r.json"), "-o", str(out)]) == 0
    assert out.read_text() == (run_dir / "run.html").read_text()  # same data, same page


def _broken(run_dir, tmp_path, change) -> Path:
    doc = json.loads((run_dir / "t.json").read_text())
    text = change(doc)
    path = tmp_path / "broken.json"
    path.write_text(text if isinstance(text, str) else json.dumps(doc))
    return path


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: json.dumps(d)[: len(json.dumps(d)) // 2], "broken JSON at line 1"),
        (lambda d: d["frames"][3]["q"].pop(), "frame 3 has 43 joint values, the robot 'justin' has 44 joints"),
        (lambda d: d["frames"][5]["q"].__setitem__(2, math.nan), "frame 5 (t = "),
        (lambda d: d.update(robot="kuka_twin"), "the trajectory's robot: unknown robot 'kuka_twin'"),
        (lambda d: d.update(robot="panda_dual"), "does not match robot 'panda_dual': unknown joints"),
        (lambda d: d["joint_names"].__setitem__(0, "shoulder_pan"), "does not match robot 'justin': unknown joints ['shoulder_pan']"),
        (lambda d: d.update(version=7), "version 7 is not supported"),
        (lambda d: d.pop("format") and None, "not a bimanual-trajectory file"),
        (lambda d: d.update(frames=[]), "has no frames"),
        (lambda d: d["frames"][4].update(t_s=-1.0), "frame 4 goes back in time"),
        (lambda d: d["frames"].__setitem__(2, [1, 2]), "frame 2 is not {'t_s': number, 'q': [...], ...}"),
        (lambda d: d["frames"][1]["objects"].update(cube_left=[0, 0]), "the pose of 'cube_left' is not 7 finite numbers"),
    ],
    ids=[
        "truncated",
        "joint-count",
        "nan",
        "unknown-robot",
        "another-robots-joints",
        "other-joints",
        "version",
        "not-ours",
        "empty",
        "time-back",
        "frame-type",
        "pose",
    ],
)
def test_broken_trajectory_is_one_clear_error(run_dir, tmp_path, capsys, change, message):
    path = _broken(run_dir, tmp_path, change)
    assert main(["view", str(path), "-o", str(tmp_path / "x.html")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and message in err[0], err
    assert not (tmp_path / "x.html").exists()


@pytest.mark.browser
def test_replay_in_headless_chromium(run_dir, tmp_path):
    _check_replay(run_dir, tmp_path, table_top=[0.68, 0.0, 0.766])


@pytest.mark.browser
def test_replay_of_the_dual_panda_in_headless_chromium(tmp_path_factory, tmp_path):
    """The second robot's replay: its own model drawn from its URDF primitives, no JS error."""
    d = tmp_path_factory.mktemp("panda")
    task = d / "two_cubes.task"  # ends with the cubes placed (not at home): the hands moved
    scene = (ROOT / "tasks/scenes/panda/cubes.yaml").as_posix()
    task.write_text(f'scene "{scene}"\nmove_both:\n    left: grab cube_l1\n    right: grab cube_r1\n'
                    "move_both:\n    left: place cube_l1 at l1\n    right: place cube_r1 at r1\n")  # fmt: skip
    r = subprocess.run(
        [sys.executable, "-m", "executor.cli", "run", str(task), "--seed", "1",
         "--trajectory", str(d / "t.json"), "--replay", str(d / "run.html")],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    _check_replay(d, tmp_path, table_top=[0.55, 0.0, 0.75])


def _check_replay(run_dir, tmp_path, table_top):
    exe = chromium_path()
    if exe is None:
        pytest.skip("no chromium on this machine (make test installs Debian's package where it can)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    from PIL import Image

    from robots.kinematics import Kinematics
    from robots.spec import load_robot

    doc = trajectory.load(run_dir / "t.json")
    spec = load_robot(doc["robot"])
    kin = Kinematics(spec)
    q0, q1 = np.array(doc["frames"][0]["q"]), np.array(doc["frames"][-1]["q"])
    moved = [side for side in spec.arms if np.linalg.norm(kin.tcp_pose(q0, side).translation - kin.tcp_pose(q1, side).translation) > 0.05]
    assert moved, "the task moves no hand"
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"])
        page = browser.new_page(viewport={"width": 1200, "height": 860})
        errors: list[str] = []
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto((run_dir / "run.html").as_uri())
        page.wait_for_function("window.bimanual && window.bimanual.ready", timeout=30000)
        project = lambda pt: page.evaluate("(p) => window.bimanual.project(p)", [float(v) for v in pt])  # noqa: E731

        page.evaluate("window.bimanual.setTime(0)")
        first_state = page.evaluate("window.bimanual.state()")
        page.screenshot(path=str(tmp_path / "t0.png"))
        page.evaluate("window.bimanual.setTime(window.bimanual.duration)")
        last_state = page.evaluate("window.bimanual.state()")
        page.screenshot(path=str(tmp_path / "end.png"))
        points = {
            "table": table_top,
            "torso": (kin.frame_pose(q0, spec.arm("left").mount).translation + kin.frame_pose(q0, spec.arm("right").mount).translation) / 2,
            **{f"{s}_hand_start": kin.tcp_pose(q0, s).translation for s in moved},
        }
        pixels = {k: project(v) for k, v in points.items()}
        js_errors = page.evaluate("window.__errors")
        browser.close()
    a = np.asarray(Image.open(tmp_path / "t0.png").convert("RGB"), dtype=int)
    b = np.asarray(Image.open(tmp_path / "end.png").convert("RGB"), dtype=int)

    def patch(img, xy, r=6):
        x, y = round(xy[0]), round(xy[1])
        return img[max(0, y - r) : y + r + 1, max(0, x - r) : x + r + 1]

    for name in ("table", "torso"):
        drawn = np.abs(patch(a, pixels[name]) - BACKGROUND).sum(axis=2) > 30
        assert drawn.mean() > 0.8, f"{name} is not drawn where it projects ({pixels[name]})"
    for side in moved:  # where a hand stood at the start, the picture changed
        diff = np.abs(patch(a, pixels[f"{side}_hand_start"], 10) - patch(b, pixels[f"{side}_hand_start"], 10)).sum(axis=2)
        assert (diff > 40).mean() > 0.2, f"the {side} hand did not move in the pictures"
    assert first_state["op"] and last_state["op"] and first_state["op"] != last_state["op"]
    assert first_state["strategy"] == doc["steps"][0]["strategy"] and last_state["strategy"] == doc["steps"][-1]["strategy"]
    assert errors == [] and js_errors == []


@pytest.mark.browser
def test_replay_shows_two_hands_on_one_object(tmp_path_factory, tmp_path):
    """The tray carried with both hands and the hand-over: what the overlay says each arm holds."""
    exe = chromium_path()
    if exe is None:
        pytest.skip("no chromium on this machine (make test installs Debian's package where it can)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    d = tmp_path_factory.mktemp("two_hands")
    pages = {}
    for name in ("tray", "handoff"):
        r = subprocess.run(
            [sys.executable, "-m", "executor.cli", "run", f"tasks/{name}.task", "--seed", "1",
             "--trajectory", str(d / f"{name}.json"), "--replay", str(d / f"{name}.html")],
            cwd=ROOT, capture_output=True, text=True, timeout=600,
        )  # fmt: skip
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
        pages[name] = trajectory.load(d / f"{name}.json")
    carry = next(s for s in pages["tray"]["steps"] if s["op"].startswith("place_both"))
    over = next(s for s in pages["handoff"]["steps"] if s["transfer_t_s"] is not None)
    seen = {}
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"])
        page = browser.new_page(viewport={"width": 1000, "height": 760})
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        for name, times in (
            ("tray", [(carry["t_start_s"] + carry["t_end_s"]) / 2]),
            ("handoff", [over["t_start_s"] + 0.2, over["t_end_s"] - 0.05]),
        ):
            page.goto((d / f"{name}.html").as_uri())
            page.wait_for_function("window.bimanual && window.bimanual.ready", timeout=30000)
            for t in times:
                seen[(name, t)] = page.evaluate(f"(() => {{ window.bimanual.setSimTime({t}); return window.bimanual.state(); }})()")
        js_errors = page.evaluate("window.__errors")
        browser.close()
    tray = seen[("tray", (carry["t_start_s"] + carry["t_end_s"]) / 2)]
    assert "holding tray_1 with both hands" in tray["arms"]["left"] and "holding tray_1 with both hands" in tray["arms"]["right"]
    before = seen[("handoff", over["t_start_s"] + 0.2)]
    after = seen[("handoff", over["t_end_s"] - 0.05)]
    assert "holding cube_r1" in before["arms"]["left"] and "hand-over at" in before["arms"]["left"]
    assert "holding cube_r1" in after["arms"]["right"] and "holding" not in after["arms"]["left"]
    assert errors == [] and js_errors == []


@pytest.mark.browser
def test_a_physics_replay_marks_where_something_went_wrong(tmp_path):
    """crossing_5_5 puts the right thumb into cube_right: physics pushes it as the hand leaves.
    The replay lists that push and draws a marker at the cube from the push's time on."""
    exe = chromium_path()
    if exe is None:
        pytest.skip("no chromium on this machine (make test installs Debian's package where it can)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    page_path = tmp_path / "run.html"
    r = subprocess.run([sys.executable, "-m", "executor.cli", "run", "tasks/crossing.task", "--seed", "1", "--sim", "physics",
                        "--replay", str(page_path)], cwd=ROOT, capture_output=True, text=True, timeout=600)  # fmt: skip
    assert r.returncode == 0, r.stderr
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"])
        page = browser.new_page(viewport={"width": 1200, "height": 860})
        page.goto(page_path.as_uri())
        page.wait_for_function("window.bimanual && window.bimanual.ready", timeout=30000)
        page.evaluate("window.bimanual.setTime(0)")
        before = page.evaluate("window.bimanual.marks()")
        listed = page.locator("#mark-list li").all_inner_texts()
        page.locator("#mark-list li").first.click()
        clicked = page.evaluate("window.bimanual.marks()")
        page.evaluate("window.bimanual.setTime(window.bimanual.duration)")
        after = page.evaluate("window.bimanual.marks()")
        js_errors = page.evaluate("window.__errors")
        browser.close()
    pushes = [m for m in after if m["kind"] == "push" and "cube_right" in m["text"]]
    assert pushes and all(m["visible"] for m in after) and not any(m["visible"] for m in before)
    assert clicked[0]["visible"] and any("cube_right pushed" in t for t in listed)
    assert js_errors == []
