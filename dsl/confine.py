"""Paths a served script may use (issue 20.11): every file a script, a scene or a request
names -- the scene, an include, a robot profile, a goal's scene, a path in a request --
must lie under the server's root once symbolic links are resolved. One rule for all of them,
so that no way in is left out; outside a server (no root) every path may be used."""

from __future__ import annotations

from pathlib import Path


def outside(path: str | Path, root: str | Path | None, what: str, shown: str | None = None) -> str | None:
    """Why ``path`` may not be used under ``root`` (None: it may). ``what`` names it in the
    message ("scene", "include"), ``shown`` is how the script wrote it (default: ``path``)."""
    if root is None:
        return None
    shown = str(path) if shown is None else shown
    if any(ord(ch) < 32 for ch in str(path)):
        return f"{what} {shown!r} holds a control character"
    if not Path(path).resolve().is_relative_to(Path(root).resolve()):
        return f"{what} {shown!r} leaves the server's root"
    return None


def under(rel: str, root: Path, suffix: str) -> tuple[Path | None, str]:
    """A request's path ``rel`` -- relative, under ``root`` once resolved, ending in ``suffix``:
    (the resolved path, "") or (None, why not)."""
    if any(ord(ch) < 32 for ch in rel):
        return None, f"path {rel!r} holds a control character"
    p = Path(rel)
    if p.is_absolute() or not rel:
        return None, f"path {rel!r} must be relative to the server's root"
    problem = outside(root / p, root, "path", rel)
    if problem:
        return None, problem
    full = (root / p).resolve()
    if full.suffix != suffix:
        return None, f"path {rel!r} must end in {suffix}"
    return full, ""
