"""No robot inside the executor (issue 13.3): every name of a group, configuration, hand
shape or robot comes from the profile or the scene, never from a literal in executor/."""

from __future__ import annotations

import ast
from pathlib import Path

from dsl.keywords import KEYWORDS
from robots.spec import load_robot

EXECUTOR = Path(__file__).resolve().parent.parent / "executor"


def _string_literals(tree: ast.AST):
    """Every string constant but docstrings, with its line."""
    docstrings = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
                docstrings.add(id(first.value))
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docstrings:
            yield node.lineno, node.value


def test_no_module_under_executor_names_the_robot():
    spec = load_robot()
    names = {spec.name, *spec.groups, *spec.configurations}
    names |= {n for shapes in spec.hand_configurations.values() for n in shapes}
    names -= set(KEYWORDS)  # the language's own words (open, close, left, right) are the executor's to use
    assert {"justin", "left_arm", "right_arm", "cube3", "cubes_5_2", "closed"} <= names  # the check can fail
    found = []
    for path in sorted(EXECUTOR.rglob("*.py")):
        for line, text in _string_literals(ast.parse(path.read_text(encoding="utf-8"))):
            if text in names:
                found.append(f"{path.relative_to(EXECUTOR.parent)}:{line}: {text!r}")
    assert not found, "robot names written into the executor:\n" + "\n".join(found)


def test_the_cli_is_its_own_package_that_nothing_else_imports():
    """Issue 13.3: the command line lives in executor/cli/; no other module (benchmarks included) imports it."""
    offenders = []
    for path in sorted(EXECUTOR.parent.glob("*/**/*.py")):
        rel = path.relative_to(EXECUTOR.parent)
        if rel.parts[0] not in ("executor", "planners", "robots", "dsl") or rel.parts[:2] == ("executor", "cli"):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else [node.module or ""]
                if isinstance(node, ast.ImportFrom)
                else []
            )
            if any(n == "executor.cli" or n.startswith(("executor.cli.", "executor.cmd_")) for n in names):
                offenders.append(f"{rel}:{node.lineno}")
    assert (EXECUTOR / "cli" / "__init__.py").is_file()
    assert not offenders, offenders
