"""Shared fixtures: the robot and scenes are loaded once per session (they are immutable)."""

from __future__ import annotations

from pathlib import Path

import pytest

from robots.scene import load_scene
from robots.spec import load_robot

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "tasks" / "scenes"


@pytest.fixture(scope="session")
def spec():
    return load_robot()


@pytest.fixture(scope="session")
def scenes():
    return {p.stem: load_scene(p) for p in sorted(SCENES.glob("*.yaml"))}
