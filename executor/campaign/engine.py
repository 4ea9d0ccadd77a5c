"""A campaign's runs on Ray: a local Ray started in-process, or a cluster reached at an address.

Every run is one Ray task that declares the CPUs of ``cpus_per_run`` (its planner workers
plan the two arms at the same time only in parallel steps, and the run's own process waits
meanwhile: one CPU per run is the default). A worker that dies mid-run is retried by Ray
(``retries``) and its row written once (the row's key is its primary key); a planning
failure is a row, not an exception. Rows are committed as runs finish, so Ctrl-C loses only
the runs in flight, and a restart skips every row the database has.
"""

from __future__ import annotations

import logging
import os
import socket
import sys
import time
from collections import Counter

from executor.campaign.execute import execute
from executor.campaign.spec import CampaignSpec, code_identity
from executor.campaign.store import Store
from executor.errors import InputError, UsageError
from executor.progress import Progress

OBJECT_STORE_BYTES = 256 * 1024 * 1024  # rows and reports are small; Ray's default takes 30 % of memory


class ClusterLost(InputError):
    """The Ray cluster stopped answering mid-campaign (exit 1; the rows so far are kept)."""


def campaign_run(run: dict, time_limit_s: float, ledger) -> dict:
    """The Ray task (its process title is ``ray::campaign_run`` while it runs)."""
    import ray

    ray.get(ledger.started.remote(run["key"]))  # recorded before the run starts: a retry is always counted
    return execute(run, time_limit_s)


class Ledger:
    """How often each run was started (a Ray actor with no CPU): a retried run says so."""

    def __init__(self) -> None:
        self.starts: Counter = Counter()

    def started(self, key: str) -> None:
        self.starts[key] += 1

    def attempts(self, key: str) -> int:
        return self.starts[key]


