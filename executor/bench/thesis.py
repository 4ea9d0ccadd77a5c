"""The thesis' experiments by its own protocols, as one campaign (issue 22.3).

  4.2  one arm at the table: random carafe positions, a grasp every 30 deg
  4.4  obstacle cases 1-4: the tea box among obstacles, the set-up shifted at random
  4.7  the shelf: the tea box between glass and carafe on a board
  5.3/5.4  22 cubes: 14 DOF without / with the wall and 2 x 7 with it, transit and
       transfer paths, 60 s and 120 s deadlines
  5.6  the crossing: 14 DOF (joint) against 2 x 7 planned in parallel, executed in turn
  6.1  the DLR logo: per strategy (auto = fig. 5.9, and each one forced)

Every table is printed thesis | ours | ratio, and every finding the thesis draws from it
is stated and marked confirmed, refuted or not reproduced, with our numbers. The runs are
one campaign (Ray; --address for a cluster), so --db keeps them and a second call only
adds what is missing. Conditions that differ are said under each table.
"""

from __future__ import annotations

import math
import statistics
import tempfile
import time
from collections import Counter
from pathlib import Path

from executor.argtypes import PROJECT, positive_int

HELP = "the thesis' tables 4.2-6.1 by its 100-run protocols, as a Ray campaign: thesis | ours | ratio, findings checked"

ONE_ARM = ["one_arm_table", "obstacles_case1", "obstacles_case2", "obstacles_case3", "obstacles_case4", "shelf"]
CUBES = ["cubes_14dof_transit", "cubes_14dof_wall_transit", "cubes_2x7_transit", "cubes_14dof_transfer", "cubes_14dof_wall_transfer",
         "cubes_2x7_transfer"]  # fmt: skip
DEADLINES = [60.0, 120.0]
# thesis 4.2, 4.4, 4.7: mean / min / max of planning incl. smoothing and execution in simulation [s], trajectory length [configurations]
T4 = {"one_arm_table": (11.97, 5.55, 25.02, 89), "obstacles_case1": (16.78, 5.95, 49.60, 125), "obstacles_case2": (14.26, 6.07, 38.36, 100),
      "obstacles_case3": (16.95, 6.34, 44.64, 119), "obstacles_case4": (22.06, 10.09, 45.64, 75), "shelf": (42.00, 13.19, 99.10, 186)}  # fmt: skip
# thesis 5.3 / 5.4: (set-up, deadline) -> transit plan, transit motion, transfer plan, transfer motion [s], success transit, transfer
T5 = {("14 DOF without wall", 120): (27.54, 1.62, 25.39, 1.93, 0.912, 1.0), ("14 DOF without wall", 60): (23.57, 1.16, 26.21, 1.91, 0.79, 0.97),
      ("14 DOF with wall", 120): (27.21, 1.86, 24.48, 1.88, 0.936, 1.0), ("14 DOF with wall", 60): (24.08, 1.26, 25.36, 1.74, 0.821, 0.975),
      ("2 x 7 DOF with wall", 60): (17.35, 0.75, 16.73, 0.74, 1.0, 1.0)}  # fmt: skip
T5_CASES = {"14 DOF without wall": ("cubes_14dof_transit", "cubes_14dof_transfer"), "14 DOF with wall": ("cubes_14dof_wall_transit", "cubes_14dof_wall_transfer"),
            "2 x 7 DOF with wall": ("cubes_2x7_transit", "cubes_2x7_transfer")}  # fmt: skip
# thesis 5.6, all paths: planning, motion per pair [s]
T56 = {"joint": (19.48, 3.89), "sequential": (14.73, 7.45)}
# thesis 6.1: planning per path [s] of each kind, and the whole task [s] (on the real robot)
T61 = {"transit parallel": 23.86, "transfer parallel": 18.45, "transfer sequential": 19.02, "joint": 26.34, "total": 483.5}
STRATEGIES = ["auto", "joint", "parallel", "sequential"]


