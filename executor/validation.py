"""Validation as data: what ``bimanual validate --json`` prints and ``POST /api/validate`` answers.

One function for both, so that the command line and the server can never disagree.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from dsl.errors import Diagnostic, DSLError
from executor.classify import Strategy
from executor.load import LoadedTask, load_task, with_source
from executor.predict import StepPrediction, predict
from executor.world import World
from robots.errors import InputFileError


@dataclass
class Validation:
    valid: bool
    errors: list[Diagnostic] = field(default_factory=list)
    warnings: list[Diagnostic] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)  # scene / profile problems (no line)
    task: LoadedTask | None = None
    predictions: list[StepPrediction] = field(default_factory=list)

    def to_json(self) -> dict:
        errors = [_diag(d) for d in self.errors] + [{"line": 0, "col": 0, "message": p, "file": "", "hint": ""} for p in self.problems]
        return {
            "valid": self.valid,
            "errors": errors,
            "warnings": [{k: v for k, v in _diag(d).items() if k != "hint"} for d in self.warnings],
            "steps": [
                {
                    "index": p.step.index,
                    "file": p.step.span.file,
                    "line": p.step.span.line,
                    "op": p.step.describe(),
                    "strategy": str(p.decision.strategy),
                    "reason": p.decision.reason,
                    "holds": dict(p.holds),
                    **({"two_hands": coupled_json(p.coupled)} if p.coupled is not None else {}),
                }
                for p in self.predictions
            ],
        }


def coupled_json(c) -> dict:
    """A hand-over's or two-handed step's facts: who gives and takes, where, the carry's lift and chain."""
    out: dict = {"kind": c.kind, "object": c.obj}
    if c.kind == "handover":
        centre = c.meet.to_se3().translation if c.meet is not None else None
        out.update(giver=c.giver, receiver=c.receiver, at=[round(float(v), 4) for v in centre] if centre is not None else None,
                   backs_off=c.back_off is not None)  # fmt: skip
    if c.kind == "place_both":
        out.update(lift_m=c.lift_m, chain_error_mm=c.chain_error[0] * 1000.0, chain_error_deg=c.chain_error[1] * 57.29577951308232)
    return out


def _diag(d: Diagnostic) -> dict:
    out = {"line": d.span.line, "col": d.span.column, "message": d.message, "file": d.span.file, "hint": d.hint}
    if d.notes:
        out["notes"] = list(d.notes)
    return out


def validate(
    path: str | Path, text: str | None = None, *, root: Path | None = None, strategy: str = "auto", initial: World | None = None
) -> Validation:
    """Parse, check, lower and predict; every problem collected, nothing raised for bad input."""
    try:
        held = {a.side: a.object for a in initial.state.attachments.values()} if initial is not None else None
        task = load_task(path, text, root, held, initial.state if initial is not None else None)
    except DSLError as exc:
        diags = [with_source(d) for d in exc.diagnostics]
        return Validation(False, [d for d in diags if d.severity == "error"], [d for d in diags if d.severity != "error"])
    except InputFileError as exc:
        return Validation(False, problems=[str(p) for p in exc.problems])
    forced = None if strategy == "auto" else Strategy(strategy)
    predictions, kin = predict(task.graph, task.spec, task.scene, forced=forced, initial=initial)
    errors = [with_source(d) for d in kin if d.severity == "error"]
    warnings = list(task.warnings) + [with_source(d) for d in kin if d.severity != "error"]
    return Validation(not errors, errors, warnings, [], task, predictions)
