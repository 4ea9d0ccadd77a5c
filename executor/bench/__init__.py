import math

import numpy as np


def ratio(ours: float, theirs: float) -> str:
    if not ours or not math.isfinite(ours):
        return "-"
    return f"{theirs / ours:,.0f}x faster" if theirs >= ours else f"{ours / theirs:.1f}x slower"


def percentile(values, p: float) -> float:
    """The p-th percentile, NaN for no values (a case or group with no successful run)."""
    return float(np.percentile(values, p)) if len(values) else float("nan")
