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
  bimanual fmt --check tasks/dlr_logo.task
  bimanual robot                                   # the robot model at a glance
  bimanual robot --scene tasks/scenes/cubes_22.yaml
  bimanual bench ik --json ik.json                 # IK solves per second
  bimanual bench collision                         # collision checks per second
  bimanual reach --scene tasks/scenes/table_carafe.yaml --arm right --out reach.png
"""


class UsageError(Exception):
    """Bad command-line usage (exit code 2)."""


def _user_errors() -> tuple[type[BaseException], ...]:
    from dsl.errors import DSLError
    from planners.errors import PlannersError

    return (RobotsError, PlannersError, DSLError)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 itself; keep one line
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    from executor import cmd_bench, cmd_fmt, cmd_reach, cmd_robot, cmd_run, cmd_validate

    p = _Parser(
        prog="bimanual",
        description="Plan and execute everyday two-armed manipulation tasks written as short scripts.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("-v", "--verbose", action="store_true", help="log details, including the planners' own messages")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for mod in (cmd_validate, cmd_run, cmd_fmt, cmd_robot, cmd_reach, cmd_bench):
        mod.add_parser(sub)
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
    parser = build_parser()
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
