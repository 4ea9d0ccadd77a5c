"""A dependency-free progress bar on stderr (redrawn in place on a terminal)."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """``with Progress(total, "label") as p: ... p.advance()``.

    On a terminal the bar is redrawn in place at most 10 times a second; elsewhere
    (CI logs, pipes) one line is printed at every 25 %.
    """

    def __init__(self, total: int, label: str, stream: TextIO | None = None, enabled: bool = True) -> None:
        self.total, self.label = max(int(total), 1), label
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.done = 0
        self.t0 = time.perf_counter()
        self._last_draw = 0.0
        self._tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._next_quarter = 0.25

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def advance(self, n: int = 1, note: str = "") -> None:
        self.done = min(self.total, self.done + n)
        if not self.enabled:
            return
        now = time.perf_counter()
        frac = self.done / self.total
        if self._tty:
            if now - self._last_draw >= 0.1 or self.done == self.total:
                self._last_draw = now
                self._draw(frac, now, note)
        elif frac >= self._next_quarter:
            while frac >= self._next_quarter:
                self._next_quarter += 0.25
            print(f"{self.label}: {self.done}/{self.total} ({frac:.0%}, {now - self.t0:.1f} s)", file=self.stream, flush=True)

    def _draw(self, frac: float, now: float, note: str) -> None:
        width = 30
        fill = int(width * frac)
        elapsed = now - self.t0
        eta = elapsed / frac - elapsed if frac > 0 else 0.0
        bar = "#" * fill + "-" * (width - fill)
        self.stream.write(f"\r{self.label} [{bar}] {self.done}/{self.total} {elapsed:5.1f}s eta {eta:4.0f}s {note[:30]:30s}")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self._tty:
            self.stream.write("\n")
            self.stream.flush()
