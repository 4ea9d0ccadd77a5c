import math


def ratio(ours: float, theirs: float) -> str:
    if not ours or not math.isfinite(ours):
        return "-"
    return f"{theirs / ours:,.0f}x faster" if theirs >= ours else f"{ours / theirs:.1f}x slower"
