"""Reading the text files a user hands us: UTF-8 (a byte-order mark allowed), any line ends, bounded size.

One place for every input file (task scripts, scenes, profiles), so that a binary or
Latin-1 file is one clear message with the byte offset everywhere, never a
``UnicodeDecodeError``.
"""

from __future__ import annotations

import codecs
import contextlib
import os
import tempfile
from pathlib import Path

MAX_TEXT_BYTES = 1_000_000  # issue 10.16: a task or scene file over 1 MB is refused, not parsed


class TextFileError(ValueError):
    """A file that cannot be read as text; ``detail`` says what is wrong, ``str()`` adds the file."""

    def __init__(self, file: str, detail: str) -> None:
        self.file, self.detail = file, detail
        super().__init__(f"{file}: {detail}")


def decode_text(data: bytes, file: str) -> str:
    """UTF-8 text with the BOM dropped and CRLF / CR turned into LF.

    A NUL byte counts as binary: no editor writes one into a script or a scene.
    """
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8) :]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise TextFileError(
            file, f"not UTF-8 text: byte 0x{data[exc.start]:02x} at offset {exc.start} ({exc.reason}); save it as UTF-8"
        ) from None
    nul = text.find("\x00")
    if nul >= 0:
        raise TextFileError(file, f"not a text file: NUL byte at offset {len(text[:nul].encode())}")
    return text.replace("\r\n", "\n").replace("\r", "\n")


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path``, then rename it over ``path``.

    A run killed while writing leaves the old file or none, never half a JSON document.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private; a report is an ordinary file
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def read_text(path: str | Path, max_bytes: int = MAX_TEXT_BYTES) -> str:
    """Read a user's text file; OSError, or TextFileError for a binary, non-UTF-8 or oversized file."""
    path = Path(path)
    with path.open("rb") as f:
        data = f.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise TextFileError(str(path), f"larger than {max_bytes:,} bytes; split it (include) or generate fewer lines")
    return decode_text(data, str(path))
