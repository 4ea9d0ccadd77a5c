"""A YAML input file read for its data and its node tree (the node tree gives every value's
line and column for messages): one error of the caller's class for a file that is missing,
unreadable or not YAML -- never a traceback."""

from __future__ import annotations

from pathlib import Path

import yaml


def where(path: Path, node) -> str:
    """``path:line:col`` of a YAML node (just the path where there is no node)."""
    mark = getattr(node, "start_mark", None)
    return f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)


def read_yaml(path: Path, error: type[Exception], what: str, text: str | None = None):
    """(data, node tree) of the YAML at ``path`` (``text``: its text, as if it were that file)."""
    try:
        text = path.read_text(encoding="utf-8") if text is None else text
    except FileNotFoundError:
        raise error(f"{path}: no such {what}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot read it: {getattr(exc, 'strerror', None) or exc}") from None
    try:
        return yaml.safe_load(text), yaml.compose(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        raise error(f"{at}: not valid YAML: {getattr(exc, 'problem', None) or exc}") from None
