import math

import numpy as np


def ratio(ours: float, theirs: float) -> str:
    if not ours or not math.isfinite(ours):
        return "-"
    return f"{theirs / ours:,.0f}x faster" if theirs >= ours else f"{ours / theirs:.1f}x slower"


def percentile(values, p: float) -> float:
    """The p-th percentile, NaN for no values (a case or group with no successful run)."""
    return float(np.percentile(values, p)) if len(values) else float("nan")


def add_searches(p) -> None:
    """``--searches N`` of a benchmark that runs tasks, as run's (executor/settings.py)."""
    from executor.argtypes import positive_int
    from executor.settings import DEFAULT_SEARCHES

    p.add_argument("--searches", type=positive_int, default=None,
                   help=f"as run --searches: a detouring motion searched this many times, the shortest run [default: {DEFAULT_SEARCHES}]")  # fmt: skip
