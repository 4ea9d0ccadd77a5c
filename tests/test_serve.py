"""The script server (issue 9): the API in process (the framework's test client) and as a real
`bimanual serve` subprocess on a free loopback port; confinement to --root; bad input."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx
import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from executor.serve.api import create_app
from executor.serve.service import RobotService

ROOT = Path(__file__).resolve().parent.parent
TASKS = ROOT / "tasks"
GRAB = 'scene "scenes/crossing.yaml"\nstart crossing_5_5\n\nmove_both:\n    left: grab cube_left\n    right: grab cube_right\n'
PLACE = "move_both:\n    left: place cube_left at near_left\n    right: place cube_right at near_right\n"


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    service = RobotService(TASKS, "scenes/crossing.yaml", state=tmp_path_factory.mktemp("state"))
    with TestClient(create_app(service)) as c:
        c.service = service
        yield c
    service.close()


@contextlib.contextmanager
def _served(state: Path | None = None, scene: str | None = "scenes/crossing.yaml"):
    """A real `bimanual serve` subprocess on a free loopback port (its first line says which),
    its run history in ``state`` (default: a fresh folder)."""
    state = state or Path(tempfile.mkdtemp(prefix="bimanual-state-"))
    proc = subprocess.Popen(
        [sys.executable, "-m", "executor.cli", "serve", "--port", "0", "--state", str(state), *(["--scene", scene] if scene else [])],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip
    try:
        yield proc
    finally:
        with contextlib.suppress(ProcessLookupError):  # a test may have killed it
            os.killpg(proc.pid, signal.SIGINT)
        proc.wait(30)


def _cubes_22_run_at_step(client, k: int) -> str:
    """A run of the 22-cube task from the scene's start, once it has finished k steps: its id."""
    client.post("/api/world/reset", json={"scene": "scenes/cubes_22.yaml"})
    run_id = client.post("/api/runs", json={"script": (TASKS / "cubes_22.task").read_text(), "path": "cubes_22.task"}).json()["id"]
    t0 = time.time()
    while client.get(f"/api/runs/{run_id}").json()["step"] < k and time.time() - t0 < 120:
        time.sleep(0.05)
    return run_id


def _wait(client, run_id: str, timeout_s: float = 120) -> dict:
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        r = client.get(f"/api/runs/{run_id}").json()
        if r["state"] in ("succeeded", "failed", "cancelled"):
            return r
        time.sleep(0.1)
    raise AssertionError(f"run {run_id} did not finish")


def test_health_listings_world(client):
    assert client.get("/api/health").json() == {"ok": True, "robot": "justin", "version": "0.1.0"}
    assert "scenes/dlr_logo.yaml" in client.get("/api/scenes").json()["scenes"]
    assert "dlr_logo.task" in client.get("/api/tasks").json()["tasks"]
    w = client.post("/api/world/reset", json={"scene": "scenes/crossing.yaml"}).json()
    assert w["scene"] == "scenes/crossing.yaml" and w["held"] == {"left": None, "right": None} and "cube_left" in w["objects"]


def test_validate_is_the_cli_json(client, capsys):
    from executor.cli import main

    text = (TASKS / "crossing.task").read_text()
    api = client.post("/api/validate", json={"script": text, "path": "crossing.task"}).json()
    assert main(["validate", str(TASKS / "crossing.task"), "--json"]) == 0
    assert api == json.loads(capsys.readouterr().out)


def test_run_from_the_world_the_last_one_left_events_trajectory(client):
    client.post("/api/world/reset", json={"scene": "scenes/crossing.yaml"})
    r = client.post("/api/runs", json={"script": GRAB, "path": "grab.task"})
    assert r.status_code == 202
    first = _wait(client, r.json()["id"])
    assert first["state"] == "succeeded" and first["report"]["success"], first
    assert client.get("/api/world").json()["held"] == {"left": "cube_left", "right": "cube_right"}
    # the next run starts where the robot is: its hands still hold the cubes
    r = client.post("/api/runs", json={"script": 'scene "scenes/crossing.yaml"\n\n' + PLACE, "path": "place.task"})
    assert r.status_code == 202, r.json()
    second = _wait(client, r.json()["id"])
    assert second["state"] == "succeeded", second
    events = client.get(f"/api/runs/{second['id']}/events").text
    kinds = [line.split(": ", 1)[1] for line in events.splitlines() if line.startswith("event: ")]
    assert kinds[0] == "started" and kinds[-1] == "end" and {"step", "planned", "executing", "done"} <= set(kinds)
    doc = client.get(f"/api/runs/{second['id']}/trajectory").json()
    assert doc["format"] == "bimanual-trajectory" and doc["frames"] and doc["steps"][0]["strategy"]
    assert client.get("/api/world").json()["held"] == {"left": None, "right": None}


