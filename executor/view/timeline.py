"""The per-arm timeline of a run as PNG (matplotlib): planning and motion phases, coloured by strategy.

The same picture as the replay page's: each step is its planning (wall-clock, light)
followed by its motion (simulated, solid); a sequential step shows one arm moving
after the other, a parallel or joint step both at once.
"""

from __future__ import annotations

from pathlib import Path

COLORS = {"parallel": "#2e7d32", "joint": "#1565c0", "sequential": "#ef6c00", "single": "#6d4c41", "hand": "#8d8d8d"}
FAILED = "#c62828"


def phases(steps: list[dict]) -> list[dict]:
    """Each step's planning and per-arm motion intervals on the page's clock (planning then motion)."""
    out, t = [], 0.0
    for s in sorted(steps, key=lambda s: s["index"]):
        plan0, plan1 = t, t + float(s.get("planning_s") or 0.0)
        t0 = float(s.get("t_start_s") or 0.0)
        motion = {side: (plan1 + a - t0, plan1 + b - t0) for side, (a, b) in (s.get("motion_by_arm") or {}).items()}
        end = plan1 + max(0.0, float(s.get("t_end_s") or 0.0) - t0)
        out.append({"step": s, "plan": (plan0, plan1), "motion": motion, "end": end})
        t = end
    return out


def draw_timeline(steps: list[dict], path: str | Path, title: str = "run") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    ph = phases(steps)
    total = ph[-1]["end"] if ph else 0.0
    fig, ax = plt.subplots(figsize=(12, 2.4), dpi=120)
    for row, side in enumerate(("right", "left")):
        for p in ph:
            s = p["step"]
            color = COLORS.get(s.get("strategy", ""), "#555555")
            if side in (s.get("arms") or []) and p["plan"][1] > p["plan"][0]:
                ax.broken_barh([(p["plan"][0], p["plan"][1] - p["plan"][0])], (row - 0.3, 0.6), color=color, alpha=0.35, lw=0)
            if side in p["motion"]:
                a, b = p["motion"][side]
                ax.broken_barh([(a, b - a)], (row - 0.4, 0.8), color=color, lw=0)
            if s.get("status") != "ok" and side in (s.get("arms") or []):
                ax.broken_barh([(p["plan"][0], p["end"] - p["plan"][0])], (row - 0.45, 0.9), facecolor="none", edgecolor=FAILED, lw=1.5)
    ax.set_yticks([0, 1], ["right", "left"])
    ax.set_xlim(0, max(total, 1e-3))
    ax.set_ylim(-0.6, 1.6)
    ax.set_xlabel("time [s]: each step's planning (wall-clock, light) then its motion (simulated, solid)")
    used = [k for k in COLORS if any(p["step"].get("strategy") == k for p in ph)]
    ax.legend(
        handles=[Patch(color=COLORS[k], label=k) for k in used],
        loc="upper center",
        bbox_to_anchor=(0.5, 1.32),
        ncol=len(used) or 1,
        frameon=False,
    )
    ax.set_title(f"{title}: per-arm timeline", loc="left", fontsize=10)
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