def add_arguments(p) -> None:
    p.add_argument("--runs", type=positive_int, default=10, help="runs per scenario and setting [default: 10; the thesis: 100]")
    p.add_argument("--address", metavar="auto|HOST:PORT", help="a Ray cluster [default: a local Ray]")
    p.add_argument("--workers", type=positive_int, help="CPUs of the local Ray [default: all]")
    p.add_argument(
        "--db", metavar="RESULTS.sqlite", help="keep the runs here (a second call adds only what is missing) [default: a temporary file]"
    )
    p.add_argument(
        "--markdown", metavar="FILE", help="also write the tables, findings and a plot (beside it) as Markdown, e.g. docs/THESIS.md"
    )


def campaign(runs: int):
    from executor.campaign.spec import CampaignSpec, grid

    seeds = list(range(1, runs + 1))
    spec = CampaignSpec("thesis", PROJECT / "executor" / "bench" / "thesis.py")
    spec.runs = (grid({"case": ONE_ARM}, seeds, {})
                 + grid({"case": CUBES}, seeds, {"deadline_s": DEADLINES})
                 + grid({"task": [str(PROJECT / "tasks" / "crossing.task")]}, seeds, {"strategy": ["joint", "sequential"]})
                 + grid({"task": [str(PROJECT / "tasks" / "dlr_logo.task")]}, seeds, {"strategy": STRATEGIES}))  # fmt: skip
    return spec


def run(args):
    from executor.campaign.engine import run_campaign
    from executor.campaign.store import Store
    from executor.errors import check_output_paths

    check_output_paths(markdown=args.markdown)
    spec = campaign(args.runs)
    with tempfile.TemporaryDirectory(prefix="bimanual-thesis-") as tmp:
        store = Store(args.db or Path(tmp) / "thesis.sqlite")
        t0 = time.perf_counter()
        code = run_campaign(spec, store, address=args.address, workers=args.workers)
        wall = time.perf_counter() - t0
        keys = {r.key for r in spec.runs}
        rows = [r for r in store.rows() if r["key"] in keys]
        store.close()
    tables = Tables(rows, args.runs)
    text = tables.markdown(wall, args)
    print(text)
    if args.markdown:
        out = Path(args.markdown)
        picture = out.with_name("thesis_planning.png")
        tables.plot(picture)
        out.write_text(text.replace("<!-- plot -->", f"![our planning times against the thesis' means]({picture.name})") + "\n")
        print(f"written to {out} and {picture}")
    if code:
        print(f"warning: the campaign lost runs (exit {code}); the tables count the rows it has")
    tables.figures["wall_s"] = wall
    return tables.figures, tables.thesis


def _mean(v: list[float]) -> float:
    return statistics.fmean(v) if v else float("nan")


def _med(v: list[float]) -> float:
    return statistics.median(v) if v else float("nan")


def _f(v: float, spec: str = ".3f") -> str:
    return format(v, spec) if isinstance(v, (int, float)) and math.isfinite(v) else "–"


def _ratio(thesis: float, ours: float) -> str:
    if not (math.isfinite(thesis) and math.isfinite(ours)) or ours <= 0:
        return "–"
    return f"{thesis / ours:,.0f}× faster" if thesis >= ours else f"{ours / thesis:.1f}× slower"


