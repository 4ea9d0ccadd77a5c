"""The HTTP API of `bimanual serve` (FastAPI): the contract other programs rely on.

Every error is a 4xx with one JSON line ``{"error": "..."}`` (a script that does not
validate: 422 with the validator's ``errors`` list); the server keeps serving. Blocking
work (validation, the run itself) never runs on the event loop, so `/api/health` answers
while a run executes.
"""

from __future__ import annotations

import asyncio
import json
import time
from pathlib import Path
from typing import Literal

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, Response, StreamingResponse
from pydantic import BaseModel, ConfigDict, Field
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException as StarletteHTTPException

from executor.serve.service import Conflict, InvalidScript, RobotService
from robots.errors import InputFileError
from robots.spec import DEFAULT_ROBOT

MAX_BODY_BYTES = 1_000_000
VERSION = "0.1.0"
PAGE = Path(__file__).resolve().parent / "page.html"


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class ValidateBody(_Body):
    script: str = Field(max_length=MAX_BODY_BYTES)
    path: str = "script.task"
    from_world: bool = False  # validate from the robot's current world, as a run would start (default: the script's start)


class RunBody(_Body):
    script: str = Field(max_length=MAX_BODY_BYTES)
    path: str = "script.task"
    seed: int = 1
    strategy: Literal["auto", "parallel", "joint", "sequential"] = "auto"
    reset: bool = False
    sim: Literal["kinematic", "physics"] = "kinematic"  # physics: MuJoCo (the robot sags, hands hold by friction)


class PlanTaskBody(_Body):
    goal: str = Field(max_length=MAX_BODY_BYTES)  # the goal file's text (YAML)
    path: str = "goal.yaml"  # where it stands, relative to the root (its scene is relative to it)
    out: str = "planned.task"  # where the script would stand (its scene line is relative to it)
    relay: Literal["auto", "crossing", "handover", "put-down"] = "auto"  # how an object that must change sides gets there


class OperationBody(_Body):
    op: Literal["move", "home", "open", "close"]
    arm: Literal["left", "right"] | None = None
    to: str | None = None


class ResetBody(_Body):
    scene: str | None = None


def _error(status: int, message: str, **extra) -> JSONResponse:
    return JSONResponse({"error": message, **extra}, status_code=status)


class _LimitBody:
    """ASGI middleware: a request body over MAX_BODY_BYTES is a 413, read no further."""

    def __init__(self, app) -> None:
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        length = dict(scope.get("headers") or []).get(b"content-length")
        if length is not None and length.isdigit() and int(length) > MAX_BODY_BYTES:
            return await _error(413, f"request body over {MAX_BODY_BYTES:,} bytes")(scope, receive, send)
        seen = 0

        async def counted():
            nonlocal seen
            msg = await receive()
            if msg["type"] == "http.request":
                seen += len(msg.get("body", b""))
                if seen > MAX_BODY_BYTES:
                    raise _TooLarge()
            return msg

        try:
            await self.app(scope, counted, send)
        except _TooLarge:
            await _error(413, f"request body over {MAX_BODY_BYTES:,} bytes")(scope, receive, send)


class _TooLarge(Exception):
    pass


def create_app(service: RobotService, robot: str = DEFAULT_ROBOT) -> FastAPI:
    app = FastAPI(title="bimanual script server", version=VERSION, description=__doc__)
    app.add_middleware(_LimitBody)
    _errors(app)
    _pages(app, service, robot)
    _runs(app, service)
    _streams(app, service)
    _world(app, service)
    return app


