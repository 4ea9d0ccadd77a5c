"""Issue 20.10-20.14: the server never answers 500, reports the current world, keeps its
history on disk and survives a restart; its run process is kept warm and replaced."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import httpx
import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_serve import GRAB, TASKS, _served, _wait

from executor.serve.api import create_app
from executor.serve.service import RobotService

ROOT = Path(__file__).resolve().parent.parent
LIFT = 'scene "scenes/handoff.yaml"\nstart crossing_5_5\ngrab left cube_l1\nmove left to (0.40, 0.60, 0.95)\n'


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    service = RobotService(TASKS, "scenes/crossing.yaml", state=tmp_path_factory.mktemp("state"))
    with TestClient(create_app(service), raise_server_exceptions=False) as c:
        c.service = service
        yield c
    service.close()


@pytest.mark.parametrize(
    "method, url, body, status",
    [
        ("get", "/api/file?path=a%00.task", None, 400),
        ("get", "/api/model?scene=a%00.yaml", None, 400),
        ("get", "/api/model?scene=missing.yaml", None, 404),
        ("get", "/api/model?scene=../tests/scenes_bad/nan.yaml", None, 400),
        ("post", "/api/world/reset", {"scene": "missing.yaml"}, 404),
        ("post", "/api/world/reset", {"scene": "a\x00.yaml"}, 400),
        ("post", "/api/validate", {"script": 'scene "a\x00.yaml"\n', "path": "x.task"}, 422),
        ("post", "/api/validate", {"script": 'scene "scenes/crossing.yaml"\ninclude "a\x00.task"\n', "path": "x.task"}, 422),
        ("post", "/api/validate", {"script": "x", "path": "a\x00.task"}, 400),
        ("post", "/api/runs", {"script": "x", "path": "a\x00.task"}, 400),
        ("post", "/api/runs", {"script": 'scene "scenes/\x00"\nhome\n', "path": "x.task"}, 422),
    ],
)
def test_nul_bytes_and_missing_scenes_are_4xx(client, method, url, body, status):
    """20.10: each of these was a 500."""
    r = getattr(client, method)(url, json=body) if body is not None else getattr(client, method)(url)
    assert r.status_code == status, r.text
    assert r.json().get("error") or r.json().get("errors"), r.text


def test_a_broken_scene_is_422_with_its_problem(tmp_path):
    root = tmp_path / "root"
    (root / "scenes").mkdir(parents=True)
    (root / "scenes" / "nan.yaml").write_text((ROOT / "tests/scenes_bad/nan.yaml").read_text())
    service = RobotService(root, state=tmp_path / "state")
    try:
        with TestClient(create_app(service), raise_server_exceptions=False) as c:
            for r in (c.post("/api/world/reset", json={"scene": "scenes/nan.yaml"}), c.get("/api/model?scene=scenes/nan.yaml")):
                assert r.status_code == 422 and "nan.yaml" in r.json()["error"], r.text
    finally:
        service.close()


HOSTILE = st.one_of(
    st.sampled_from(["", "\x00", "a\x00.task", "../../etc/passwd", "/etc/hosts.yaml", "scenes/crossing.yaml", "scenes/\x00.yaml",
                     "crossing.task", "left", "right", "ready", "home", "move", "x" * 5000, "\ud7ff", "🤖", "\\x00", "%00", "\n\n"]),
    st.text(max_size=40),
    st.integers(),
    st.floats(allow_nan=False, allow_infinity=False),  # JSON has neither
    st.booleans(),
    st.none(),
    st.lists(st.text(max_size=5), max_size=3),
)  # fmt: skip
SCRIPTS = st.one_of(HOSTILE, st.sampled_from([
    'scene "a\x00.yaml"\n', 'scene "scenes/crossing.yaml"\ninclude "/etc/passwd"\n', 'scene "scenes/crossing.yaml"\nrobot panda_dual\n',
    'scene "scenes/crossing.yaml"\nstart nowhere\nhome\n', 'scene "../robots/justin/profile.yaml"\n', "\x00" * 10,
]))  # fmt: skip
FIELDS = {
    "/api/validate": {"script": SCRIPTS, "path": HOSTILE, "from_world": HOSTILE},
    "/api/runs": {"script": SCRIPTS, "path": HOSTILE, "seed": HOSTILE, "strategy": HOSTILE, "reset": HOSTILE},
    "/api/operations": {"op": HOSTILE, "arm": HOSTILE, "to": HOSTILE},
    "/api/world/reset": {"scene": HOSTILE},
}
QUERIES = {"/api/file": "path", "/api/model": "scene", "/api/runs/r1/trajectory": "since", "/api/runs/r1": "x"}


def _body(url: str):
    fields = FIELDS[url]
    return st.fixed_dictionaries({}, optional={k: v for k, v in fields.items()}) | st.dictionaries(
        st.sampled_from([*fields, "bogus"]), HOSTILE
    )


@pytest.mark.slow
@pytest.mark.parametrize("url", list(FIELDS))
def test_hostile_bodies_with_the_real_field_names_never_500(client, url):
    """20.10: >= 1,000 examples per endpoint, the real field names, hostile values."""

    @settings(max_examples=1000, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
    @given(body=_body(url))
    def check(body):
        r = client.post(url, json=body)
        assert r.status_code < 500, (body, r.text)
        if r.status_code >= 400:
            assert r.json().get("error"), r.text

    check()
    assert client.get("/api/health").status_code == 200


@pytest.mark.slow
@pytest.mark.parametrize("url", list(QUERIES))
def test_hostile_query_strings_never_500(client, url):
    @settings(max_examples=1000, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
    @given(value=st.text(max_size=60), extra=st.dictionaries(st.text(max_size=8), st.text(max_size=20), max_size=2))
    def check(value, extra):
        r = client.get(url, params={QUERIES[url]: value, **extra})
        assert r.status_code < 500, (value, r.text)

    check()


def test_a_scenes_robot_profile_outside_the_root_is_refused(tmp_path):
    """20.11: a scene inside the root may not make the server read a profile outside it."""
    root = tmp_path / "root"
    (root / "scenes").mkdir(parents=True)
    text = (TASKS / "scenes/crossing.yaml").read_text().replace("robot: justin", f"robot: {ROOT / 'robots/justin/profile.yaml'}")
    (root / "scenes" / "out.yaml").write_text(text)
    service = RobotService(root, state=tmp_path / "state")
    try:
        with TestClient(create_app(service), raise_server_exceptions=False) as c:
            r = c.post("/api/world/reset", json={"scene": "scenes/out.yaml"})
            assert r.status_code == 400 and "leaves the server's root" in r.json()["error"], r.text
            r = c.post("/api/validate", json={"script": 'scene "scenes/out.yaml"\nhome\n', "path": "x.task"})
            assert r.status_code == 422 and "leaves the server's root" in r.json()["errors"][0]["message"], r.text
    finally:
        service.close()


def test_the_world_reported_is_the_current_one(client):
    """20.12: a held object where the hand has it; `objects on SUPPORT` from the world; the world's robot."""
    client.post("/api/world/reset", json={"scene": "scenes/handoff.yaml"})
    start = client.get("/api/world").json()["objects"]["cube_l1"]["position"]
    assert _wait(client, client.post("/api/runs", json={"script": LIFT, "path": "lift.task"}).json()["id"])["state"] == "succeeded"
    world = client.get("/api/world").json()
    assert world["held"]["left"] == "cube_l1" and world["robot"] == "justin"
    held = world["objects"]["cube_l1"]["position"]
    assert held[2] > start[2] + 0.05, (start, held)  # lifted with the hand, not where it was grabbed
    listing = 'scene "scenes/handoff.yaml"\nfor c in objects on side_table_left:\n    grab right c\n'
    v = client.post("/api/validate", json={"script": listing, "path": "l.task", "from_world": True}).json()
    ops = " ".join(s["op"] for s in v["steps"])
    assert "cube_l2" in ops and "cube_l1" not in ops, ops  # cube_l1 is in the hand, not on the side table
    client.post("/api/world/reset", json={"scene": "scenes/panda/crossing.yaml"})
    assert client.get("/api/health").json()["robot"] == "panda_dual"
    client.post("/api/world/reset", json={"scene": "scenes/crossing.yaml"})
    assert client.get("/api/health").json()["robot"] == "justin"


