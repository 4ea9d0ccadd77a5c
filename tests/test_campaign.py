"""Campaigns on Ray (issue 22): the 12-run spec, rerun, equality with `bimanual run`, a
worker killed, Ctrl-C and a restart, spec errors, the report; all on one shared Ray."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "examples" / "campaign.yaml"


def cli(*args: str, timeout: float = 400) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "executor.cli", *args], capture_output=True, text=True, cwd=ROOT, timeout=timeout)


def popen(*args: str) -> subprocess.Popen:
    # Ctrl-C as at a terminal: a suite started in the background (``make test &``) hands its
    # children SIGINT ignored, and Python then installs no KeyboardInterrupt handler
    return subprocess.Popen(
        [sys.executable, "-m", "executor.cli", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip


def rows(db: Path) -> list[dict]:
    if not db.is_file():
        return []
    c = sqlite3.connect(db, timeout=30)
    c.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in c.execute("SELECT * FROM runs")]
    except sqlite3.OperationalError:  # the table is not made yet
        return []
    finally:
        c.close()


def spec_file(tmp_path: Path, body: str, name: str = "spec.yaml") -> Path:
    p = tmp_path / name
    p.write_text(body.replace("TASKS", str(ROOT / "tasks")))
    return p


@pytest.fixture(scope="module")
def finished(tmp_path_factory, ray_address):
    """The example spec (12 runs) run to its end once: (database, the run's output)."""
    db = tmp_path_factory.mktemp("campaign") / "results.sqlite"
    r = cli("campaign", str(SPEC), "--db", str(db), "--address", ray_address)
    assert r.returncode == 0, r.stderr
    return db, r


def test_the_example_spec_runs_to_12_rows_and_again_to_none(finished, ray_address):
    db, first = finished
    got = rows(db)
    assert len(got) == 12 and len({r["key"] for r in got}) == 12
    assert "12 runs to do" in first.stdout and "runs/min" in first.stdout
    by = {(Path(r["target"]).stem, json.loads(r["params"])["strategy"]) for r in got}
    assert by == {(t, s) for t in ("crossing", "handoff") for s in ("auto", "sequential")}
    assert all(r["status"] == "ok" for r in got if Path(r["target"]).stem == "crossing")
    # a forced strategy the validator refuses is a row that says so, not a lost run
    refused = [r for r in got if Path(r["target"]).stem == "handoff" and json.loads(r["params"])["strategy"] == "sequential"]
    assert {r["status"] for r in refused} == {"invalid"} and all(r["message"] for r in refused)
    for r in got:
        if r["artefact"]:
            assert (db.parent / r["artefact"]).is_file()
    again = cli("campaign", str(SPEC), "--db", str(db), "--address", ray_address)
    assert again.returncode == 0, again.stderr
    assert "nothing to run" in again.stdout and len(rows(db)) == 12


def test_a_row_equals_bimanual_run_of_the_same_task_seed_and_options(finished, tmp_path):
    db, _ = finished
    row = next(r for r in rows(db) if Path(r["target"]).stem == "crossing" and r["seed"] == 2 and '"sequential"' in r["params"])
    report = tmp_path / "r.json"
    r = cli("run", "tasks/crossing.task", "--seed", "2", "--strategy", "sequential", "--report", str(report))
    assert r.returncode == 0, r.stderr
    ran = json.loads(report.read_text())["steps"]
    campaign = json.loads(row["steps"])
    assert [(s["index"], s["strategy"], s["status"]) for s in campaign] == [(s["index"], s["strategy"], s["status"]) for s in ran]
    assert [s["path_length_rad"] for s in campaign] == [s["path_length_rad"] for s in ran]  # the same paths, to the last digit
    assert [s["motion_s"] for s in campaign] == [s["execution_s"] for s in ran]


def test_the_paths_digest_is_that_of_the_same_run_in_process(finished):
    from executor.campaign.execute import execute

    db, _ = finished
    row = next(r for r in rows(db) if Path(r["target"]).stem == "crossing" and r["seed"] == 1 and '"auto"' in r["params"])
    again = execute({"kind": "task", "target": row["target"], "seed": 1, **json.loads(row["params"])}, 600.0)
    assert again["status"] == "ok" and again["paths_digest"] == row["paths_digest"]


def test_campaign_report_prints_the_tables_and_writes_plots(finished, tmp_path):
    db, _ = finished
    out, js = tmp_path / "rep", tmp_path / "rep.json"
    r = cli("campaign", "report", str(db), "-o", str(out), "--json", str(js))
    assert r.returncode == 0, r.stderr
    assert "| target | strategy | runs | success | 95 % interval |" in r.stdout
    assert "| handoff | sequential | 3 | 0% | 0%–56% |" in r.stdout  # Wilson 95 % of 0/3
    assert "| crossing | auto | 3 | 100% | 44%–100% |" in r.stdout
    assert (out / "report.md").is_file() and (out / "planning.png").stat().st_size > 5000
    groups = json.loads(js.read_text())["groups"]
    assert len(groups) == 4 and sum(g["runs"] for g in groups) == 12


def test_wilson_interval():
    from executor.campaign.summary import wilson

    lo, hi = wilson(82, 100)
    assert lo == pytest.approx(0.7333, abs=1e-3) and hi == pytest.approx(0.8829, abs=1e-3)
    assert wilson(0, 10)[0] == 0.0 and wilson(10, 10)[1] == pytest.approx(1.0)
    assert wilson(0, 10)[1] == pytest.approx(0.2775, abs=1e-3)


BAD_SPECS = [
    ("name: x\ntasks: [TASKS/crossing.task]\nstrategy: [auto, diagonal]\n", "spec.yaml:3:18: strategy: unknown value 'diagonal'"),
    ("name: x\ntasks: [TASKS/crossing.task, TASKS/nope.task]\n", "spec.yaml:2:"),
    ("name: x\ntasks: [TASKS/crossing.task]\nplaner: RRT\n", "spec.yaml:3:1: unknown key 'planer'"),
    ("name: x\ncases: [one_arm_table, shelff]\n", "spec.yaml:2:24: unknown case 'shelff'"),
    ("name: x\ntasks: [TASKS/crossing.task]\nseeds: {from: 1}\n", "spec.yaml:3:8: seeds is a list"),
    ("name: x\ntasks: [TASKS/crossing.task]\ndeadline_s: [1, -2]\n", "spec.yaml:3:17: deadline_s: -2 is not a positive number"),
    ("name: x\ntasks: [TASKS/crossing.task]\nsearches: [1, 0]\n", "spec.yaml:3:15: searches: unknown value 0"),
    ("name: x\ntasks: [TASKS/crossing.task\n", "spec.yaml:3:1: not valid YAML"),
    ("tasks: [TASKS/crossing.task]\n", "the campaign needs a name"),
    ("name: x\nseeds: [1]\n", "nothing to run"),
]


def test_a_spec_option_defaults_to_the_run_s():
    from executor.campaign.spec import OPTIONS
    from executor.settings import DEFAULT_SEARCHES, PHYSICS_SEARCHES, RunSettings

    assert OPTIONS["searches"].default is None and RunSettings().planning().searches == DEFAULT_SEARCHES
    assert RunSettings(approach_m=0.05).planning().searches == PHYSICS_SEARCHES and RunSettings(searches=2).planning().searches == 2
    assert OPTIONS["timing"].default == RunSettings().timing and OPTIONS["collision"].default == RunSettings().collision


@pytest.mark.parametrize(("body", "expected"), BAD_SPECS)
def test_a_spec_error_is_one_message_exit_2_and_nothing_runs(tmp_path, body, expected):
    db = tmp_path / "r.sqlite"
    r = cli("campaign", str(spec_file(tmp_path, body)), "--db", str(db), timeout=120)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert expected in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert not db.exists()


def test_an_unreachable_cluster_is_one_message(tmp_path):
    spec = spec_file(tmp_path, "name: x\ntasks: [TASKS/crossing.task]\n")
    r = cli("campaign", str(spec), "--db", str(tmp_path / "r.sqlite"), "--address", "127.0.0.1:9", timeout=120)
    assert r.returncode == 2 and "no Ray cluster answers there" in r.stderr and "ray start --head" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def _ray_runs() -> list[int]:
    """The pids of Ray workers running a campaign run right now (their title names the task)."""
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if (d / "cmdline").read_bytes().startswith(b"ray::campaign_run"):
                    out.append(int(d.name))
            except OSError:
                pass
    return out


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        try:
            if d.name.isdigit() and f"PPid:\t{pid}\n" in (d / "status").read_text():
                out.append(int(d.name))
        except OSError:
            pass
    return out


def _wait(predicate, timeout: float, proc: subprocess.Popen):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        got = predicate()
        if got:
            return got
        if proc.poll() is not None:
            pytest.fail(f"the campaign ended early: {proc.communicate()}")
        time.sleep(0.05)
    proc.kill()
    pytest.fail("timed out")


def test_a_worker_killed_mid_run_is_retried_and_counted_once(tmp_path, ray_address):
    spec = spec_file(tmp_path, "name: kill\ntasks: [TASKS/crossing.task]\nseeds: [1, 2, 3, 4]\n")
    db = tmp_path / "r.sqlite"
    proc = popen("campaign", str(spec), "--db", str(db), "--address", ray_address)
    victim = _wait(_ray_runs, 120, proc)[0]
    _wait(lambda: _children(victim), 60, proc)  # well inside the run: it has started its planner workers
    os.kill(victim, signal.SIGKILL)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    got = rows(db)
    assert len(got) == 4 and len({r["seed"] for r in got}) == 4 and all(r["status"] == "ok" for r in got)
    assert sum(r["attempts"] for r in got) == 5 and "1 retried after a worker died" in out


def test_ctrl_c_then_a_restart_runs_no_run_twice(tmp_path, ray_address):
    n = 10  # the campaign sees Ctrl-C within half a second (its wait's timeout): eight runs take longer

    spec = spec_file(tmp_path, f"name: interrupted\ntasks: [TASKS/crossing.task]\nseeds: {{from: 1, count: {n}}}\n")
    db = tmp_path / "r.sqlite"
    proc = popen("campaign", str(spec), "--db", str(db), "--address", ray_address)
    _wait(lambda: len(rows(db)) >= 2, 200, proc)
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "The same command continues where it stopped" in err and "Traceback" not in err
    before = {r["key"]: r["finished_at"] for r in rows(db)}
    assert 2 <= len(before) < n
    r = cli("campaign", str(spec), "--db", str(db), "--address", ray_address)
    assert r.returncode == 0, r.stderr
    assert f"{n - len(before)} runs to do ({len(before)} of {n} already in" in r.stdout
    after = {x["key"]: x["finished_at"] for x in rows(db)}
    assert len(after) == n and all(after[k] == v for k, v in before.items())


def test_bench_thesis_runs_every_table_and_states_its_findings(tmp_path, ray_address):
    md = tmp_path / "THESIS.md"
    r = cli(
        "bench", "thesis", "--runs", "1", "--address", ray_address, "--markdown", str(md), "--json", str(tmp_path / "t.json"), timeout=600
    )
    assert r.returncode == 0, r.stderr
    for table in ("Tables 4.2, 4.4, 4.7", "Tables 5.3 and 5.4", "Table 5.6", "Table 6.1"):
        assert table in r.stdout
    verdicts = [line for line in r.stdout.splitlines() if line.startswith("- **")]
    assert len(verdicts) >= 15 and all(v.split("**")[1] in ("confirmed", "refuted", "not reproduced") for v in verdicts)
    assert "Conditions that differ" in r.stdout
    assert md.is_file() and (tmp_path / "thesis_planning.png").stat().st_size > 10_000
    figures = json.loads((tmp_path / "t.json").read_text())
    assert figures["thesis"]["dlr_logo.auto.total_s"] == 483.5 and figures["dlr_logo.auto.success"] == 1.0


def test_ompl_benchmark_logs_parse_into_one_row_per_run(tmp_path):
    logs = tmp_path / "logs"
    r = cli(
        "bench", "planning", "--cases", "one_arm_table,cubes_2x7_transit", "--runs", "3", "--collision", "fast", "--ompl-log", str(logs)
    )
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in logs.iterdir()) == ["cubes_2x7_transit_fast.log", "one_arm_table_fast.log"]
    db = tmp_path / "arena.db"
    tool = Path(sys.executable).parent / "ompl_benchmark_statistics"
    p = subprocess.run([str(tool), "-d", str(db), *sorted(str(x) for x in logs.iterdir())], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    c = sqlite3.connect(db)
    assert c.execute("SELECT COUNT(*) FROM experiments").fetchone()[0] == 2
    per = dict(c.execute("SELECT e.name, COUNT(*) FROM runs r JOIN experiments e ON r.experimentid = e.id GROUP BY e.name").fetchall())
    assert per == {"one_arm_table_fast": 3, "cubes_2x7_transit_fast": 3}
    assert c.execute("SELECT COUNT(*) FROM runs WHERE solved = 1 AND time > 0 AND solution_length > 0").fetchone()[0] == 6


def one_row(tmp_path: Path, body: str, ray_address: str) -> tuple[dict, Path]:
    """A one-run campaign run to its end: its row and the database."""
    db = tmp_path / "r.sqlite"
    r = cli("campaign", str(spec_file(tmp_path, body)), "--db", str(db), "--address", ray_address)
    assert r.returncode == 0, r.stderr
    (row,) = rows(db)
    return row, db


def test_a_run_past_its_time_limit_is_a_row_that_says_so(tmp_path, ray_address):
    row, _ = one_row(tmp_path, "name: limit\ntasks: [TASKS/dlr_logo.task]\ntime_limit_s: 0.5\n", ray_address)
    assert row["status"] == "time limit" and not row["success"] and "time_limit_s" in row["message"]
    figures = json.loads(row["figures"])
    assert figures["steps_ok"] < figures["steps"] == 23


def test_a_physics_campaign_row_holds_the_physics_figures(tmp_path, ray_address):
    row, db = one_row(tmp_path, "name: physics\ntasks: [TASKS/crossing.task]\nsim: physics\n", ray_address)
    figures = json.loads(row["figures"])
    assert row["status"] == "ok" and figures["placed"] == figures["placed_ok"] > 0 and figures["drops"] == 0
    report = json.loads((db.parent / row["artefact"]).read_text())
    assert report["physics"]["placements"]


def test_campaign_report_groups_by_what_is_asked_and_refuses_an_unknown_parameter(finished):
    db, _ = finished
    r = cli("campaign", "report", str(db), "--by", "seed")
    assert r.returncode == 0, r.stderr
    assert "| seed | runs |" in r.stdout and "| 1 | 4 |" in r.stdout  # 2 tasks x 2 strategies per seed
    bad = cli("campaign", "report", str(db), "--by", "colour")
    assert bad.returncode == 2 and "--by colour: not a parameter of these runs" in bad.stderr
    missing = cli("campaign", "report", str(db.parent / "nope.sqlite"))
    assert missing.returncode == 2 and "no such results database" in missing.stderr
