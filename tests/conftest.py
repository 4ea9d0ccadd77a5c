"""Shared fixtures: the robot and scenes are loaded once per session (they are immutable)."""

from __future__ import annotations

from pathlib import Path

import pytest

from robots.scene import load_scene
from robots.spec import load_robot

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "tasks" / "scenes"


def pytest_configure(config):
    """The suite is a terminal's foreground job for its subprocesses: one started with SIGINT
    ignored (under GNU time, which ignores it; by a shell's background job without job
    control) hands that on to every child, where Python then installs no KeyboardInterrupt
    handler -- a fresh clone's `make test` under GNU time saw `bimanual run` ignore the Ctrl-C
    test's signal and end with 0."""
    import signal
    import threading

    if threading.current_thread() is threading.main_thread() and signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="session")
def spec():
    return load_robot()


@pytest.fixture(scope="session")
def scenes():
    return {p.stem: load_scene(p) for p in sorted(SCENES.glob("*.yaml"))}


@pytest.fixture(scope="session")
def ray_address():
    """One local Ray of 2 CPUs for the whole test run (issue 22): campaigns in subprocesses
    join it with --address; it stops with the session. (`make test` runs the files on two
    pytest-xdist workers, each file on one: only test_campaign.py's worker starts it.)"""
    import logging
    import os

    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    import ray  # a dependency (pyproject.toml): missing, the tests fail
    ray.init(address="local", num_cpus=2, include_dashboard=False, object_store_memory=256 * 1024 * 1024, log_to_driver=False, logging_level=logging.ERROR)
    try:
        yield ray.get_runtime_context().gcs_address
    finally:
        ray.shutdown()


@pytest.fixture(autouse=True)
def _sigint_kept():
    """No test leaves the suite's process with another SIGINT handler: a test that did handed
    SIGINT ignored on to every later subprocess (test_campaign's Ctrl-C test then ran a
    campaign to its end). Restored, and the test that changed it fails naming it."""
    import signal

    before = signal.getsignal(signal.SIGINT)
    yield
    after = signal.getsignal(signal.SIGINT)
    if after is not before:
        signal.signal(signal.SIGINT, before)
        pytest.fail(f"the test left SIGINT's handler as {after!r} (was {before!r})")
