"""``bimanual fmt TASK``: print a task script in the canonical layout (or check it)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dsl.errors import DSLError
from dsl.formatter import format_source
from dsl.parser import parse
from robots.textio import TextFileError, read_text


def add_parser(sub) -> None:
    p = sub.add_parser("fmt", help="print a task script in the canonical layout", description=__doc__)
    p.add_argument("task", help="task script")
    p.add_argument("--check", action="store_true", help="exit 1 if the file is not in the canonical layout, print nothing")
    p.add_argument("--write", action="store_true", help="rewrite the file in place")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    path = Path(args.task)
    try:
        text = read_text(path)
    except OSError as exc:
        print(f"error: {path}: cannot read: {exc.strerror or exc}", file=sys.stderr)
        return 1
    except TextFileError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    try:
        program = parse(text, str(path))
    except DSLError as exc:
        for d in exc.diagnostics:
            print(d.render(), file=sys.stderr)
        return 1
    out = format_source(text, program)
    if args.check:
        if out != text:
            print(f"{path}: not in the canonical layout (run: bimanual fmt --write {path})", file=sys.stderr)
            return 1
        return 0
    if args.write:
        path.write_text(out)
        return 0
    sys.stdout.write(out)
    return 0