def test_the_warm_run_process_serves_one_run_after_another(client):
    """20.13: no process per run: the warm one is reused."""
    client.post("/api/world/reset", json={"scene": "scenes/crossing.yaml"})
    started = client.service.pool.started
    for _ in range(3):
        assert (
            _wait(client, client.post("/api/runs", json={"script": GRAB, "path": "g.task", "reset": True}).json()["id"])["state"]
            == "succeeded"
        )
    assert client.service.pool.started == started


def test_finished_runs_leave_memory_and_are_read_from_disk(client):
    """20.14: a finished run's events, frames and report are on disk, not in the server's memory."""
    rec_id = client.post("/api/runs", json={"script": GRAB, "path": "g.task", "reset": True}).json()["id"]
    done = _wait(client, rec_id)
    rec = client.service.get(rec_id)
    t0 = time.time()  # the state says "succeeded" a moment before the run is written and leaves memory
    while not rec.stored and time.time() - t0 < 10:
        time.sleep(0.01)
    assert rec.stored and rec.events == [] and rec.frames == [] and rec.report is None and rec.script == ""
    folder = client.service.store.folder(rec_id)
    assert {p.name for p in folder.iterdir()} >= {"record.json", "events.json", "report.json", "trajectory.json"}
    assert done["report"]["success"] and client.get(f"/api/runs/{rec_id}/trajectory").json()["frames"]
    with client.stream("GET", f"/api/runs/{rec_id}/events") as s:
        kinds = [ln.split(": ", 1)[1] for ln in s.iter_lines() if ln.startswith("event: ")]
    assert kinds[0] == "started" and "planned" in kinds and kinds[-1] == "end"


