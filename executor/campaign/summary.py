"""``bimanual campaign report``: a results database as tables and plots.

Rows are grouped by the target and every run option that takes more than one value in the
database (or by ``--by``); per group: the runs, success with its Wilson 95 % interval, the
median and p95 of planning, smoothing and motion time (over the successful runs, and
planning also over all runs, a failure counted at the time it took), and the outcomes.
"""

from __future__ import annotations

import json
import math
from collections import Counter, defaultdict
from pathlib import Path

from executor.bench import percentile
from executor.errors import UsageError
from robots.textio import write_atomic

Z95 = 1.959963984540054


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a success rate k/n (95 % by default)."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    d = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, centre - half), min(1.0, centre + half))


def _param(row: dict, name: str):
    if name in ("target", "kind", "seed", "campaign", "status"):
        value = row[name]
        return Path(value).stem if name == "target" and row["kind"] == "task" else value
    return row["params"].get(name)


def varying(rows: list[dict]) -> list[str]:
    """The parameters that take more than one value (the target first)."""
    names = ["campaign", "target", *sorted({k for r in rows for k in r["params"]})]
    return [n for n in names if len({json.dumps(_param(r, n)) for r in rows}) > 1 or n == "target"]


def groups(rows: list[dict], by: list[str]) -> list[dict]:
    buckets: dict[tuple, list[dict]] = defaultdict(list)
    for r in rows:
        buckets[tuple(_param(r, n) for n in by)].append(r)
    out = []
    for key, members in sorted(buckets.items(), key=lambda kv: json.dumps(kv[0], default=str)):
        ok = [r for r in members if r["success"]]
        k, n = len(ok), len(members)
        lo, hi = wilson(k, n)
        fig = {
            "group": dict(zip(by, key, strict=True)),
            "runs": n,
            "success": k,
            "success_rate": k / n,
            "wilson_low": lo,
            "wilson_high": hi,
        }
        for name in ("planning_s", "smoothing_s", "motion_s"):
            values = [r[name] for r in ok if r[name] is not None]
            fig[f"{name}_median"], fig[f"{name}_p95"] = percentile(values, 50), percentile(values, 95)
        every = [r["planning_s"] for r in members if r["planning_s"] is not None]  # a run refused before planning has none
        fig["planning_s_median_all"] = percentile(every, 50)
        fig["statuses"] = dict(Counter(r["status"] for r in members))
        fig["retried"] = sum(r["attempts"] > 1 for r in members)
        out.append(fig)
    return out


def _cell(v: float, spec: str = ".3f") -> str:
    return format(v, spec) if isinstance(v, float) and math.isfinite(v) else "–"


def markdown(rows: list[dict], by: list[str], source: str) -> str:
    gs = groups(rows, by)
    campaigns = sorted({r["campaign"] for r in rows})
    versions = sorted({r["code_version"].split()[0] for r in rows})
    lines = [
        f"# Campaign report: {', '.join(campaigns)}",
        "",
        f"{len(rows)} runs from `{source}`; code {', '.join(v[:12] for v in versions)}. Success with its Wilson 95 % interval; "
        "times are medians and 95th percentiles over the successful runs [s] (planning also over all runs).",
        "",
        "| "
        + " | ".join(by)
        + " | runs | success | 95 % interval | planning median | p95 | all runs | smoothing median | p95 | motion median | p95 | outcomes |",
        "|" + "---|" * (len(by) + 11),
    ]
    for g in gs:
        outcomes = ", ".join(f"{k} {v}" for k, v in sorted(g["statuses"].items())) + (f"; {g['retried']} retried" if g["retried"] else "")
        lines.append(
            "| " + " | ".join(str(g["group"][n]) for n in by) + f" | {g['runs']} | {g['success_rate']:.0%} | "
            f"{_cell(g['wilson_low'], '.0%')}–{_cell(g['wilson_high'], '.0%')} | {_cell(g['planning_s_median'])} | {_cell(g['planning_s_p95'])} | "
            f"{_cell(g['planning_s_median_all'])} | {_cell(g['smoothing_s_median'])} | {_cell(g['smoothing_s_p95'])} | "
            f"{_cell(g['motion_s_median'], '.2f')} | {_cell(g['motion_s_p95'], '.2f')} | {outcomes} |"
        )
    return "\n".join(lines) + "\n"