def _errors(app: FastAPI) -> None:
    """Every error a 4xx with one JSON line (issue 20.10: never a 500 for bad input)."""

    @app.exception_handler(RequestValidationError)
    async def bad_request(request: Request, exc: RequestValidationError):
        err = exc.errors()[0] if exc.errors() else {"loc": (), "msg": "invalid request"}
        if err.get("type") == "json_invalid":
            return _error(400, "the body is not valid JSON (UTF-8 text)")
        where = ".".join(str(x) for x in err.get("loc", ()) if x not in ("body", "query", "path"))
        msg = err.get("msg", "invalid request")
        return _error(422, f"{where}: {msg}" if where else msg)

    @app.exception_handler(StarletteHTTPException)
    async def http_error(request: Request, exc: StarletteHTTPException):
        detail = str(exc.detail)
        if "parsing the body" in detail:
            detail = "the body is not valid JSON (UTF-8 text)"
        return _error(exc.status_code, detail if exc.status_code != 404 else f"no such endpoint: {request.method} {request.url.path}")

    @app.exception_handler(Conflict)
    async def conflict(request: Request, exc: Conflict):
        return _error(409 if "run is executing" in str(exc) or "no world" in str(exc) else 400, str(exc))

    @app.exception_handler(InputFileError)
    async def bad_file(request: Request, exc: InputFileError):  # a scene (or its robot) that does not load
        missing = [p for p in exc.problems if "not found" in str(p) or "No such file" in str(p)]
        return _error(404 if missing else 422, "; ".join(map(str, exc.problems)) or str(exc))

    @app.exception_handler(KeyError)
    async def unknown(request: Request, exc: KeyError):
        return _error(404, f"no run {exc.args[0]!r}")

    @app.exception_handler(InvalidScript)
    async def invalid(request: Request, exc: InvalidScript):
        body = exc.validation.to_json()
        return JSONResponse(
            {"error": "the script is invalid; nothing was queued", "valid": False, "errors": body["errors"]}, status_code=422
        )


def _pages(app: FastAPI, service: RobotService, robot: str) -> None:
    """The command page, health, the listings and a task's text."""

    @app.get("/", response_class=HTMLResponse, include_in_schema=False)
    async def page():
        return HTMLResponse(_page_html())

    @app.get("/favicon.ico", include_in_schema=False)
    async def favicon():
        return Response(status_code=204)

    @app.get("/api/health")
    async def health():
        return {"ok": True, "robot": service.robot or robot, "version": VERSION}  # the current world's robot

    @app.get("/api/scenes")
    async def scenes():
        return {"root": str(service.root), "scenes": service.listing(".yaml")}

    @app.get("/api/tasks")
    async def tasks():
        return {"root": str(service.root), "tasks": service.listing(".task")}

    @app.get("/api/file")
    async def file(path: str):
        """The text of a task script under the root (the page's 'open')."""
        from robots.textio import TextFileError, read_text

        full = service.inside(path, ".task")
        try:
            return {"path": path, "text": read_text(full)}
        except (OSError, TextFileError) as exc:
            return _error(404, f"{path}: {getattr(exc, 'strerror', None) or exc}")


def _runs(app: FastAPI, service: RobotService) -> None:
    """Validation, runs, their events and trajectories."""

    @app.post("/api/validate")
    async def validate(body: ValidateBody):
        v = await run_in_threadpool(service.validate, body.script, body.path, body.from_world)
        body = v.to_json()
        if v.valid:
            return body
        n = len(body["errors"]) + len(body.get("problems", []))
        return JSONResponse({"error": f"the script is invalid ({n} error{'s' if n != 1 else ''})", **body}, status_code=422)

    @app.post("/api/plan-task")
    async def plan(body: PlanTaskBody):
        from executor.taskplan.goal import GoalError

        try:
            return await run_in_threadpool(service.plan_task, body.goal, body.path, body.out, body.relay)
        except GoalError as exc:
            return _error(422, str(exc))

    @app.post("/api/runs", status_code=202)
    async def submit(body: RunBody):
        rec = await run_in_threadpool(service.submit, body.script, body.path, body.seed, body.strategy, body.reset, body.sim)
        return {"id": rec.id, "state": rec.state, "steps": rec.steps, "sim": rec.sim}

    @app.get("/api/runs")
    async def runs():
        return {"runs": [r.summary() | {"report": None} for r in list(service.runs.values())]}

    @app.get("/api/runs/{run_id}")
    async def run(run_id: str):
        return await run_in_threadpool(service.summary, service.get(run_id))

    @app.post("/api/runs/{run_id}/cancel")
    async def cancel(run_id: str):
        return service.summary(service.cancel(run_id))