def connect(address: str | None, workers: int | None):
    """ray, initialised: a local Ray with ``workers`` CPUs, or the cluster at ``address``
    (``auto``: the one `ray start` left on this machine). UsageError with what to do otherwise."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    import ray

    quiet = {"log_to_driver": False, "logging_level": logging.ERROR}
    if address is None:
        try:
            ray.init(
                address="local",
                num_cpus=workers or os.cpu_count() or 1,
                include_dashboard=False,
                object_store_memory=OBJECT_STORE_BYTES,
                **quiet,
            )
        except Exception as exc:
            shm = _free_shm()
            raise UsageError(f"cannot start a local Ray: {_first_line(exc)}. "
                             f"Ray needs shared memory ({shm}), free ports and a writable /tmp; `ray start --head` prints its own "
                             f"diagnosis, and --address then uses that cluster") from None  # fmt: skip
        return ray
    if address != "auto":
        host, _, port = address.rpartition(":")
        if not host or not port.isdigit():
            raise UsageError(f"--address {address}: give HOST:PORT (the head's GCS address that `ray start --head` printed) or auto")
        try:
            socket.create_connection((host, int(port)), timeout=5.0).close()
        except OSError as exc:
            raise UsageError(f"--address {address}: no Ray cluster answers there ({exc.strerror or exc}); start one with "
                             f"`ray start --head --port {port}`, or leave --address out to run on a local Ray") from None  # fmt: skip
    try:
        ray.init(address=address, **quiet)
    except Exception as exc:
        raise UsageError(f"--address {address}: cannot join the Ray cluster: {_first_line(exc)}. With auto, start one on this machine with "
                         f"`ray start --head`; the cluster must run the same Python and Ray versions as this one") from None  # fmt: skip
    return ray


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0].rstrip(".") if text else type(exc).__name__


def _free_shm() -> str:
    try:
        st = os.statvfs("/dev/shm")
        return f"/dev/shm has {st.f_bavail * st.f_frsize / 2**20:.0f} MB free"
    except OSError:
        return "/dev/shm is missing"


def run_campaign(spec: CampaignSpec, store: Store, *, address: str | None = None, workers: int | None = None, stream=None,
                 stats: dict | None = None) -> int:  # fmt: skip
    """Run every run of ``spec`` the database lacks; the exit code (0: every run has its row).
    ``stats``: filled with the throughput figures."""
    stream = stream or sys.stderr
    version = code_identity()
    have = store.keys()
    todo = [r for r in spec.runs if r.key not in have]
    done_before = len(spec.runs) - len(todo)
    if not todo:
        print(f"campaign {spec.name}: all {len(spec.runs)} runs are in {store.path} already (same code and libraries); nothing to run")
        return 0
    ray = connect(address, workers)
    started_here = address is None
    try:
        cpus = int(ray.cluster_resources().get("CPU", 1))
        slots = max(1, int(cpus // spec.cpus_per_run))
        if workers and address is not None:
            slots = min(slots, max(1, int(workers // spec.cpus_per_run)))
        where = f"a local Ray, {cpus} CPUs" if started_here else f"the Ray cluster at {address} ({cpus} CPUs, {len(ray.nodes())} nodes)"
        print(f"campaign {spec.name}: {len(todo)} runs to do" + (f" ({done_before} of {len(spec.runs)} already in {store.path})" if done_before else "")
              + f" on {where}, {spec.cpus_per_run:g} CPU per run, at most {spec.time_limit_s:g} s each", flush=True)  # fmt: skip
        return _drive(ray, spec, store, todo, version, slots, stream, {} if stats is None else stats)
    finally:
        if started_here:
            ray.shutdown()


def _drive(ray, spec: CampaignSpec, store: Store, todo: list, version: str, slots: int, stream, stats: dict) -> int:
    remote = ray.remote(num_cpus=spec.cpus_per_run, max_retries=spec.retries, retry_exceptions=False)(campaign_run)
    ledger = ray.remote(num_cpus=0)(Ledger).remote()
    queue = list(todo)
    pending: dict = {}  # ObjectRef -> RunParams
    counts: Counter = Counter()
    finished: list[float] = []  # when each row came in
    t0 = time.perf_counter()
    bar = Progress(len(todo), f"campaign {spec.name}", stream=stream)
    saved = lambda: counts["ok"] + counts["failed"]  # noqa: E731
    try:
        while queue or pending:
            while queue and len(pending) < 2 * slots:  # one waiting behind each running run: no idle CPU between two
                run = queue.pop(0)
                pending[remote.remote({**run.as_dict(), "key": run.key}, spec.time_limit_s, ledger)] = run
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=0.5)
            for ref in ready:
                _collect(ray, pending.pop(ref), ref, ledger, store, version, spec.name, counts, stream)
                finished.append(time.perf_counter())
                bar.advance(note=f"{counts['ok']} ok, {counts['failed']} failed, {min(len(pending), slots)} running")
    except KeyboardInterrupt:
        # no ray.cancel(force=True) of the runs in flight: Ray 2.61 can abort the driver with a failed
        # internal check when a force-cancelled task's reply arrives; runs whose owner (this
        # process) has gone are ended by Ray itself
        bar.close()
        print(f"\ncampaign {spec.name}: interrupted; {saved()} rows saved in {store.path}, {len(pending)} runs in flight "
              f"dropped, {len(queue)} not started. The same command continues where it stopped.", file=stream)  # fmt: skip
        raise
    except ray.exceptions.RayError as exc:  # the cluster went away under us (its head stopped, a node crashed)
        bar.close()
        raise ClusterLost(f"campaign {spec.name}: the Ray cluster stopped answering ({type(exc).__name__}); {saved()} rows are "
                          f"saved in {store.path}: run the same command again") from None  # fmt: skip
    bar.close()
    wall = time.perf_counter() - t0
    n, retried = saved(), counts["retried"]
    statuses = ", ".join(f"{k[7:]} {v}" for k, v in sorted(counts.items()) if k.startswith("status "))
    # steady state: from the first row of every slot on (a worker's first run pays its imports and planner workers' start)
    steady = 60 * (len(finished) - slots) / (finished[-1] - finished[slots - 1]) if len(finished) > 2 * slots else float("nan")
    stats.update(runs=n, wall_s=wall, runs_per_min=60 * n / wall, steady_runs_per_min=steady, slots=slots, retried=retried)
    print(f"campaign {spec.name}: {n} runs in {wall:.1f} s ({statuses}" + (f"; {counts['lost']} lost" if counts["lost"] else "")
          + f"), {60 * n / wall:.1f} runs/min with {slots} at a time" + (f" ({steady:.1f} once every worker has started)" if steady == steady else "")
          + (f"; {retried} retried after a worker died" if retried else "") + f"; rows in {store.path}")  # fmt: skip
    return 1 if counts["lost"] else 0


def _collect(ray, run, ref, ledger, store: Store, version: str, campaign: str, counts: Counter, stream) -> None:
    """A finished run's row (a run whose worker died more often than its retries allow: lost, said)."""
    attempts = ray.get(ledger.attempts.remote(run.key))
    try:
        result = ray.get(ref)
    except (ray.exceptions.WorkerCrashedError, ray.exceptions.TaskCancelledError, ray.exceptions.RayTaskError, OSError) as exc:
        counts["lost"] += 1
        print(f"\n{run.label}: lost after {attempts} attempts ({type(exc).__name__}); run the campaign again to retry it", file=stream)
        return
    counts["retried"] += attempts > 1
    store.add(run, version, campaign, result, attempts)
    counts["ok" if result["status"] == "ok" else "failed"] += 1
    counts[f"status {result['status']}"] += 1
