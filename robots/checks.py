"""Small helpers that validate parsed YAML and collect *every* problem, with key paths."""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import yaml

from robots.errors import InputFileError, Problem
from robots.textio import TextFileError, read_text

_MISSING = object()


def suggest(name: str, choices: Iterable[str]) -> str:
    """' (did you mean 'x'?)' when a close match exists, else ''."""
    close = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


# libyaml's parser where PyYAML was built with it (the wheels are): ~10x faster than the
# pure-Python one, which was a tenth of `bimanual validate`'s start-up; same safe subset
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load_yaml(path: Path) -> Any:
    """Parse a YAML file; unreadable files and syntax errors become an InputFileError."""
    try:
        text = read_text(path)
    except OSError as exc:
        raise InputFileError([Problem(str(path), "", f"cannot read file: {exc.strerror or exc}")]) from None
    except TextFileError as exc:
        raise InputFileError([Problem(str(path), "", exc.detail)]) from None
    try:
        return yaml.load(text, Loader=_SAFE_LOADER)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        msg = getattr(exc, "problem", None) or str(exc)
        raise InputFileError([Problem(str(path), where, f"YAML syntax error: {msg}")]) from None


class Checker:
    """Collects problems for one file; each accessor returns a value or None on a problem."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.problems: list[Problem] = []

    def error(self, path: str, message: str) -> None:
        self.problems.append(Problem(self.file, path, message))

    def raise_if_any(self) -> None:
        if self.problems:
            raise InputFileError(self.problems)

    def mapping(self, value: Any, path: str, required: Iterable[str] = (), optional: Iterable[str] | None = None) -> dict | None:
        """A mapping whose keys are all known and all required ones present.

        ``optional=None`` with no ``required`` keys accepts any key (a name -> value map).
        """
        if not isinstance(value, dict):
            self.error(path, f"expected a mapping, got {_kind(value)}")
            return None
        required = list(required)
        if optional is None and not required:
            return value
        known = required + list(optional or ())
        for key in value:
            if key not in known:
                self.error(_join(path, str(key)), f"unknown key{suggest(str(key), known)}; valid keys: {', '.join(known)}")
        for key in required:
            if key not in value:
                self.error(_join(path, key), "missing required field")
        return value

    def number(self, value: Any, path: str, *, positive: bool = False, low: float | None = None, high: float | None = None) -> float | None:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.error(path, f"expected a number, got {_kind(value)}")
            return None
        v = float(value)
        if not math.isfinite(v):
            self.error(path, f"must be finite, got {v}")
            return None
        if positive and v <= 0:
            self.error(path, f"must be positive, got {v:g}")
            return None
        if (low is not None and v < low) or (high is not None and v > high):
            self.error(path, f"must lie in [{low:g}, {high:g}], got {v:g}")
            return None
        return v

    def numbers(self, value: Any, path: str, length: int | None = None, **kw: Any) -> list[float] | None:
        if not isinstance(value, list):
            self.error(path, f"expected a list of numbers, got {_kind(value)}")
            return None
        if length is not None and len(value) != length:
            self.error(path, f"expected {length} numbers, got {len(value)}")
            return None
        out = [self.number(v, f"{path}[{i}]", **kw) for i, v in enumerate(value)]
        return None if any(v is None for v in out) else out  # type: ignore[return-value]

    def string(self, value: Any, path: str, choices: Iterable[str] | None = None) -> str | None:
        if not isinstance(value, str) or not value:
            self.error(path, f"expected a non-empty string, got {_kind(value)}")
            return None
        if choices is not None:
            choices = list(choices)
            if value not in choices:
                self.error(path, f"unknown value {value!r}{suggest(value, choices)}; valid: {', '.join(choices)}")
                return None
        return value

    def boolean(self, value: Any, path: str) -> bool | None:
        if not isinstance(value, bool):
            self.error(path, f"expected true or false, got {_kind(value)}")
            return None
        return value

    def get(self, mapping: dict | None, key: str, default: Any = _MISSING) -> Any:
        """mapping[key], or default; None when the mapping itself was bad."""
        if mapping is None:
            return None
        if default is _MISSING:
            return mapping.get(key)
        return mapping.get(key, default)


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _kind(value: Any) -> str:
    if value is None:
        return "nothing"
    return {dict: "a mapping", list: "a list", str: "a string", bool: "a boolean"}.get(type(value), type(value).__name__)
