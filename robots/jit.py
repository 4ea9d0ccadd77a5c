"""Where numba keeps the compiled kernels: one cache folder per version of their sources.

numba invalidates a cached function only when its own file changes; a kernel that inlines
functions of another file (robots/fast_edge.py inlines robots/fast_kernel.py's primitives,
planners/lift_kernel.py calls both) kept its old machine code when only the other file
changed -- a fixed box test went on answering as before until the caches were deleted. So
every kernel module imports ``njit`` from here, and the cache lives in a folder named by a
hash of all of them: any change to any kernel compiles them all afresh. A NUMBA_CACHE_DIR
set by the user is left alone.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_HERE = Path(__file__).resolve().parent
SOURCES = (
    *(_HERE / name for name in ("fast_kernel.py", "fast_edge.py", "fast_lanes.py", "dls_kernel.py", "srs_kernel.py", "jit.py")),
    _HERE.parent / "planners" / "lift_kernel.py",
    _HERE.parent / "planners" / "rrt_kernel.py",
)


def cache_dir() -> Path:
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in SOURCES if p.is_file())).hexdigest()[:12]
    return _HERE / "__pycache__" / f"numba-{digest}"


if not os.environ.get("NUMBA_CACHE_DIR"):
    import numba

    numba.config.CACHE_DIR = str(cache_dir())

from numba import njit  # noqa: E402  (after the cache folder is set)

__all__ = ["njit"]
