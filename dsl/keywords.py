"""The language's keywords, and the "did you mean" for a misspelt one (`grap`, `lfet`, `paralel`)."""

from __future__ import annotations

KEYWORDS = (
    "scene", "robot", "start", "grab", "place", "at", "on", "move", "to", "home", "retreat", "let", "include", "for", "in",
    "move_both", "using", "within", "zip", "objects", "of", "type", "nearest", "slots", "left", "right", "open", "close",
    "parallel", "joint", "sequential", "handover", "from", "grab_both", "place_both",
)  # fmt: skip


def edit_distance(a: str, b: str) -> int:
    """Optimal string alignment distance: insertions, deletions, substitutions, adjacent swaps."""
    d = [[0] * (len(b) + 1) for _ in range(len(a) + 1)]
    for i in range(len(a) + 1):
        d[i][0] = i
    for j in range(len(b) + 1):
        d[0][j] = j
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            cost = a[i - 1] != b[j - 1]
            d[i][j] = min(d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                d[i][j] = min(d[i][j], d[i - 2][j - 2] + 1)
    return d[-1][-1]


def closest(word: str, candidates=KEYWORDS) -> str | None:
    """The candidate one or two edits away (one for short words), nearest first, same length preferred."""
    if word in candidates or len(word) < 2:
        return None
    limit = 1 if len(word) <= 4 else 2
    scored = sorted((edit_distance(word, c), abs(len(c) - len(word)), c) for c in candidates)
    best = scored[0] if scored else None
    return best[2] if best and best[0] <= limit else None
