"""Control flow of the executor: a step that cannot be carried out (reported, not raised to the user)."""

from __future__ import annotations


class StepFailed(Exception):
    """The step failed (planning, IK or a collision in the simulator); the world is restored --
    unless the failure is ``physical`` (physics dropped an object, a grasp held nothing): then
    the world is as physics measured it, and the step is not tried again."""

    def __init__(self, message: str, collisions: list[dict] | None = None, *, physical: bool = False) -> None:
        super().__init__(message)
        self.collisions = collisions or []
        self.physical = physical


class Terminated(KeyboardInterrupt):
    """SIGTERM: handled like Ctrl-C (the report is written, the workers stop), exit code 143."""


def exit_code_of(exc: KeyboardInterrupt) -> int:
    """128 + the signal's number, as a shell reports a process ended by it."""
    return 143 if isinstance(exc, Terminated) else 130


def _raise_terminated(signum, frame) -> None:
    raise Terminated()


def handle_sigterm() -> None:
    """Turn SIGTERM into :class:`Terminated` in the main process (a no-op elsewhere than the main thread)."""
    import signal
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _raise_terminated)


class InputError(Exception):
    """A file handed to the executor (a trajectory, a report) that is broken or does not fit; one line."""


class UsageError(Exception):
    """Bad command-line usage (exit code 2)."""


def check_output_paths(**paths: str | None) -> None:
    """Every output file can be written (its folder exists and is writable): UsageError
    before any work, rather than a run whose report is lost at the end."""
    import os
    from pathlib import Path

    for option, path in paths.items():
        if not path:
            continue
        p = Path(path)
        folder = p.parent if str(p.parent) else Path(".")
        if p.is_dir():
            raise UsageError(f"--{option.replace('_', '-')} {path}: is a folder; give a file name")
        if not folder.is_dir():
            raise UsageError(f"--{option.replace('_', '-')} {path}: folder {folder} does not exist")
        if not os.access(folder, os.W_OK):
            raise UsageError(f"--{option.replace('_', '-')} {path}: folder {folder} is not writable")


def check_output_dir(option: str, path: str) -> None:
    """An export folder can be written: UsageError before any work if it is a file or, where
    it does not exist yet, if its nearest existing parent is not a writable folder (the folder
    itself is made only when there is something to write: see :func:`make_output_dir`)."""
    import os
    from pathlib import Path

    p = Path(path)
    if p.exists() and not p.is_dir():
        raise UsageError(f"{option} {path}: is a file; give a folder")
    parent = p
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK):
        raise UsageError(f"{option} {path}: {parent} is not a writable folder")


def make_output_dir(option: str, path: str) -> None:
    """Create an export folder (and its parents), checked first."""
    from pathlib import Path

    check_output_dir(option, path)
    try:
        Path(path).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"{option} {path}: cannot create the folder: {exc.strerror or exc}") from None


class Cancelled(Exception):
    """The run was cancelled before a motion: the world stays as the last clean motion left it."""
