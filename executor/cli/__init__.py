"""The ``bimanual`` command line. Each sub-command lives in its own module.

Exit codes: 0 success, 1 invalid input or a failed task, 2 bad usage.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from collections.abc import Callable, Sequence

from robots.errors import RobotsError

EXAMPLES = """\
examples:
  bimanual validate tasks/dlr_logo.task            # check a script offline, predict strategies
  bimanual run tasks/dlr_logo.task --seed 1 --report r.json
  bimanual run tasks/dlr_logo.task --replay dlr.html --timeline dlr.png   # watch it in a browser
  bimanual view t.json --report r.json -o run.html  # a replay page from a --trajectory file
  bimanual run tasks/crossing.task --export out/    # every motion as ROS JointTrajectory YAML + CSV
  bimanual fmt --check tasks/dlr_logo.task
  bimanual robot                                   # the robot model at a glance
  bimanual robot --scene tasks/scenes/cubes_22.yaml
  bimanual bench ik --json ik.json                 # IK solves per second
  bimanual bench collision                         # collision checks per second
  bimanual plan-task examples/dlr_logo_goal.yaml -o logo.task --explain   # the script writes itself
  bimanual campaign examples/campaign.yaml --db results.sqlite   # a grid of runs on Ray
  bimanual campaign report results.sqlite -o report/
  bimanual reach --scene tasks/scenes/table_carafe.yaml --arm right --out reach.png
"""


from executor.errors import UsageError  # noqa: E402  (raised by the sub-commands; exit code 2)


def _user_errors() -> tuple[type[BaseException], ...]:
    from dsl.errors import DSLError
    from executor.errors import InputError
    from planners.errors import PlannersError

    return (RobotsError, PlannersError, DSLError, InputError)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 itself; keep one line
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


# Every sub-command: its module and the one-line help of `bimanual --help`. Only the
# module of the command being run is imported (issue 10.15: `--help` must not pay for
# numba, pinocchio and OMPL); the others are listed by their help line alone.
COMMANDS = {
    "validate": ("executor.cli.validate", "check a task script offline and predict each step's strategy"),
    "run": ("executor.cli.run", "plan and execute a task in the simulator"),
    "fmt": ("executor.cli.fmt", "print a task script in the canonical layout"),
    "robot": ("executor.cli.robot", "the robot model at a glance: groups, joints, arms, configurations"),
    "reach": ("executor.cli.reach", "reachability map of a support surface (PNG + CSV)"),
    "view": ("executor.cli.view", "write a run's 3-D replay page (self-contained HTML)"),
    "export": ("executor.cli.export", "a trajectory file's motions as ROS JointTrajectory YAML and CSV"),
    "serve": ("executor.cli.serve", "serve the robot: HTTP API, live events and the command page"),
    "bench": ("executor.cli.bench", "run a benchmark (ik, collision, planning, tasks, motion, validate, replay, serve, compliance, physics, campaign, thesis, plan-task, relays)"),
    "plan-task": ("executor.cli.plan_task", "write a task script from a goal: which hand takes what, in what pairs and order"),
    "campaign": ("executor.cli.campaign", "a grid of runs on Ray, rows in SQLite; `campaign report` for tables and plots"),
}


def _chosen_command(argv: Sequence[str]) -> str | None:
    """The first word of argv that names a command (options before it are global)."""
    for word in argv:
        if not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The parser; with ``argv``, only the chosen command's module is imported."""
    import importlib

    chosen = _chosen_command(sys.argv[1:] if argv is None else argv)
    p = _Parser(
        prog="bimanual",
        description="Plan and execute everyday two-armed manipulation tasks written as short scripts.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("-v", "--verbose", action="store_true", help="log details, including the planners' own messages")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, (module, help_line) in COMMANDS.items():
        if name == chosen:
            importlib.import_module(module).add_parser(sub)
        else:
            sub.add_parser(name, help=help_line, add_help=False)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    try:
        code = _main(argv)
        sys.stdout.flush()
    except BrokenPipeError:
        # `bimanual validate X | head -1`: the reader is gone; stop quietly like a Unix tool
        # (stdout points at /dev/null so that the interpreter's final flush cannot complain).
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, what a shell reports for a tool ended by it
    return code


def _main(argv: Sequence[str] | None) -> int:
    words = list(sys.argv[1:] if argv is None else argv)
    if _chosen_command(words) == "campaign":  # `campaign SPEC` is `campaign run SPEC`
        from executor.cli.campaign import argv as campaign_argv

        words = campaign_argv(words)
    argv = words
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    os.environ.setdefault("BIMANUAL_VERBOSE", "1" if args.verbose else "0")
    handler: Callable[[argparse.Namespace], int] = args.handler
    try:
        return int(handler(args) or 0)
    except UsageError as exc:
        print(f"bimanual {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except _user_errors() as exc:
        for line in str(exc).splitlines() or [type(exc).__name__]:
            print(f"error: {line}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
