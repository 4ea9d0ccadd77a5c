"""What ``bimanual run`` prints of a report: the step table, the two-hand lines, the physics
measurements (the report itself, its totals and JSON: executor/report.py)."""

from __future__ import annotations

from pathlib import Path

from executor.report import PLACE_TOLERANCE, RunReport


def where(file: str, line: int, task: str) -> str:
    """A step's line, with its file's name when it comes from an included script."""
    return str(line) if not file or Path(file).resolve() == Path(task).resolve() else f"{Path(file).name}:{line}"


def clip(text: str, width: int) -> str:
    """At most ``width`` characters, an ellipsis where cut (a cut name never reads as another)."""
    return text if len(text) <= width else text[: width - 1] + "…"


def step_table(report: RunReport) -> str:
    """The run's steps as a table, then its totals."""
    out = [
        f"{'step':>4s} {'line':>4s}  {'operation':40s} {'strategy':10s} {'plan L/R [s]':>13s} {'plan [s]':>8s} {'exec [s]':>8s}  status  reason"
    ]
    for s in report.steps:
        if "both" in s.planning_s_by_arm:
            lr = f"14-DOF {s.planning_s_by_arm['both']:.2f}"
        elif s.planning_s_by_arm:
            lr = "/".join(f"{s.planning_s_by_arm.get(a, 0.0):.2f}" for a in ("left", "right"))
        else:
            lr = "-"
        strat = s.strategy + ("*" if s.escalated_from else "")
        line = where(s.file, s.line, report.task)
        out.append(
            f"{s.index:4d} {line:>4s}  {clip(s.op, 40):40s} {strat:10s} {lr:>13s} {s.planning_s:8.3f} {s.execution_s:8.2f}  {s.status:6s}  {clip(s.reason, 90)}"
        )
        if s.status != "ok" and s.message:
            out.append(f"{'':11s}{s.message}")
    t = report.totals()
    out.append("")
    out.append(
        f"totals: {t['steps']} steps, {t['failed']} failed, {t['collisions']} collisions; planning {t['planning_s']:.2f} s, motion {t['execution_s']:.2f} s, wall {t['wall_s']:.1f} s"
    )
    for name, v in t["by_strategy"].items():
        if v["steps"]:
            out.append(f"  {name:10s} {v['steps']:3d} steps  planning {v['planning_s']:7.2f} s  motion {v['execution_s']:7.2f} s")
    if any(s.escalated_from for s in report.steps):
        out.append("  * escalated: the first strategy failed, see the report's escalated_from and message")
    return "\n".join(out)


def two_hands_lines(report: RunReport) -> list[str]:
    """Lines on hand-overs and closed-chain motions (empty when the run had none)."""
    out = [
        f"hand-over, line {s.line}: {s.op}; the object changed hands at t = {s.transfer_t_s:.2f} s"
        for s in report.steps
        if s.transfer_t_s is not None
    ]
    chain = [s for s in report.steps if s.chain_error_mm is not None]
    if chain:
        mm = max(s.chain_error_mm or 0.0 for s in chain)
        deg = max(s.chain_error_deg or 0.0 for s in chain)
        out.append(
            f"closed chain (both hands on one object) in {len(chain)} step{'s' if len(chain) != 1 else ''}: the hands' relative pose "
            f"was off by at most {mm:.2g} mm and {deg:.2g} deg at any executed sample (limit 1 mm, 0.5 deg)"
        )
    return out


def physics_lines(report: RunReport) -> list[str]:
    """--sim physics: per step what MuJoCo measured, each placed object's final error, the totals."""
    phys = report.physics
    if phys is None:
        return []
    out = [f"physics ({'compensated' if phys['compensate'] else 'not compensated'}"
           f"{', ideal grasps: objects welded to the hand (an ablation)' if phys.get('grasp') == 'weld' else ''}): per step the largest TCP error planned vs measured, slip, unintended contacts, pushes",
           f"{'step':>4s}  {'TCP L [mm]':>10s} {'TCP R [mm]':>10s} {'slip [mm]':>9s} {'contacts':>8s} {'pushed':>6s}"]  # fmt: skip
    contacts = drops = 0
    for st in report.steps:
        p = st.physics
        if p is None:
            continue
        tcp = {s: p["tcp_error"].get(s, {}).get("max_mm") for s in ("left", "right")}
        slip = max(p["slip_mm"].values(), default=0.0)
        contacts += len(p["contacts"])
        drops += "dropped" in st.message
        out.append(
            f"{st.index:4d}  {_mm(tcp['left']):>10s} {_mm(tcp['right']):>10s} {slip:9.1f} {len(p['contacts']):8d} {len(p['pushed']):6d}"
            + "".join(f"\n      contact at t = {c['t_s']:.2f} s: {c['link']} <-> {c['other']}" for c in p["contacts"])
            + "".join(
                f"\n      pushed: {q['object']} by {', '.join(q['by']) or 'something'}, {q['moved_mm']:.0f} mm, {q['turned_deg']:.0f} deg"
                for q in p["pushed"]
            )
        )
    placed = phys["placements"]
    ok = [n for n, e in placed.items() if e["error_mm"] <= PLACE_TOLERANCE[0] and e["error_deg"] <= PLACE_TOLERANCE[1]]
    if placed:
        out.append(
            "placements (final error against the target: position of the centre, rotation modulo the object's symmetries and the 15 deg turns a place may choose):"
        )
        for n, e in sorted(placed.items(), key=lambda kv: -kv[1]["error_mm"]):
            flag = "" if n in ok else "  <- beyond 5 mm / 3 deg"
            out.append(f"  {n:12s} {e['error_mm']:6.2f} mm {e['error_deg']:6.2f} deg{flag}")
        worst_mm = max(e["error_mm"] for e in placed.values())
        worst_deg = max(e["error_deg"] for e in placed.values())
        out.append(f"placed: {len(ok)} of {len(placed)} within 5 mm and 3 deg (largest {worst_mm:.1f} mm, {worst_deg:.1f} deg)")
    rt = phys.get("realtime_factor")
    out.append(f"physics: {drops} drops, {contacts} unintended contacts; {phys['physical_s']:.1f} s simulated in {phys['wall_s']:.1f} s of wall time"
               + (f" ({rt:.1f}x real time)" if rt else ""))  # fmt: skip
    return out


def _mm(v) -> str:
    return "-" if v is None else f"{v:.1f}"
