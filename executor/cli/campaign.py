"""``bimanual campaign SPEC.yaml --db RESULTS.sqlite``: a grid of runs on Ray, one row each.

A spec names task scripts and/or planning cases, seeds, and any run option as a value or a
list (strategy, planner, deadline_s, resolution_deg, timing, collision, sim, compensate,
over_the_top); every combination is one run and one Ray task. Rows stream into the SQLite
file as runs finish: a campaign run again skips the rows it has (a row's key hashes its
parameters, its inputs' text, the code version and the libraries'), Ctrl-C loses only the
runs in flight, a worker that dies is retried and its run counted once.

Without --address a local Ray starts in this process with --workers CPUs; with it, the
same campaign runs on a Ray cluster (`ray start --head` prints the address; `auto` finds
the one on this machine).

``bimanual campaign report RESULTS.sqlite [-o DIR] [--json FILE] [--by PARAMS]``: the
tables (success with Wilson 95 % intervals, medians and p95 of planning, smoothing and
motion) as Markdown, and box plots as PNG.

example spec:
  name: strategies-on-crossing
  tasks: [../tasks/crossing.task, ../tasks/handoff.task]   # relative to the spec
  cases: []                       # bench planning cases: one_arm_table, shelf, ...
  seeds: [1, 2, 3]                # or {from: 1, count: 100}
  strategy: [auto, sequential]
  collision: [fast]
  time_limit_s: 600               # per task run, inside it: stopped before its next step or motion [default: 600]
                                  # (a planning case run ends at its planning deadline)
  cpus_per_run: 1                 # what each Ray task declares [default: 1]
  retries: 3                      # a run whose worker died is tried again [default: 3]
"""

from __future__ import annotations

import argparse

from executor.argtypes import positive_int


def argv(words: list[str]) -> list[str]:
    """``campaign SPEC ...`` is ``campaign run SPEC ...``."""
    i = words.index("campaign")
    if i + 1 < len(words) and words[i + 1] not in ("run", "report", "-h", "--help"):
        return [*words[: i + 1], "run", *words[i + 1 :]]
    return words


def add_parser(sub) -> None:
    p = sub.add_parser("campaign", help="a grid of runs on Ray, rows in SQLite; `campaign report` for tables and plots",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    csub = p.add_subparsers(dest="campaign", metavar="run|report", parser_class=sub._parser_class)
    csub.required = True
    r = csub.add_parser("run", help="run a campaign spec (also: bimanual campaign SPEC.yaml)", description=__doc__,
                        formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    r.add_argument("spec", help="the campaign spec (YAML)")
    r.add_argument("--db", required=True, metavar="RESULTS.sqlite", help="the results database: created, or continued")
    r.add_argument("--address", metavar="auto|HOST:PORT", help="a Ray cluster to run on [default: a local Ray in this process]")
    r.add_argument(
        "--workers",
        type=positive_int,
        help="CPUs of the local Ray (with --address: at most this many CPUs' worth of runs at once) [default: all]",
    )
    r.add_argument("--dry-run", action="store_true", help="check the spec and list its runs; run nothing")
    r.set_defaults(handler=_run)
    q = csub.add_parser("report", help="tables (Markdown) and plots (PNG) of a results database")
    q.add_argument("db", metavar="RESULTS.sqlite")
    q.add_argument("-o", "--out", metavar="DIR", help="write report.md and the plots here")
    q.add_argument("--json", metavar="FILE", help="write the grouped figures as JSON")
    q.add_argument(
        "--by", metavar="PARAMS", help="comma-separated parameters to group by [default: the target and every option that varies]"
    )
    q.set_defaults(handler=_report)


def _run(args: argparse.Namespace) -> int:
    from executor.campaign.engine import run_campaign
    from executor.campaign.spec import load_spec
    from executor.campaign.store import Store
    from executor.errors import handle_sigterm

    spec = load_spec(args.spec)
    if args.dry_run:
        for run in spec.runs:
            print(f"{run.key}  {run.kind:4s}  {run.label}")
        print(f"campaign {spec.name}: {len(spec.runs)} runs; nothing was run (--dry-run)")
        return 0
    store = Store(args.db)
    handle_sigterm()
    try:
        return run_campaign(spec, store, address=args.address, workers=args.workers)
    finally:
        store.close()


def _report(args: argparse.Namespace) -> int:
    from executor.campaign.summary import report
    from executor.errors import check_output_paths

    check_output_paths(json=args.json)
    return report(args.db, args.out, args.json, args.by)