def _streams(app: FastAPI, service: RobotService) -> None:
    """A run's live events (server-sent) and its trajectory so far."""

    @app.get("/api/runs/{run_id}/events")
    async def events(run_id: str, since: int = 0):
        rec = service.get(run_id)

        async def stream():
            k = max(0, since)
            idle = time.monotonic()
            while True:
                events = service.events(rec)  # live while it runs, from disk once it has ended
                while k < len(events):
                    yield f"event: {events[k]['kind']}\ndata: {json.dumps(events[k])}\n\n"
                    k += 1
                    idle = time.monotonic()
                if rec.finished and k >= len(events) and events and events[-1]["kind"] == "end":
                    return
                if time.monotonic() - idle > 15:
                    yield ": keep-alive\n\n"
                    idle = time.monotonic()
                await asyncio.sleep(0.05)

        return StreamingResponse(stream(), media_type="text/event-stream", headers={"Cache-Control": "no-cache"})

    @app.get("/api/runs/{run_id}/trajectory")
    async def run_trajectory(run_id: str, since: int = 0):
        """The run's trajectory (the viewer's format); ``since``: only the frames from that index on."""
        rec = service.get(run_id)

        def body() -> str | None:  # serialised off the event loop: a whole run's frames are megabytes
            doc = service.trajectory(rec)
            if doc is None:
                return None
            if since > 0:
                doc = {**doc, "frames": doc["frames"][since:], "first_frame": since}
            scene = Path(doc["scene"])
            return json.dumps(
                {**doc, "scene_rel": scene.relative_to(service.root).as_posix() if scene.is_relative_to(service.root) else None}
            )

        text = await run_in_threadpool(body)
        if text is None:
            return _error(404, f"run {run_id!r} has no trajectory yet (it has not moved)")
        return Response(text, media_type="application/json")


def _world(app: FastAPI, service: RobotService) -> None:
    """Elementary operations, the world and the model for a 3-D view."""

    @app.post("/api/operations", status_code=202)
    async def operation(body: OperationBody):
        rec = await run_in_threadpool(service.operation, body.op, body.arm, body.to)
        return {"id": rec.id, "state": rec.state, "steps": rec.steps, "sim": rec.sim}

    @app.get("/api/world")
    async def world():
        return service.world_json()

    @app.post("/api/world/reset")
    async def reset(body: ResetBody | None = None):
        return await run_in_threadpool(service.reset, body.scene if body else None)

    @app.get("/api/model")
    async def model(scene: str | None = None):
        """The robot's kinematic tree and collision primitives and a scene, for the page's 3-D view."""
        return await run_in_threadpool(_model, service, scene)


def _model(service: RobotService, scene: str | None) -> dict:
    from executor.view.page import robot_model, scene_model
    from robots.scene import load_scene
    from robots.spec import load_robot

    path = service.inside(scene, ".yaml") if scene else service.scene_file
    if path is None:
        raise Conflict("the robot has no world yet: name a scene")
    sc = load_scene(path)
    spec = load_robot(service.robot_of(sc))
    return {"robot": robot_model(spec), "scene": scene_model(spec, sc), "joint_names": list(spec.joint_names),
            "configurations": sorted(spec.configurations)}  # fmt: skip


def _page_html() -> str:
    from executor.view.page import THREE, VIEWER

    html = PAGE.read_text(encoding="utf-8")
    return html.replace("/*__THREE__*/", THREE.read_text(encoding="utf-8")).replace("/*__VIEWER__*/", VIEWER.read_text(encoding="utf-8"))