def test_invalid_script_is_422_and_never_queued(client):
    before = len(client.get("/api/runs").json()["runs"])
    r = client.post("/api/runs", json={"script": 'scene "scenes/crossing.yaml"\ngrab left cube_99\n', "path": "bad.task"})
    assert r.status_code == 422 and r.json()["errors"][0]["message"] == "unknown object 'cube_99'"
    assert len(client.get("/api/runs").json()["runs"]) == before


def test_cancel_mid_run_leaves_a_consistent_world(client):
    run_id = _cubes_22_run_at_step(client, 2)
    assert client.post(f"/api/runs/{run_id}/cancel").status_code == 200
    done = _wait(client, run_id)
    assert done["state"] == "cancelled" and done["report"]["cancelled"] is True
    steps = [s for s in done["report"]["steps"] if s["status"] == "ok"]  # the last one may have stopped between two motions
    assert 2 <= len(steps) < 23 and all(s["status"] in ("ok", "cancelled") for s in done["report"]["steps"])
    world = client.get("/api/world").json()
    placed = [s for s in steps if s["op"].startswith("place")]
    for s in placed:  # every finished place left its cube on the table, nothing is in a hand half-way
        for part in s["op"].split(" | "):
            name = part.split()[2]
            assert world["objects"][name]["position"][2] == pytest.approx(0.766, abs=0.003)


def test_operations(client):
    client.post("/api/world/reset", json={"scene": "scenes/cubes_22.yaml"})
    r = client.post("/api/operations", json={"op": "move", "arm": "left", "to": "table_4_1"})
    assert r.status_code in (202, 422), r.json()
    assert client.post("/api/operations", json={"op": "open", "arm": "left"}).status_code == 202
    r = client.post("/api/operations", json={"op": "home"})
    assert r.status_code == 202
    assert _wait(client, r.json()["id"])["state"] == "succeeded"
    assert client.post("/api/operations", json={"op": "move", "arm": "left"}).status_code == 400  # no 'to'


@pytest.mark.parametrize(
    "script, message",
    [
        ('scene "/etc/passwd"\n', "leaves the server's root"),
        ('scene "../../../etc/hosts.yaml"\n', "leaves the server's root"),
        ('scene "scenes/crossing.yaml"\ninclude "../../x.task"\n', "leaves the server's root"),
    ],
)
def test_scripts_stay_inside_the_root(client, script, message):
    v = client.post("/api/validate", json={"script": script, "path": "x.task"}).json()
    assert not v["valid"] and message in v["errors"][0]["message"]


def test_symlink_out_of_the_root_is_refused(tmp_path):
    root = tmp_path / "root"
    (root / "scenes").mkdir(parents=True)
    (root / "scenes" / "out.yaml").symlink_to(TASKS / "scenes" / "crossing.yaml")
    service = RobotService(root, state=tmp_path / "state")
    try:
        v = service.validate('scene "scenes/out.yaml"\nhome\n', "t.task").to_json()
        assert not v["valid"] and "leaves the server's root" in v["errors"][0]["message"]
    finally:
        service.close()


@pytest.mark.parametrize(
    "method, url, body, status, message",
    [
        ("post", "/api/validate", b"{not json", 400, "not valid JSON"),
        ("post", "/api/validate", b'{"script": "\xff\xfe"}', 400, "not valid JSON"),
        ("post", "/api/validate", json.dumps({"script": "x", "bogus": 1}).encode(), 422, "bogus: Extra inputs are not permitted"),
        ("post", "/api/validate", json.dumps({"script": 5}).encode(), 422, "script: Input should be a valid string"),
        ("post", "/api/runs", json.dumps({"script": "x", "seed": "one"}).encode(), 422, "seed:"),
        ("post", "/api/runs", json.dumps({"script": "x", "path": "/abs.task"}).encode(), 400, "must be relative"),
        ("post", "/api/runs", json.dumps({"script": "x", "path": "../up.task"}).encode(), 400, "leaves the server's root"),
        ("post", "/api/validate", json.dumps({"script": "x" * 1_100_000}).encode(), 413, "over 1,000,000 bytes"),
        ("get", "/api/runs/nope", None, 404, "no run 'nope'"),
        ("post", "/api/runs/nope/cancel", None, 404, "no run 'nope'"),
        ("post", "/api/operations", json.dumps({"op": "dance"}).encode(), 422, "op:"),
    ],
)
def test_bad_input_is_one_line_4xx(client, method, url, body, status, message):
    r = (
        getattr(client, method)(url, content=body, headers={"Content-Type": "application/json"})
        if body is not None
        else getattr(client, method)(url)
    )
    assert r.status_code == status, r.text
    assert message in r.json()["error"] and "\n" not in r.json()["error"]
    assert client.get("/api/health").json()["ok"]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    url=st.sampled_from(["/api/validate", "/api/runs", "/api/operations", "/api/world/reset"]),
    body=st.recursive(
        st.none() | st.booleans() | st.integers() | st.text(max_size=20),
        lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=8), c, max_size=4),
        max_leaves=8,
    ),
)
def test_random_json_never_breaks_the_server(client, url, body):
    r = client.post(url, json=body)
    assert r.status_code < 500, r.text
    if r.status_code >= 400:
        assert r.json()["error"]
    assert client.get("/api/health").status_code == 200


