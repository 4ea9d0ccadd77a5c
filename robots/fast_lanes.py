"""The fast core's edge test over states in SIMD lanes (issue 24, item 1).

``robots/fast_edge.py`` checks an edge state by state. Here ``LANES`` states of it go through
each step together, structure-of-arrays: every per-state quantity (an anchor's rotation, a
geometry's pose and box, a body's box) is a row of LANES doubles, computed by loops over the
lanes that are vector instructions (AVX2: two per row). That part -- forward kinematics,
the geometries' poses and boxes, the broad phase over trees, bodies and geometries -- is C
(``robots/lanes.c``, built by ``make`` with ``python -m robots.fast_lanes``); it writes each
pair of geometries whose boxes overlap in some lane, with those lanes, and the exact test of
``robots/fast_kernel.py`` (numba, scalar) decides each such pair on that lane's rows.

Why C: the same loops written in numba ran at scalar speed or slower (measured 2026-12-22 on
this machine: 0.30 M states/s against 0.30 state by state). numba cannot say that two arrays
do not overlap, so LLVM's loop vectoriser guards each loop over 8 lanes with run-time alias
checks that cost more than the loop, and vectorises only loops of a run-time count (fixed
counts are unrolled first, and numba leaves the SLP vectoriser off); libm's cos and sin are
calls, one lane at a time. In C, ``restrict`` and ``#pragma omp simd`` make every lane loop
one vector loop (``bench collision`` counts the packed instructions in the built library).

The verdicts are the state-by-state kernel's: the same states (an edge's n + 1, each checked
unless a collision ends the edge), each pose by the same arithmetic in the same order
(-ffp-contract=off: no fused multiply-adds), the joints' cos and sin from a polynomial
within 2.3e-16 of libm's (tests/test_fast_lanes.py), the boxes grown by 1e-9 m so that the
last bit can only add a candidate, never spare one. A collision ends the edge at the end of
its batch: a colliding edge may count up to LANES - 1 states more than the scalar kernel
(``checked`` counts the states computed). The order: the edge's end alone (state by state:
an edge whose end collides costs one state), then the others in bisection order (ever finer
halves), LANES at a time -- the first batch spreads over the whole edge.

Without the library (no C compiler, or built for another source or processor) every edge goes
state by state, as before: :data:`AVAILABLE` says which; ``FastChecker`` keeps lanes off then,
and where BIMANUAL_LANES=0 is set (:data:`ENABLED`).
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from numba import types

from robots import fast_kernel as K
from robots.jit import njit

LANES = 8  # states a batch (robots/lanes.c's LANES): two AVX2 registers of doubles per row
MIN_STATES = 4  # an edge of fewer states goes state by state
CANDIDATES = 512  # (pair, lanes) candidates a batch may write by default; more: the edge goes state by state
L_P, L_COLS = 9, 18  # a geometry's lane rows: rotation 0-8, position 9-11, box low 12-14, high 15-17

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "lanes.c"
FLAGS = ["-O3", "-march=native", "-fopenmp-simd", "-ffp-contract=off", "-fno-math-errno", "-fno-trapping-math", "-fPIC", "-shared"]
SYMBOL = "bm_lanes_batch"


def library_path() -> Path:
    """``robots/_lanes_<hash>.so``: the hash covers the source, the flags and this processor
    (-march=native), so a build is never used for another of them."""
    import llvmlite.binding as llvm

    key = SOURCE.read_bytes() + " ".join(FLAGS).encode() + llvm.get_host_cpu_name().encode()
    return HERE / f"_lanes_{hashlib.sha256(key).hexdigest()[:12]}.so"


def build() -> Path:
    """Compile robots/lanes.c for this processor and remove builds of older sources."""
    out = library_path()
    cc = os.environ.get("CC", "cc")
    tmp = out.with_suffix(".tmp")
    subprocess.run([cc, *FLAGS, "-o", str(tmp), str(SOURCE), "-lm"], check=True, capture_output=True, text=True)
    tmp.replace(out)
    for old in HERE.glob("_lanes_*.so"):
        if old != out:
            old.unlink()
    return out


def vector_instructions() -> tuple[int, int] | None:
    """(packed AVX double instructions on ymm registers, scalar double ones) in the built
    library's machine code, by objdump; None without the library or objdump."""
    import re
    import shutil

    path = library_path()
    if not path.is_file() or shutil.which("objdump") is None:
        return None
    text = subprocess.run(["objdump", "-d", "--no-show-raw-insn", str(path)], capture_output=True, text=True, check=False).stdout
    return len(re.findall(r"\bv\w+pd\s+[^\n]*%ymm", text)), len(re.findall(r"\bv\w+sd\s", text))


def _load() -> bool:
    """Make SYMBOL known to numba's linker: the library's, or (without a build) a function that
    answers -2 -- never called then, since FastChecker keeps lanes off, but the kernels that
    call it still compile and their cached code stays the same."""
    import llvmlite.binding as llvm

    path = library_path()
    if path.is_file():
        try:
            llvm.load_library_permanently(str(path))
            return True
        except RuntimeError:
            pass
    llvm.add_symbol(SYMBOL, ctypes.cast(_NOT_BUILT, ctypes.c_void_p).value)
    return False


