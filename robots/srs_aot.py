"""The SRS IK kernel compiled ahead of time, so that a command does not pay for numba.

``robots/srs_kernel.py`` holds the kernel's maths, compiled by numba's JIT. Importing
numba and loading even a cached JIT kernel costs ~0.35 s per process (numba's CPU
target is initialised on the first call), most of what ``bimanual validate`` of the
DLR logo spent before it did any work (issue 10.15). numba's ahead-of-time compiler
(``numba.pycc``) turns the same function into a plain extension module that imports in
under a millisecond without numba; the arithmetic is the same LLVM code (a test
checks that both give the same solutions).

The module is named after a hash of the kernel's source (``robots/_srs_<hash>``), so a
changed kernel is never served by a stale build: without a build for the current
source, :func:`load` falls back to the JIT kernel. ``make`` builds it after installing
(``python -m robots.srs_aot``; ~5 s, needs a C compiler: where there is none, the JIT
kernel serves and only start-up is slower).
"""

from __future__ import annotations

import hashlib
import importlib
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

HERE = Path(__file__).resolve().parent
KERNEL = HERE / "srs_kernel.py"
# axes, S, u0, f0, w_local, Xr, Xp, R7_0, lower, upper, Rts, pts, n_psi, out, owner -> count
SIGNATURE = "i8(f8[:,:], f8[:], f8[:], f8[:], f8[:], f8[:,:], f8[:], f8[:,:], f8[:], f8[:], f8[:,:,:], f8[:,:], i8, f8[:,:], i8[:])"
FORCE_JIT = "BIMANUAL_IK_JIT"  # set to 1: always use the JIT kernel (tests compare the two)


def module_name() -> str:
    """``_srs_<hash>``: the hash covers the kernel's source and the exported signature."""
    digest = hashlib.sha256(KERNEL.read_bytes() + SIGNATURE.encode()).hexdigest()[:12]
    return f"_srs_{digest}"


def load() -> tuple[Callable, str]:
    """The kernel function and where it came from: ``"aot"`` or ``"jit"``."""
    if os.environ.get(FORCE_JIT) != "1":
        try:
            return importlib.import_module(f"robots.{module_name()}").srs_solve, "aot"
        except ImportError:
            pass
    from robots.srs_kernel import srs_solve

    return srs_solve, "jit"


def build(out_dir: Path = HERE) -> Path:
    """Compile the kernel into ``out_dir`` and remove builds of older sources."""
    from numba.pycc import CC

    from robots import srs_kernel

    name = module_name()
    cc = CC(name)
    cc.output_dir = str(out_dir)
    cc.verbose = False
    cc.export("srs_solve", SIGNATURE)(srs_kernel.srs_solve.py_func)
    cc.compile()
    built = next(out_dir.glob(f"{name}.*"))
    for old in out_dir.glob("_srs_*"):
        if old.name.split(".")[0] != name:
            old.unlink()
    return built


def main() -> int:
    t0 = time.perf_counter()
    name = module_name()
    existing = list(HERE.glob(f"{name}.*"))
    if existing:
        print(f"IK kernel already compiled ahead of time: {existing[0].relative_to(HERE.parent)}")
        return 0
    try:
        path = build()
    except Exception as exc:  # no compiler, no write access: the JIT kernel serves
        print(f"warning: could not compile the IK kernel ahead of time ({type(exc).__name__}: {exc}); "
              "the JIT kernel serves (slower start-up)", file=sys.stderr)  # fmt: skip
        return 0
    print(f"IK kernel compiled ahead of time in {time.perf_counter() - t0:.1f} s: {path.relative_to(HERE.parent)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