class Tables:
    """The thesis' tables and findings from a campaign's rows."""

    def __init__(self, rows: list[dict], runs: int) -> None:
        self.rows, self.runs = rows, runs
        self.figures: dict[str, float] = {}
        self.thesis: dict[str, float] = {}
        self.verdicts: list[str] = []

    def sel(self, target: str, **params) -> list[dict]:
        return [r for r in self.rows if Path(r["target"]).stem == target and all(r["params"].get(k) == v for k, v in params.items())]

    def finding(self, lines: list[str], claim: str, verdict: str, evidence: str) -> None:
        self.verdicts.append(verdict)
        lines.append(f"- **{verdict}** — thesis: {claim} — ours: {evidence}")

    @staticmethod
    def verdict(ok: bool | None) -> str:
        return "not reproduced" if ok is None else "confirmed" if ok else "refuted"

    # -- 4.2, 4.4, 4.7 -------------------------------------------------------------------
    def one_arm(self, lines: list[str]) -> None:
        lines += ["## Tables 4.2, 4.4, 4.7 — one arm: the table, the obstacle cases, the shelf", "",
                  "Thesis: mean, min and max of planning including smoothing and execution in simulation at 90°/s, over 100 runs; "
                  "ours: planning + smoothing + the executed motion of our timing, over the successful runs.", "",
                  "| scenario | runs | success | thesis mean [s] | ours mean [s] | ratio | thesis min–max | ours min–max | ours planning median [ms] | thesis length [configurations] | ours path [rad] |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
        stats = {}
        for case in ONE_ARM:
            rs = self.sel(case)
            ok = [r for r in rs if r["success"]]
            total = [r["planning_s"] + (r["motion_s"] or 0.0) for r in ok]
            plan = [r["planning_s"] for r in ok]
            length = [r["figures"].get("path_length_rad", float("nan")) for r in ok]
            mean, lo, hi, conf = T4[case]
            stats[case] = {"mean": _mean(total), "plan_mean": _med(plan), "plan_median": _med(plan), "plan_min": min(plan, default=float("nan")),
                           "plan_max": max(plan, default=float("nan")), "length": _med(length), "success": len(ok) / len(rs) if rs else float("nan")}  # fmt: skip
            s = stats[case]
            lines.append(f"| {case} | {len(rs)} | {_f(s['success'], '.0%')} | {mean:g} | {_f(s['mean'], '.2f')} | {_ratio(mean, s['mean'])} | "
                         f"{lo:g}–{hi:g} | {_f(min(total, default=float('nan')), '.2f')}–{_f(max(total, default=float('nan')), '.2f')} | "
                         f"{_f(1000 * s['plan_median'], '.1f')} | {conf} | {_f(s['length'], '.2f')} |")  # fmt: skip
            self.figures.update({f"{case}.{k}": v for k, v in s.items()})
            self.thesis[f"{case}.mean_s"] = mean
        lines += ["", "Findings:"]
        t = stats["one_arm_table"]
        spread = t["plan_max"] / t["plan_min"] if t["plan_min"] > 0 else float("nan")
        self.finding(lines, "the time varies widely with where the carafe stands (min 5.55 s, max 25.02 s: 4.5×; a narrow passage near the torso)",
                     self.verdict(spread >= 2.0), f"planning {1000 * t['plan_min']:.2f}–{1000 * t['plan_max']:.2f} ms, {spread:.1f}× from the easiest to the hardest position")  # fmt: skip
        c = {i: stats[f"obstacles_case{i}"] for i in range(1, 5)}
        self.finding(lines, "obstacles slow planning: case 1 (16.78 s) is slower than the free table (11.97 s)",
                     self.verdict(c[1]["plan_mean"] > t["plan_mean"]), f"case 1 {1000 * c[1]['plan_mean']:.2f} ms vs the table {1000 * t['plan_mean']:.2f} ms (medians)")  # fmt: skip
        fastest = min(c, key=lambda i: c[i]["plan_mean"])
        self.finding(lines, "case 2 (the right side of the target free) is the fastest of the four (14.26 s)", self.verdict(fastest == 2),
                     "fastest: case " + str(fastest) + " (" + ", ".join(f"case {i} {1000 * c[i]['plan_mean']:.2f} ms" for i in c) + ")")  # fmt: skip
        slowest = max(c, key=lambda i: c[i]["plan_mean"])
        self.finding(
            lines,
            "case 4 (the target surrounded: a narrow passage) is the slowest (22.06 s)",
            self.verdict(slowest == 4),
            f"slowest: case {slowest}",
        )
        shortest = min(c, key=lambda i: c[i]["length"])
        self.finding(lines, "case 4 has the shortest trajectories (75 configurations): few ways lead to the target", self.verdict(shortest == 4),
                     f"shortest median path: case {shortest} (" + ", ".join(f"{c[i]['length']:.2f}" for i in c) + " rad)")  # fmt: skip
        sh = stats["shelf"]
        table_worst = max(v["plan_mean"] for k, v in stats.items() if k != "shelf")
        self.finding(lines, "the shelf is far slower than every table case (42 s against 12–22 s)", self.verdict(sh["plan_mean"] > table_worst),
                     f"shelf {1000 * sh['plan_mean']:.1f} ms median against at most {1000 * table_worst:.2f} ms at the table ({sh['plan_mean'] / table_worst:.0f}×)")  # fmt: skip
        table_len = max(v["length"] for k, v in stats.items() if k != "shelf")
        self.finding(lines, "its paths are long (186 configurations): they pass the target and come back", self.verdict(sh["length"] > table_len),
                     f"median path {sh['length']:.2f} rad against at most {table_len:.2f} rad at the table")  # fmt: skip
        lines += ["", "Conditions that differ: OpenRAVE's planner on 2010 hardware against OMPL RRT-Connect after a straight line and an "
                  "over-the-top try, on the compiled collision core, on a shared 2-core machine; our deadlines are 1 s (table) and 10 s "
                  "(shelf), the thesis had none; the thesis' trajectory length counts configurations of its sampled trajectory, ours is "
                  "the joint-space length of the smoothed path; our positions are drawn where the IK finds a grasp at all.", ""]  # fmt: skip

    # -- 5.3 / 5.4 -----------------------------------------------------------------------
    def cubes(self, lines: list[str]) -> None:
        lines += ["## Tables 5.3 and 5.4 — 22 cubes: 14 DOF and 2 × 7 DOF, transit and transfer paths", "",
                  "Means over the successful paths; success per path (the thesis' (transit, transfer) column).", "",
                  "| set-up | deadline [s] | transit plan thesis / ours [s] | ratio | transit motion thesis / ours [s] | transfer plan thesis / ours [s] | ratio | transfer motion thesis / ours [s] | success thesis | success ours |",
                  "|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
        got = {}
        for (setup, deadline), th in T5.items():
            transit, transfer = T5_CASES[setup]
            a, b = self.sel(transit, deadline_s=float(deadline)), self.sel(transfer, deadline_s=float(deadline))
            oa, ob = [r for r in a if r["success"]], [r for r in b if r["success"]]
            g = {"transit_plan": _mean([r["planning_s"] for r in oa]), "transit_motion": _mean([r["motion_s"] for r in oa]),
                 "transfer_plan": _mean([r["planning_s"] for r in ob]), "transfer_motion": _mean([r["motion_s"] for r in ob]),
                 "transit_success": len(oa) / len(a) if a else float("nan"), "transfer_success": len(ob) / len(b) if b else float("nan"),
                 "transit_plan_median": _med([r["planning_s"] for r in oa]), "transit_motion_median": _med([r["motion_s"] for r in oa])}  # fmt: skip
            got[(setup, deadline)] = g
            key = f"{transit.removesuffix('_transit')}.{deadline:g}s"
            self.figures.update({f"{key}.{k}": v for k, v in g.items()})
            self.thesis.update({f"{key}.transit_plan": th[0], f"{key}.transfer_plan": th[2]})
            lines.append(f"| {setup} | {deadline} | {th[0]} / {_f(g['transit_plan'], '.4f')} | {_ratio(th[0], g['transit_plan'])} | {th[1]} / "
                         f"{_f(g['transit_motion'], '.2f')} | {th[2]} / {_f(g['transfer_plan'], '.4f')} | {_ratio(th[2], g['transfer_plan'])} | "
                         f"{th[3]} / {_f(g['transfer_motion'], '.2f')} | ({th[4]:.1%}, {th[5]:.1%}) | ({_f(g['transit_success'], '.1%')}, "
                         f"{_f(g['transfer_success'], '.1%')}) |")  # fmt: skip
        j, w = got[("14 DOF with wall", 60)], got[("2 x 7 DOF with wall", 60)]
        nw = got[("14 DOF without wall", 60)]
        lines += ["", "Findings:"]
        self.finding(lines, "planning 2 × 7 DOF is faster than 14 DOF (transit 17.35 s against 24.08 s with the wall)",
                     self.verdict(w["transit_plan_median"] < j["transit_plan_median"]),
                     f"{1000 * w['transit_plan_median']:.1f} ms against {1000 * j['transit_plan_median']:.1f} ms (medians)")  # fmt: skip
        all_ok = all(g["transit_success"] == 1.0 and g["transfer_success"] == 1.0 for g in got.values())
        self.finding(lines, "2 × 7 DOF succeeds more often (100 % against 82.1 % / 97.5 % at 60 s)",
                     self.verdict(None if all_ok else w["transit_success"] >= j["transit_success"]),
                     "every path of every set-up succeeded: no difference to see" if all_ok else
                     f"transit {w['transit_success']:.1%} against {j['transit_success']:.1%}")  # fmt: skip
        j120 = got[("14 DOF with wall", 120)]
        self.finding(lines, "a longer deadline (120 s) raises the 14-DOF success rate (82.1 % → 93.6 % transit)",
                     self.verdict(None if all_ok else j120["transit_success"] >= j["transit_success"]),
                     f"no path comes near either deadline (the slowest 14-DOF transit mean {1000 * j['transit_plan']:.1f} ms): the deadline does not matter here"
                     if all_ok else f"{j['transit_success']:.1%} → {j120['transit_success']:.1%}")  # fmt: skip
        ratio = j["transit_plan_median"] / nw["transit_plan_median"] if nw["transit_plan_median"] > 0 else float("nan")
        self.finding(
            lines,
            "the wall costs 14-DOF planning little (24.08 s with it, 23.57 s without)",
            self.verdict(0.67 <= ratio <= 1.5),
            f"with the wall {ratio:.2f}× the time without (medians)",
        )
        self.finding(lines, "2 × 7 paths execute faster (transit motion 0.75 s against 1.26 s)", self.verdict(w["transit_motion_median"] < j["transit_motion_median"]),
                     f"{w['transit_motion_median']:.2f} s against {j['transit_motion_median']:.2f} s (medians; 2 × 7: the slower arm)")  # fmt: skip
        lines += ["", "Conditions that differ: the thesis planned the whole 22-cube protocol per run (44 paths); a run of ours is one "
                  "seeded path of one cube pair (seed s: pair s mod 11), so its success is per path, the thesis' success per whole run "
                  "(5.4's last column: 13–100 %) has no counterpart; our requests' deadlines are the 60 s and 120 s of the thesis.", ""]  # fmt: skip

    # -- 5.6 -----------------------------------------------------------------------------
    def crossing(self, lines: list[str]) -> None:
        lines += ["## Table 5.6 — the crossing: 14 DOF against 2 × 7 DOF (planned in parallel, executed in turn)", "",
                  "Per two-arm step of tasks/crossing.task (mean over the steps of the successful runs).", "",
                  "| strategy | runs | success | planning thesis / ours [s] | ratio | motion thesis / ours [s] | ratio ours / thesis |",
                  "|---|---|---|---|---|---|---|"]  # fmt: skip
        got = {}
        for strategy, (plan, motion) in T56.items():
            rs = self.sel("crossing", strategy=strategy)
            steps = [s for r in rs if r["success"] for s in r["steps"] if s["strategy"] == strategy]
            g = {"plan": _mean([s["planning_s"] for s in steps]), "motion": _mean([s["motion_s"] for s in steps]), "plan_median": _med([s["planning_s"] for s in steps]),
                 "success": sum(r["success"] for r in rs) / len(rs) if rs else float("nan"),
                 "total": _mean([r["planning_s"] + r["motion_s"] for r in rs if r["success"]])}  # fmt: skip
            got[strategy] = g
            self.figures.update({f"crossing.{strategy}.{k}": v for k, v in g.items()})
            self.thesis.update({f"crossing.{strategy}.plan_s": plan, f"crossing.{strategy}.motion_s": motion})
            lines.append(f"| {strategy} | {len(rs)} | {_f(g['success'], '.0%')} | {plan} / {_f(g['plan'], '.4f')} | {_ratio(plan, g['plan'])} | "
                         f"{motion} / {_f(g['motion'], '.2f')} | {_f(g['motion'] / motion, '.2f')} |")  # fmt: skip
        j, s = got["joint"], got["sequential"]
        r = s["motion"] / j["motion"] if j["motion"] > 0 else float("nan")
        lines += ["", "Findings:"]
        self.finding(lines, "executing in turn takes about twice as long as together (7.45 s against 3.89 s: 1.9×)", self.verdict(1.5 <= r <= 2.5),
                     f"{s['motion']:.2f} s against {j['motion']:.2f} s: {r:.2f}×")  # fmt: skip
        self.finding(
            lines,
            "planning 2 × 7 is always shorter than 14 DOF (14.73 s against 19.48 s)",
            self.verdict(s["plan_median"] < j["plan_median"]),
            f"{1000 * s['plan_median']:.1f} ms against {1000 * j['plan_median']:.1f} ms (medians)",
        )
        d = (s["total"] - j["total"]) / j["total"] if j["total"] > 0 else float("nan")
        self.finding(lines, "in planning + motion the two are about equal (2 × 7 ahead by ~1 s of ~23 s): the choice hardly matters",
                     self.verdict(abs(d) <= 0.1), f"the whole task {s['total']:.2f} s in turn against {j['total']:.2f} s together ({d:+.0%}): "
                     "with planning in milliseconds the motion decides, and moving together wins")  # fmt: skip
        lines += ["", "Conditions that differ: the thesis drove each pair out and back by replaying its path backwards; our "
                  "crossing task plans every step, the way back too; its steps mix crossed and uncrossed pairs (the thesis' 'all paths' column).", ""]  # fmt: skip

    # -- 6.1 -----------------------------------------------------------------------------
    def logo(self, lines: list[str]) -> None:
        lines += ["## Table 6.1 — the DLR logo, per strategy", "",
                  "Thesis: planning per path of each kind on the real robot, and the whole task; ours: the mean planning of the steps of "
                  "that kind in the auto runs (fig. 5.9), and each strategy forced on every two-arm step.", "",
                  "| path kind (auto) | thesis [s] | ours [s] | ratio |", "|---|---|---|---|"]  # fmt: skip
        auto = [r for r in self.sel("dlr_logo", strategy="auto") if r["success"]]
        kinds = {"transit parallel": ("parallel", "grab"), "transfer parallel": ("parallel", "place"), "transfer sequential": ("sequential", "place"),
                 "joint": ("joint", "")}  # fmt: skip
        means = {}
        for kind, (strategy, op) in kinds.items():
            v = [s["planning_s"] for r in auto for s in r["steps"] if s["strategy"] == strategy and op in s.get("op", "")]
            means[kind] = _mean(v)
            self.figures[f"dlr_logo.{kind.replace(' ', '_')}_plan_s"] = means[kind]
            lines.append(f"| {kind} | {T61[kind]} | {_f(means[kind], '.4f')} ({len(v)} steps) | {_ratio(T61[kind], means[kind])} |")
        lines += [
            "",
            "| strategy | runs | success | planning per run [s] | motion per run [s] | total [s] | thesis total [s] |",
            "|---|---|---|---|---|---|---|",
        ]
        totals = {}
        for strategy in STRATEGIES:
            rs = self.sel("dlr_logo", strategy=strategy)
            ok = [r for r in rs if r["success"]]
            plan, motion = _mean([r["planning_s"] for r in ok]), _mean([r["motion_s"] for r in ok])
            totals[strategy] = plan + motion
            self.figures.update(
                {f"dlr_logo.{strategy}.success": len(ok) / len(rs) if rs else float("nan"), f"dlr_logo.{strategy}.total_s": plan + motion}
            )
            lines.append(f"| {strategy} | {len(rs)} | {_f(len(ok) / len(rs) if rs else float('nan'), '.0%')} | {_f(plan, '.2f')} | {_f(motion, '.2f')} | "
                         f"{_f(plan + motion, '.1f')} | {T61['total'] if strategy == 'auto' else ''} |")  # fmt: skip
        self.thesis["dlr_logo.auto.total_s"] = T61["total"]
        for strategy in STRATEGIES:
            failed = [r for r in self.sel("dlr_logo", strategy=strategy) if not r["success"]]
            if failed:
                why = Counter(f"{r['status']}: {r['message'][:140]}" for r in failed).most_common(1)[0][0]
                lines.append(f"\n{strategy}: {len(failed)} runs did not finish; the most common reason — {why}")
        lines += ["", "Findings:"]
        others = [k for k in means if k != "joint" and math.isfinite(means[k])]
        self.finding(lines, "14-DOF planning is the slowest kind (26.34 s against 18–24 s)",
                     self.verdict(None if not math.isfinite(means["joint"]) else means["joint"] > max(means[k] for k in others)),
                     ", ".join(f"{k} {1000 * means[k]:.1f} ms" for k in means))  # fmt: skip
        ok_auto = self.figures["dlr_logo.auto.success"]
        self.finding(
            lines,
            "the combined strategy of fig. 5.9 lays out the whole logo",
            self.verdict(ok_auto == 1.0),
            f"auto succeeded in {ok_auto:.0%} of the runs",
        )
        forced = {k: v for k, v in totals.items() if k != "auto" and math.isfinite(v)}
        best = min(forced, key=forced.get) if forced else None
        self.finding(lines, "no single strategy suits every step: choosing per step (fig. 5.9) beats any one strategy for all (5.3)",
                     self.verdict(None if best is None else totals["auto"] <= forced[best]),
                     f"auto {totals['auto']:.1f} s; the best forced strategy that succeeds: {best} {forced[best]:.1f} s" if best else "no forced strategy succeeded")  # fmt: skip
        lines += ["", "Conditions that differ: the thesis' total is the real robot's (planning, execution and its transfer times); ours "
                  "is planning plus simulated motion; the thesis' logo had 14 cubes placed by 14 DOF at the edge of the left arm's reach "
                  "(6.3.3), our script chooses its own pairs.", ""]  # fmt: skip

    def markdown(self, wall: float, args) -> str:
        lines = ["# bimanual against the thesis, table by table", "",
                 f"Made by `bimanual bench thesis --runs {self.runs}` ({len(self.rows)} runs as one Ray campaign, {wall / 60:.1f} min "
                 "wall on this machine). Thesis: Eiberger's 2010 runs on Rollin' Justin (100 per scenario). Ratios are thesis / ours.", "",
                 "<!-- plot -->", ""]  # fmt: skip
        for part in (self.one_arm, self.cubes, self.crossing, self.logo):
            part(lines)
        counts = {v: self.verdicts.count(v) for v in ("confirmed", "refuted", "not reproduced")}
        lines.append(
            f"In all: {counts['confirmed']} findings confirmed, {counts['refuted']} refuted, {counts['not reproduced']} not reproduced."
        )
        self.figures.update({f"findings_{k.replace(' ', '_')}": float(v) for k, v in counts.items()})
        return "\n".join(lines)

    def plot(self, path: Path) -> None:
        """Our planning times per scenario (box plots, log scale) with the thesis' mean beside each."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        groups = [(c, self.sel(c), T4[c][0]) for c in ONE_ARM]
        groups += [(f"{c} 60 s", self.sel(c, deadline_s=60.0), T5[(s, 60)][0 if "transit" in c else 2])
                   for s, pair in T5_CASES.items() for c in pair]  # fmt: skip
        groups += [(f"crossing {k}", self.sel("crossing", strategy=k), None) for k in T56]
        groups += [(f"dlr_logo {k}", self.sel("dlr_logo", strategy=k), T61["total"] if k == "auto" else None) for k in STRATEGIES]
        data = [[r["planning_s"] for r in rs if r["success"] and r["planning_s"]] or [float("nan")] for _, rs, _ in groups]
        fig, ax = plt.subplots(figsize=(12, 5))
        ax.boxplot(data, showfliers=True)
        for i, (_, _, thesis) in enumerate(groups, start=1):
            if thesis:
                ax.plot(i, thesis, "r_", markersize=14, mew=2)
        ax.set_yscale("log")
        ax.set_xticks(range(1, len(groups) + 1), [g[0] for g in groups], rotation=60, ha="right", fontsize=7)
        ax.set_ylabel("planning per run [s] (log)")
        ax.set_title("ours (boxes: planning of each run) against the thesis' mean (red; 4.x incl. execution, 6.1 the whole task)")
        ax.grid(axis="y", alpha=0.3)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
