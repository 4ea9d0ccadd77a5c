"""Plan-ahead (thesis 7.1): the next step's requests go to the workers before it starts.

While a step executes, its successor is planned from the world the step will leave:
the runner *dry-runs* the next step on that predicted world, and this module catches the
planning requests the step's strategy makes -- whatever the strategy: one arm, both in
parallel, one 14-DOF request, or the first two requests of a sequential step -- sends them
to the workers and stops the dry run there (:class:`Recorded`). When the step then runs
for real, each request it makes is compared with the one sent ahead to that worker: the
same request (same world, start, goal, seed, settings) takes the answer that was computed
meanwhile; a different one (the world did not come about: a step failed, a cancel) drains
the early answer and plans anew. A worker never gets a sync or a request while an early
answer is outstanding, so answers cannot be mixed up; a worker that died meanwhile is
restarted and asked again, as everywhere.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import time

from executor.worker import PlanAnswer, WorkerError, WorkerHandle, plan_with_retry
from planners.request import PlanRequest
from robots.world import WorldState

log = logging.getLogger(__name__)


class Recorded(Exception):
    """Raised inside a dry run once its planning requests are on their way."""


def fingerprint(req: PlanRequest) -> tuple:
    """Everything that decides a plan: equal fingerprints, equal answers (the planner is deterministic)."""
    fields = {f.name: getattr(req, f.name) for f in dataclasses.fields(req)}
    fields["start"] = req.start.tobytes()
    fields["state"] = req.state.dumps()
    fields["goal"] = repr(req.goal)
    return tuple(sorted(fields.items()))


@dataclasses.dataclass
class _Pending:
    key: tuple
    req: PlanRequest
    state: WorldState
    sent: float  # perf_counter when sent


class PlanAhead:
    """The runner's only way to sync workers and to plan on them."""

    def __init__(self, workers: dict[str, WorkerHandle]) -> None:
        self.workers = workers
        self.pending: dict[str, _Pending] = {}
        self.recording = False  # inside a dry run: send, remember, stop
        self.saved_s = 0.0  # wall-clock planning time that ran ahead (a counter; the runner takes differences)

    def sync(self, side: str, state: WorldState) -> None:
        if side in self.pending:
            if self.workers[side].synced == state:
                return  # it planned ahead in this very world
            self.drain(side)
        self.workers[side].sync(state)

    def plan(self, reqs: dict[str, tuple[WorldState, PlanRequest]]) -> dict[str, PlanAnswer]:
        """Plan each (world, request) on its worker at once; early answers are taken where they match."""
        if self.recording:
            for side, (state, req) in reqs.items():
                self.workers[side].send_plan(req)
                self.pending[side] = _Pending(fingerprint(req), req, state, time.perf_counter())
            raise Recorded()
        asked = time.perf_counter()
        early: dict[str, _Pending] = {}
        for side, (_, req) in reqs.items():
            p = self.pending.pop(side, None)
            if p is not None and p.key == fingerprint(req):
                early[side] = p
                continue
            if p is not None:
                self._drop(side, p)
            with contextlib.suppress(WorkerError):  # a dead worker is noticed on receive
                self.workers[side].send_plan(req)
        out: dict[str, PlanAnswer] = {}
        saved = 0.0  # wall-clock: the workers plan at once, so the longest early wait counts
        for side, (state, req) in reqs.items():
            try:
                out[side] = self.workers[side].receive(req.deadline_s)
            except WorkerError as exc:
                log.warning("%s; restarting it and planning again", exc)
                w = self.workers[side]
                w.synced = state.copy()
                w.restart()
                out[side] = plan_with_retry(w, state, req)
                out[side].restarted = True
                note = f"re-planned after: {exc}"
                out[side].result.message = f"{out[side].result.message}; {note}" if out[side].result.message else note
                continue
            if side in early:
                saved = max(saved, min(out[side].elapsed_s, asked - early[side].sent))
        self.saved_s += saved
        return out

    def drain(self, side: str | None = None) -> None:
        """Collect and drop early answers for a world that did not come about."""
        for s in [side] if side is not None else list(self.pending):
            p = self.pending.pop(s, None)
            if p is not None:
                self._drop(s, p)

    def _drop(self, side: str, p: _Pending) -> None:
        try:
            self.workers[side].receive(p.req.deadline_s)
        except WorkerError:
            self.workers[side].synced = p.state.copy()
            self.workers[side].restart()


def plan_ahead(ctx, step, actions) -> None:
    """Dry-run the steps after ``step`` on the world its ``actions`` will leave: the first one that
    plans sends its requests to the workers and stops there (:class:`Recorded`); a step without
    motion is followed on to the one after it. ``ctx``: the run's StepContext (its world is the
    predicted one meanwhile)."""
    from executor.report import StepReport
    from executor.strategies import apply_action, plan_step

    if ctx.ahead.pending:
        return
    master, solutions = ctx.world, ctx.ik_solutions
    future = master.fork()
    for act in actions:
        apply_action(ctx, future, act)
    ctx.world, ctx.ahead.recording = future, True
    try:
        for nxt in ctx.steps[step.index + 1 :]:
            goals = ctx.goals(nxt, future)[0][1]
            for act in plan_step(ctx, nxt, goals, StepReport(nxt.index, nxt.span.line, "", [], "", "")):
                apply_action(ctx, future, act)
    except Recorded:
        pass
    except Exception as exc:  # the step will meet (and report) it when it runs for real
        log.debug("planning ahead after step %d stopped: %s", step.index, exc)
    finally:
        ctx.world, ctx.ahead.recording, ctx.ik_solutions = master, False, solutions
