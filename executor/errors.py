"""Control flow of the executor: a step that cannot be carried out (reported, not raised to the user)."""

from __future__ import annotations


class StepFailed(Exception):
    """The step failed (planning, IK or a collision in the simulator); the world is restored."""

    def __init__(self, message: str, collisions: list[dict] | None = None) -> None:
        super().__init__(message)
        self.collisions = collisions or []