def plots(rows: list[dict], by: list[str], out: Path) -> list[Path]:
    """Box plots of planning and motion time per group; success against the deadline where
    the deadline varies."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    gs = groups(rows, by)
    labels = ["\n".join(f"{v}" for v in g["group"].values()) for g in gs]
    for name, title in (("planning_s", "planning [s]"), ("motion_s", "executed motion [s]")):
        data = [
            [r[name] for r in rows if r["success"] and r[name] is not None and all(_param(r, n) == g["group"][n] for n in by)] for g in gs
        ]
        if not any(data):
            continue
        fig, ax = plt.subplots(figsize=(max(5.0, 1.1 * len(gs) + 2), 4.2))
        ax.boxplot([d or [float("nan")] for d in data], showfliers=True)
        ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=8)
        ax.set_ylabel(title)
        ax.set_title(f"{title} per {' / '.join(by)} (successful runs)")
        if name == "planning_s" and all(min(d) > 0 for d in data if d):
            ax.set_yscale("log")
        ax.grid(axis="y", alpha=0.3)
        fig.tight_layout()
        path = out / f"{name.removesuffix('_s')}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    deadlines = sorted({r["params"].get("deadline_s") for r in rows if r["params"].get("deadline_s") is not None})
    if len(deadlines) > 1:
        rest = [n for n in by if n != "deadline_s"]
        fig, ax = plt.subplots(figsize=(6, 4))
        for key in sorted({tuple(_param(r, n) for n in rest) for r in rows}, key=str):
            xs, ys, lo, hi = [], [], [], []
            for d in deadlines:
                sel = [r for r in rows if r["params"].get("deadline_s") == d and tuple(_param(r, n) for n in rest) == key]
                if sel:
                    k = sum(r["success"] for r in sel)
                    w = wilson(k, len(sel))
                    xs.append(d), ys.append(k / len(sel)), lo.append(k / len(sel) - w[0]), hi.append(w[1] - k / len(sel))
            ax.errorbar(xs, ys, yerr=[lo, hi], marker="o", capsize=3, label=" / ".join(str(v) for v in key))
        ax.set_xscale("log")
        ax.set_xlabel("deadline [s]")
        ax.set_ylabel("success (Wilson 95 %)")
        ax.set_ylim(-0.02, 1.02)
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = out / "success_vs_deadline.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written


def report(db: str, out: str | None, json_file: str | None, by: str | None) -> int:
    from executor.campaign.store import Store

    store = Store(db, create=False)
    rows = store.rows()
    store.close()
    if not rows:
        raise UsageError(f"{db}: holds no runs yet")
    names = varying(rows)
    chosen = [n.strip() for n in by.split(",") if n.strip()] if by else names
    known = {"campaign", "target", "kind", "seed", "status"} | {k for r in rows for k in r["params"]}
    for n in chosen:
        if n not in known:
            raise UsageError(f"--by {n}: not a parameter of these runs; they have {', '.join(sorted(known))}")
    text = markdown(rows, chosen, db)
    print(text, end="")
    if out:
        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        pictures = plots(rows, chosen, folder)
        write_atomic(folder / "report.md", text + "".join(f"\n![{p.stem}]({p.name})\n" for p in pictures))
        print(f"\nreport written to {folder / 'report.md'}" + (f" with {', '.join(p.name for p in pictures)}" if pictures else ""))
    if json_file:
        write_atomic(json_file, json.dumps({"database": db, "by": chosen, "groups": groups(rows, chosen)}, indent=2) + "\n")
    return 0
