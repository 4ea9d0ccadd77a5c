"""Issue 20: what a user's second hour found -- each class of problem, on our own inputs."""

from __future__ import annotations

from pathlib import Path

import pytest

from executor.load import load_task
from executor.predict import predict
from executor.runner import Runner, RunSettings

ROOT = Path(__file__).resolve().parent.parent


def _run(path: Path, seed: int = 1):
    task = load_task(path)
    preds, diags = predict(task.graph, task.spec, task.scene)
    assert not [d for d in diags if d.severity == "error"], [d.message for d in diags]
    report = Runner(task, RunSettings(seed=seed), predictions=preds).run()
    return preds, report


def _swap_variant(tmp_path: Path, src: str, *, home: bool, using: str = "") -> Path:
    """The swap task, optionally with a `home` before the crossed grab and a forced strategy on it."""
    text = (ROOT / src).read_text()
    lines = text.splitlines()
    at = next(i for i, ln in enumerate(lines) if ln.startswith("move_both:") and "grab cube_r" in lines[i + 1] and i > 8)
    lines[at] = f"move_both using {using}:" if using else lines[at]
    if home:
        lines.insert(at, "home")
    out = tmp_path / Path(src).name
    body = "\n".join(lines) + "\n"
    # the copy lives elsewhere: its scene path is made absolute
    scene = body.split('scene "', 1)[1].split('"', 1)[0]
    body = body.replace(f'scene "{scene}"', f'scene "{(ROOT / src).parent / scene}"')
    out.write_text(body)
    return out


@pytest.mark.parametrize("src", ["tasks/swap_cross.task", "tasks/panda/swap_cross.task"], ids=["justin", "panda_dual"])
@pytest.mark.parametrize("home, using", [(False, ""), (True, ""), (False, "joint")], ids=["direct", "home_between", "using_joint"])
def test_crossed_swap_in_one_move_both_runs_as_predicted(tmp_path, src, home, using):
    """20.1: each arm's goal is judged where the other arm will be, not where it stands."""
    path = _swap_variant(tmp_path, src, home=home, using=using)
    preds, report = _run(path)
    assert report.success, [s.message for s in report.steps if s.status != "ok"]
    assert all(not s.collisions for s in report.steps)
    for p, s in zip(preds, report.steps, strict=True):
        if p.step.two_arm:
            assert s.strategy == str(p.decision.strategy), (s.index, s.strategy, p.decision.strategy)
    crossed = next(p for p in preds if "grab left cube_r" in p.step.describe())
    assert str(crossed.decision.strategy) == "joint"
    assert crossed.holds == {"left": crossed.step.op("left").object, "right": crossed.step.op("right").object}