def test_a_restarted_server_lists_every_earlier_run(tmp_path):
    """20.14: kill the server mid-run; the next one lists the finished run with its report and
    trajectory, the run it was executing as failed with that reason, and goes on from the world."""
    state = tmp_path / "state"
    with _served(state) as proc:
        base = proc.stdout.readline().split()[2].rstrip("/")
        with httpx.Client(base_url=base, timeout=120) as c:
            first = c.post("/api/runs", json={"script": GRAB, "path": "g.task", "reset": True}).json()["id"]
            assert _wait(c, first)["state"] == "succeeded"
            long = c.post(
                "/api/runs", json={"script": (TASKS / "cubes_22.task").read_text(), "path": "cubes_22.task", "reset": True}
            ).json()["id"]
            t0 = time.time()
            while c.get(f"/api/runs/{long}").json()["step"] < 1 and time.time() - t0 < 120:
                time.sleep(0.05)
            queued = c.post("/api/runs", json={"script": GRAB, "path": "g.task", "reset": True}).json()["id"]
        os.killpg(proc.pid, signal.SIGKILL)  # the whole server, its run process and workers: no clean shutdown
        proc.wait(30)
    with _served(state, scene=None) as proc:
        base = proc.stdout.readline().split()[2].rstrip("/")
        with httpx.Client(base_url=base, timeout=60) as c:
            runs = {r["id"]: r["state"] for r in c.get("/api/runs").json()["runs"]}
            assert runs == {first: "succeeded", long: "failed", queued: "failed"}, runs
            assert c.get(f"/api/runs/{first}").json()["report"]["success"]
            assert c.get(f"/api/runs/{first}/trajectory").json()["frames"]
            assert "while this run was executing" in c.get(f"/api/runs/{long}").json()["report"]["notes"][0]
            assert "before this run started" in c.get(f"/api/runs/{queued}").json()["report"]["notes"][0]
            world = c.get("/api/world").json()
            assert world["scene"] == "scenes/crossing.yaml" and world["held"] == {"left": "cube_left", "right": "cube_right"}
            nxt = c.post("/api/runs", json={"script": GRAB, "path": "g.task", "reset": True}).json()["id"]
            assert nxt not in runs and _wait(c, nxt)["state"] == "succeeded"