@pytest.mark.slow
def test_a_real_server_subprocess(tmp_path):
    with _served() as proc:
        line = proc.stdout.readline()
        assert line.startswith("bimanual serve: http://127.0.0.1:"), line + proc.stderr.read()
        base = line.split()[2].rstrip("/")
        with httpx.Client(base_url=base, timeout=30) as c:
            assert c.get("/api/health").json()["ok"]
            assert "bimanual" in c.get("/").text and "BimanualViewer" in c.get("/").text
            r = c.post("/api/runs", json={"script": GRAB, "path": "grab.task"})
            assert r.status_code == 202
            run_id = r.json()["id"]
            with c.stream("GET", f"/api/runs/{run_id}/events") as s:  # the live stream, to its end
                kinds = [ln.split(": ", 1)[1] for ln in s.iter_lines() if ln.startswith("event: ")]
            assert kinds[-1] == "end" and "done" in kinds
            assert c.get(f"/api/runs/{run_id}").json()["state"] == "succeeded"
            assert c.get("/api/world").json()["held"] == {"left": "cube_left", "right": "cube_right"}
            v = c.post("/api/validate", json={"script": (TASKS / "crossing.task").read_text(), "path": "crossing.task"}).json()
            assert v["valid"] and len(v["steps"]) == 3
            assert c.post("/api/world/reset", json={"scene": "scenes/cubes_22.yaml"}).json()["scene"] == "scenes/cubes_22.yaml"
            op = c.post("/api/operations", json={"op": "open", "arm": "left"})
            assert op.status_code == 202
            long = c.post("/api/runs", json={"script": (TASKS / "cubes_22.task").read_text(), "path": "cubes_22.task"}).json()["id"]
            t0 = time.time()
            while c.get(f"/api/runs/{long}").json()["step"] < 1 and time.time() - t0 < 120:
                time.sleep(0.05)
            c.post(f"/api/runs/{long}/cancel")
            while c.get(f"/api/runs/{long}").json()["state"] not in ("cancelled", "failed", "succeeded") and time.time() - t0 < 180:
                time.sleep(0.1)
            assert c.get(f"/api/runs/{long}").json()["state"] == "cancelled"
            assert c.get(f"/api/runs/{op.json()['id']}").json()["state"] == "succeeded"
            for bad in (b"{", b'{"script": 1}', b'{"script": "x", "extra": 1}'):
                r = c.post("/api/validate", content=bad, headers={"Content-Type": "application/json"})
                assert 400 <= r.status_code < 500 and r.json()["error"]
            assert c.get("/api/runs/nope").status_code == 404
            assert c.get("/api/health").json()["ok"]


