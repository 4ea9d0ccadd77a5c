"""Exceptions of the ``robots`` package: one root, messages that name the valid choices."""

from __future__ import annotations

from dataclasses import dataclass


class RobotsError(Exception):
    """Root of every error raised for bad robot or scene input."""


class UnknownNameError(RobotsError, KeyError):
    """A name (joint, group, frame, configuration, object) that does not exist."""

    def __init__(self, kind: str, name: str, choices) -> None:
        self.kind, self.name, self.choices = kind, name, sorted(choices)
        super().__init__(f"unknown {kind} {name!r}; available: {', '.join(self.choices) or '(none)'}")

    def __str__(self) -> str:  # KeyError would quote the whole message
        return self.args[0]


@dataclass(frozen=True)
class Problem:
    """One problem found in an input file, located by file and key path."""

    file: str
    path: str  # key path such as "objects[3].pose.yaw"
    message: str

    def __str__(self) -> str:
        where = f"{self.file}: {self.path}" if self.path else self.file
        return f"{where}: {self.message}"


class InputFileError(RobotsError):
    """A robot profile or scene file with one or more problems, all of them listed."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))
