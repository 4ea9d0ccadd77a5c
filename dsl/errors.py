"""Diagnostics of the task language: file:line:col, the source line, a caret, a hint."""

from __future__ import annotations

from dataclasses import dataclass

from dsl.ast import Span


@dataclass(frozen=True)
class Diagnostic:
    span: Span
    message: str
    hint: str = ""
    severity: str = "error"  # error | warning
    source_line: str = ""
    notes: tuple[str, ...] = ()  # consequences of this error elsewhere in the script (not errors of their own)

    def render(self) -> str:
        head = f"{self.span}: {self.severity}: {self.message}"
        out = [head]
        if self.source_line:
            out.append(f"    {self.source_line.rstrip()}")
            width = max(
                1,
                (self.span.end_column - self.span.column)
                if self.span.end_line == self.span.line
                else len(self.source_line.rstrip()) - self.span.column + 1,
            )
            out.append("    " + " " * (self.span.column - 1) + "^" * max(1, width))
        if self.hint:
            out.append(f"    hint: {self.hint}")
        out.extend(f"    note: {n}" for n in self.notes)
        return "\n".join(out)

    def to_json(self) -> dict:
        return {
            "file": self.span.file,
            "line": self.span.line,
            "col": self.span.column,
            "message": self.message,
            "hint": self.hint,
            "severity": self.severity,
            "notes": list(self.notes),
        }


class DSLError(Exception):
    """Root of the task language's errors: carries every diagnostic found."""

    def __init__(self, diagnostics: list[Diagnostic]) -> None:
        self.diagnostics = list(diagnostics)
        super().__init__("\n".join(d.render() for d in self.diagnostics))