@pytest.mark.browser
def test_command_page_in_headless_chromium():
    """Type a script with a mistake: the diagnostic shows at its line; fix it, run it: the step
    table fills and the 3-D view changes; no JavaScript error."""
    from test_view import chromium_path

    exe = chromium_path()
    if exe is None:
        pytest.skip("no chromium on this machine (make test installs Debian's package where it can)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    with _served() as proc:
        base = proc.stdout.readline().split()[2]
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(
                executable_path=exe, args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
            )
            page = browser.new_page(viewport={"width": 1300, "height": 950})
            errors: list[str] = []
            # an invalid script's validation is a 422 (issue 20.9), which Chromium logs as a failed resource: not a page error
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" and "status of 422" not in m.text else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(base + "?task=crossing.task")  # /?task= opens a script under the root
            page.wait_for_function("window.commandPageReady === true", timeout=30000)
            page.wait_for_function("document.getElementById('script').value.includes('scenes/crossing.yaml')", timeout=30000)
            page.fill("#path", "mine.task")
            page.fill("#script", GRAB.replace("grab cube_right", "grab cube_rihgt"))
            page.dispatch_event("#script", "input")
            page.wait_for_selector("#diagnostics li.error", timeout=30000)
            diag = page.inner_text("#diagnostics li.error")
            assert diag.startswith("6:17: error: unknown object 'cube_rihgt'"), diag
            assert page.inner_text("#gutter .bad") == "6"  # the line is marked where the mistake is
            before = page.screenshot(clip={"x": 700, "y": 80, "width": 560, "height": 330})
            page.fill("#script", GRAB + PLACE)
            page.dispatch_event("#script", "input")
            page.wait_for_function("document.getElementById('status').textContent.startsWith('valid')", timeout=30000)
            page.click("#run")
            page.wait_for_function("document.querySelectorAll('#steps tr').length >= 2 && "
                                   "[...document.querySelectorAll('#steps tr')].every(r => r.textContent.includes('ok'))", timeout=120000)  # fmt: skip
            page.wait_for_function("!window.commandPage.playing && window.commandPage.frames.length > 0", timeout=60000)
            after = page.screenshot(clip={"x": 700, "y": 80, "width": 560, "height": 330})
            assert page.evaluate("window.__errors") == []
            run_id = page.evaluate("window.commandPage.run")
            other = browser.new_page()  # /?follow=ID: another page follows the same run (here: replays its events)
            other.goto(f"{base}?follow={run_id}")
            other.wait_for_function("document.querySelectorAll('#steps tr').length >= 2", timeout=60000)
            page.click("#goal-box summary")  # issue 23: a goal planned into the editor, then validated there
            page.fill("#goal", "scene: scenes/crossing.yaml\nfill:\n  - {slots: [near_left, near_right], objects: '*'}\n")
            page.click("#plan-goal")
            page.wait_for_function("document.getElementById('script').value.startsWith('# Written by')", timeout=60000)
            page.wait_for_function("document.getElementById('status').textContent.startsWith('valid')", timeout=30000)
            assert "predicted motion" in page.inner_text("#goal-status")
            browser.close()
        assert before != after  # the 3-D view changed: the arms moved the cubes
        assert errors == [], errors


def test_a_run_that_dies_leaves_the_server_able_to_take_the_next(client):
    run_id = _cubes_22_run_at_step(client, 1)
    started = client.service.pool.started
    client.service._running[run_id].proc.kill()  # the run process (simulator, planners' manager) is gone
    dead = _wait(client, run_id)
    assert dead["state"] == "failed" and "the run process died" in dead["report"]["notes"][0]
    r = client.post("/api/runs", json={"script": GRAB, "path": "grab.task", "reset": True})
    assert _wait(client, r.json()["id"])["state"] == "succeeded"
    assert client.service.pool.started == started + 1  # 20.13: replaced, once


@pytest.mark.slow
def test_fifty_event_clients_do_not_stop_the_run():
    import threading

    with _served() as proc:
        base = proc.stdout.readline().split()[2].rstrip("/")
        with httpx.Client(base_url=base, timeout=60) as c:
            run_id = c.post("/api/runs", json={"script": GRAB + PLACE, "path": "mine.task"}).json()["id"]
        ends: list[bool] = []

        def listen(k: int) -> None:
            with httpx.Client(base_url=base, timeout=120) as c, c.stream("GET", f"/api/runs/{run_id}/events") as s:
                for n, ln in enumerate(s.iter_lines()):
                    if k % 2 and n > 3:
                        return  # half of them hang up early
                    if ln == "event: end":
                        ends.append(True)
                        return

        threads = [threading.Thread(target=listen, args=(k,)) for k in range(50)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(180)
        with httpx.Client(base_url=base, timeout=60) as c:
            assert c.get(f"/api/runs/{run_id}").json()["state"] == "succeeded"
            assert c.get("/api/health").json()["ok"]
        assert len(ends) == 25  # every client that stayed saw the end


def test_a_non_loopback_host_is_warned_about():
    # an address this machine does not have: the warning comes first, then the bind fails (no traffic at all)
    r = subprocess.run([sys.executable, "-m", "executor.cli", "serve", "--host", "192.0.2.1", "--port", "1"],
                       cwd=ROOT, capture_output=True, text=True, timeout=60)  # fmt: skip
    assert "warning: serving on 192.0.2.1" in r.stderr
    assert r.returncode == 2 and "cannot listen on 192.0.2.1:1" in r.stderr and "Traceback" not in r.stderr


def test_validate_from_the_current_world(client):
    client.post("/api/world/reset", json={"scene": "scenes/crossing.yaml"})
    r = client.post("/api/runs", json={"script": GRAB, "path": "grab.task"})
    assert _wait(client, r.json()["id"])["state"] == "succeeded"
    place = 'scene "scenes/crossing.yaml"\n\n' + PLACE
    from_start = client.post("/api/validate", json={"script": place, "path": "p.task"}).json()
    from_world = client.post("/api/validate", json={"script": place, "path": "p.task", "from_world": True}).json()
    assert not from_start["valid"] and "does not hold cube_left" in from_start["errors"][0]["message"]
    assert from_world["valid"], from_world["errors"]


def test_a_planner_worker_killed_during_a_served_run_is_restarted(client):
    run_id = _cubes_22_run_at_step(client, 2)
    run_pid = client.service._running[run_id].proc.pid
    children = Path(f"/proc/{run_pid}/task/{run_pid}/children").read_text().split()  # the run process's planner workers
    assert len(children) >= 2, children
    os.kill(int(children[0]), signal.SIGKILL)
    done = _wait(client, run_id)
    assert done["state"] == "succeeded", done["report"].get("notes")
    assert done["report"]["totals"]["worker_restarts"] >= 1


def test_a_run_in_physics(client):
    """``"sim": "physics"``: the run goes through MuJoCo; its report says what physics measured,
    and the robot's world afterwards is the measured one."""
    client.post("/api/world/reset", json={"scene": "scenes/crossing.yaml"})
    r = client.post("/api/runs", json={"script": GRAB, "path": "grab.task", "sim": "physics"})
    assert r.status_code == 202 and r.json()["sim"] == "physics"
    done = _wait(client, r.json()["id"], timeout_s=240)
    assert done["state"] == "succeeded", done["report"]["steps"][-1]["message"]
    physics = done["report"]["physics"]
    assert physics["compensate"] and physics["physical_s"] > 0
    assert done["report"]["steps"][0]["physics"]["tcp_error"]["left"]["max_mm"] < 20.0
    assert client.get("/api/world").json()["held"] == {"left": "cube_left", "right": "cube_right"}  # measured: the hands hold them
    assert client.post("/api/runs", json={"script": GRAB, "path": "grab.task", "sim": "mujoco"}).status_code == 422


def test_plan_task_returns_a_script_that_validates(client):
    goal = "scene: scenes/crossing.yaml\nfill:\n  - {slots: [near_left, near_right], objects: '*'}\n"
    r = client.post("/api/plan-task", json={"goal": goal, "path": "goal.yaml", "out": "planned.task"})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["script"].startswith("# Written by `bimanual plan-task") and body["steps"] >= 2
    v = client.post("/api/validate", json={"script": body["script"], "path": "planned.task"})
    assert v.status_code == 200, v.text


def test_plan_task_brings_an_object_across_the_way_asked(client):
    """An object that must change sides: the model's choice, or the way the request forces (issue 23)."""
    goal = "scene: scenes/dlr_logo.yaml\nplace:\n  cube_3: {at: [0.60, -0.35, 0.766, 0]}\n"
    auto = client.post("/api/plan-task", json={"goal": goal}).json()
    assert auto["relays"] == [{"object": "cube_3", "how": "handover", "from": "left", "to": "right", "target": "(0.6, -0.35, 0.766, 0)"}]
    down = client.post("/api/plan-task", json={"goal": goal, "relay": "put-down"})
    assert down.status_code == 200 and down.json()["relays"][0]["how"] == "put-down" and "place left cube_3 at (" in down.json()["script"]
    assert client.post("/api/plan-task", json={"goal": goal, "relay": "crossing"}).status_code == 422  # no arm reaches both
    bad = client.post("/api/plan-task", json={"goal": goal, "relay": "teleport"})
    assert bad.status_code == 422 and "relay" in bad.text


def test_plan_task_refuses_a_goal_it_cannot_reach_and_a_scene_outside_the_root(client):
    r = client.post("/api/plan-task", json={"goal": "scene: scenes/crossing.yaml\nplace:\n  cube_99: x\n"})
    assert r.status_code == 422 and "unknown object 'cube_99'" in r.json()["error"]
    r = client.post("/api/plan-task", json={"goal": "scene: ../../etc/x.yaml\nfill: []\n"})
    assert r.status_code == 422 and "leaves the server's root" in r.json()["error"]
    r = client.post("/api/plan-task", json={"goal": "x: 1\n", "path": "../goal.yaml"})
    assert r.status_code == 400 and "leaves the server's root" in r.json()["error"]