_NOT_BUILT = ctypes.CFUNCTYPE(ctypes.c_int64)(lambda: -2)
AVAILABLE = _load()
#: FastChecker's default: the lanes where built, unless BIMANUAL_LANES=0 (to compare, or to rule them out)
ENABLED = AVAILABLE and os.environ.get("BIMANUAL_LANES", "1") != "0"

_f8 = types.CPointer(types.float64)
_i8 = types.CPointer(types.int64)
_batch = types.ExternalFunction(
    SYMBOL,
    types.int64(
        _f8, types.int64, _i8, _i8, _i8, _i8, _f8, _f8, _f8, _i8, _i8, _f8, _f8, _f8, _f8, _f8, _f8, _f8,
        types.int64, _i8, _i8, types.int64, _i8, _i8, _i8, _i8, _f8, _f8, _i8, _i8, types.int64, _f8, _i8, _i8,
        types.CPointer(types.uint8), types.int64, _i8, types.int64,
    ),
)  # fmt: skip


@njit(cache=True)
def fill_still(G, lo, hi, still, n_grouped, L, LB, glo, ghi, na):
    """The still geometries' lane rows (slots from n_grouped on) and the still bodies' box
    (LB[na]): the same in every lane, copied once per set-up."""
    for x in range(still.shape[0]):
        g = still[x]
        s = n_grouped + x
        for c in range(L_P + 3):
            L[s, c, :] = G[g, c]
        for a in range(3):
            L[s, 12 + a, :] = lo[g, a] - 1e-9
            L[s, 15 + a, :] = hi[g, a] + 1e-9
    for a in range(3):
        LB[na, a, :] = glo[na, a] - 1e-9
        LB[na, 3 + a, :] = ghi[na, a] + 1e-9


@njit(cache=True)
def first_colliding(
    Q, jtype, jaxis, G, lo, hi, grid, cells, items, stamp, token, active,
    anc_joint, anc_col, anc_par, grp_start, grp_items, tree_start, tree_items, gpairs, gp_start, gp_items,
    preR, prep, relR, relp, slot, L, LB, LT, LA, cap,
):  # fmt: skip
    """(the first row of Q that collides, -1 none, -2 more than ``cap`` candidates in a batch:
    check them state by state; states computed). Q: states (rows: the plan's columns), LANES at
    a time; the plan's set-up done and free, the still rows in L and LB filled. Every lane of a
    batch is decided, so the first colliding row is the first of the first batch that has one."""
    n, ncols = Q.shape
    Qm = np.empty((ncols, LANES))
    cand = np.empty(3 * cap, dtype=np.int64)
    m = G.shape[0]
    checked = 0
    for b0 in range(0, n, LANES):
        nl = min(LANES, n - b0)
        for lane in range(LANES):  # a short last batch repeats its first state
            r = b0 + lane if lane < nl else b0
            for i in range(ncols):
                Qm[i, lane] = Q[r, i]
        checked += nl
        k = _batch(
            Qm.ctypes, anc_joint.shape[0], anc_joint.ctypes, anc_col.ctypes, anc_par.ctypes, jtype.ctypes,
            jaxis.ctypes, preR.ctypes, prep.ctypes, grp_start.ctypes, grp_items.ctypes, G.ctypes, relR.ctypes, relp.ctypes,
            L.ctypes, LB.ctypes, LT.ctypes, LA.ctypes, tree_start.shape[0] - 1, tree_start.ctypes, tree_items.ctypes,
            gpairs.shape[0], gpairs.ctypes, gp_start.ctypes, gp_items.ctypes, slot.ctypes, lo.ctypes, hi.ctypes,
            cells.ctypes, items.ctypes, items.shape[0], grid.ctypes, stamp.ctypes, token.ctypes, active.ctypes, m,
            cand.ctypes, cap,
        )  # fmt: skip
        if k < 0:
            return -2, checked
        best = nl
        for x in range(k):
            e, h, bits = cand[3 * x], cand[3 * x + 1], cand[3 * x + 2]
            for lane in range(best):
                if (bits >> lane) & 1:
                    for c in range(L_P + 3):
                        G[e, c] = L[slot[e], c, lane]
                        if slot[h] >= 0:
                            G[h, c] = L[slot[h], c, lane]
                    if K._exact(G, e, h):
                        best = lane
                        break
        if best < nl:
            return b0 + best, checked
    return -1, checked


@njit(cache=True)
def edge_states(qa, qb, steps, n_steps):
    """The states ``steps`` (of n_steps) of the edge qa -> qb as rows, by the state-by-state
    kernel's arithmetic (u = step / n_steps; qa + u (qb - qa))."""
    Q = np.empty((steps.shape[0], qa.shape[0]))
    for r in range(steps.shape[0]):
        u = steps[r] / n_steps
        for i in range(qa.shape[0]):
            Q[r, i] = qa[i] + u * (qb[i] - qa[i])
    return Q


def main() -> int:
    """Build the library for this source and processor (``make`` runs this)."""
    t0 = time.perf_counter()
    path = library_path()
    if path.is_file():
        print(f"lanes kernel already built: {path.relative_to(HERE.parent)}")
        return 0
    try:
        path = build()
    except (OSError, subprocess.CalledProcessError) as exc:  # no compiler: every edge state by state
        detail = getattr(exc, "stderr", "") or exc
        print(f"warning: could not build robots/lanes.c ({detail}); edges are checked state by state (slower)", file=sys.stderr)
        return 0
    print(f"lanes kernel built in {time.perf_counter() - t0:.1f} s: {path.relative_to(HERE.parent)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
