"""A campaign spec (YAML): which runs, checked whole before any of them starts.

    name: strategies-on-crossing
    tasks: [../tasks/crossing.task]      # task scripts, relative to the spec
    cases: [one_arm_table]               # or `bench planning` cases
    seeds: [1, 2, 3]                     # or {from: 1, count: 100}
    strategy: [auto, sequential]         # any run option, a value or a list of values

Every combination of target x seed x option values is one run. Options that do not apply
to a kind of target (a planning case has no strategy) are left out of its grid. Every
mistake is a :class:`SpecError` naming ``file:line:col``.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path

from executor.argtypes import PROJECT
from executor.errors import UsageError
from executor.yamlfile import read_yaml, where


class SpecError(UsageError):
    """A campaign spec that cannot run (exit code 2): one message with file:line:col."""


@dataclass(frozen=True)
class Option:
    kinds: tuple[str, ...]  # "task", "case"
    default: object
    choices: tuple = ()
    number: bool = False  # a positive number
    help: str = ""


def _planners() -> tuple[str, ...]:
    from planners.ompl_backend import PLANNERS

    return tuple(sorted(PLANNERS))


#: run options a spec may set (each a value or a list of values) and their defaults, which are `bimanual run`'s
OPTIONS: dict[str, Option] = {
    "strategy": Option(("task",), "auto", ("auto", "parallel", "joint", "sequential"), help="as run --strategy"),
    "planner": Option(("task", "case"), "RRTConnect", help="an OMPL planner, as run --planner"),
    "deadline_s": Option(
        ("task", "case"), None, number=True, help="planning deadline per step or request [s] (default: the run's / the case's)"
    ),
    "resolution_deg": Option(("task", "case"), 1.0, number=True, help="collision-check resolution [deg]"),
    "timing": Option(("task",), "continuous", ("continuous", "segments")),
    "collision": Option(("task", "case"), "fast", ("fast", "coal")),
    "searches": Option(("task",), None, tuple(range(1, 11)),
                       help="as run --searches: a detouring motion searched this many times, the shortest run (default: the run's)"),
    "sim": Option(("task",), "kinematic", ("kinematic", "physics")),
    "compensate": Option(("task",), True, (True, False), help="with sim physics: gravity compensation"),
    "over_the_top": Option(("case",), True, (True, False), help="false: the OMPL planner alone (bench planning --search-only)"),
}
KEYS = ("name", "tasks", "cases", "seeds", "time_limit_s", "cpus_per_run", "retries", *OPTIONS)
DEFAULT_TIME_LIMIT_S = 600.0


@dataclass(frozen=True)
class RunParams:
    """One run: what it runs, its seed and options. ``key`` (a hash of these, the inputs' text,
    the code version and the libraries' versions) identifies its row."""

    kind: str  # task | case
    target: str  # a task script's path, or a case's name
    seed: int
    options: tuple[tuple[str, object], ...]
    key: str = ""

    @property
    def label(self) -> str:
        name = Path(self.target).stem if self.kind == "task" else self.target
        opts = " ".join(f"{k}={v}" for k, v in self.options if v != OPTIONS[k].default)
        return f"{name} seed {self.seed}" + (f" {opts}" if opts else "")

    def as_dict(self) -> dict:
        return {"kind": self.kind, "target": self.target, "seed": self.seed, **dict(self.options)}


@dataclass
class CampaignSpec:
    name: str
    path: Path
    runs: list[RunParams] = field(default_factory=list)
    time_limit_s: float = DEFAULT_TIME_LIMIT_S
    cpus_per_run: float = 1.0
    retries: int = 3


def load_spec(path: str | Path, *, code_version: str | None = None) -> CampaignSpec:
    """The spec at ``path`` with every run expanded and keyed; SpecError for any mistake."""
    path = Path(path)
    data, node = read_yaml(path, SpecError, "campaign spec")
    if not isinstance(data, dict) or node is None:
        raise SpecError(f"{path}:1:1: a campaign spec is a mapping (name, tasks or cases, seeds, run options)")
    marks = {k.value: (k, v) for k, v in node.value}
    at = _Locator(path, marks)
    for key in data:
        if key not in KEYS:
            raise at.error(key, f"unknown key {key!r}; a spec has {', '.join(KEYS)}", on_key=True)
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        raise (
            at.error("name", "the campaign needs a name (name: TEXT)")
            if "name" in data
            else SpecError(f"{path}:1:1: the campaign needs a name (name: TEXT)")
        )
    seeds = _seeds(data.get("seeds", [1]), at)
    tasks = [_task(t, i, path, at) for i, t in enumerate(_list(data, "tasks", at))]
    cases = [_case(c, i, at) for i, c in enumerate(_list(data, "cases", at))]
    if not tasks and not cases:
        raise SpecError(f"{path}:1:1: nothing to run: give tasks (task scripts) or cases (bench planning cases)")
    values = {k: _values(k, data[k], at) for k in OPTIONS if k in data}
    spec = CampaignSpec(name.strip(), path)
    spec.time_limit_s = _positive(data.get("time_limit_s", DEFAULT_TIME_LIMIT_S), "time_limit_s", at)
    spec.cpus_per_run = _positive(data.get("cpus_per_run", 1.0), "cpus_per_run", at)
    spec.retries = int(_positive(data.get("retries", 3), "retries", at, whole=True, zero=True))
    spec.runs = grid({"task": tasks, "case": cases}, seeds, values, code_version)
    return spec


def grid(targets: dict[str, list[str]], seeds: list[int], values: dict[str, list], code_version: str | None = None) -> list[RunParams]:
    """Every combination of target x seed x option values, keyed; ``targets``: kind -> targets.
    Options that do not apply to a kind are left out of its grid (a case has no strategy)."""
    version = code_version if code_version is not None else code_identity()
    runs = []
    for kind, names in targets.items():
        options = [k for k in OPTIONS if kind in OPTIONS[k].kinds]
        for target, seed, combo in itertools.product(
            names, seeds, itertools.product(*(values.get(k, [OPTIONS[k].default]) for k in options))
        ):
            run = RunParams(kind, target, seed, tuple(zip(options, combo, strict=True)))
            runs.append(RunParams(run.kind, run.target, run.seed, run.options, run_key(run, version)))
    return runs


class _Locator:
    def __init__(self, path: Path, marks: dict) -> None:
        self.path, self.marks = path, marks

    def error(self, key: str, message: str, *, on_key: bool = False, item: int | None = None) -> SpecError:
        k, v = self.marks.get(key, (None, None))
        node = k if on_key else v
        if item is not None and v is not None and isinstance(v.value, list) and item < len(v.value):
            node = v.value[item]
        return SpecError(f"{where(self.path, node)}: {message}")


def _list(data: dict, key: str, at: _Locator) -> list:
    value = data.get(key) or []
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list):
        raise at.error(key, f"{key} is a list")
    return value


def _seeds(value, at: _Locator) -> list[int]:
    if isinstance(value, dict):
        unknown = set(value) - {"from", "count"}
        if unknown or "count" not in value:
            raise at.error("seeds", "seeds is a list of whole numbers or {from: FIRST, count: N}")
        first, count = value.get("from", 1), value["count"]
        if not (_whole(first) and _whole(count) and count >= 1):
            raise at.error("seeds", "seeds: from and count are whole numbers, count at least 1")
        return list(range(first, first + count))
    value = value if isinstance(value, list) else [value]
    for i, s in enumerate(value):
        if not _whole(s):
            raise at.error("seeds", f"seed {s!r} is not a whole number", item=i)
    if len(set(value)) != len(value):
        raise at.error("seeds", "a seed is listed twice")
    return list(value)


def _whole(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _task(value, i: int, spec_path: Path, at: _Locator) -> str:
    from dsl.errors import DSLError
    from executor.load import load_task

    if not isinstance(value, str) or not value.strip():
        raise at.error("tasks", "a task is the path of a task script", item=i)
    path = (spec_path.parent / value).resolve()
    if not path.is_file():
        raise at.error("tasks", f"no task script {value} (relative to the spec: {path})", item=i)
    try:
        load_task(path)
    except DSLError as exc:
        first = exc.diagnostics[0] if exc.diagnostics else None
        raise at.error("tasks", f"task {value} is invalid: {first.render() if first else exc}", item=i) from None
    except Exception as exc:  # a broken scene or include: named, never a traceback
        raise at.error("tasks", f"task {value} cannot be loaded: {exc}", item=i) from None
    return str(path)


def _case(value, i: int, at: _Locator) -> str:
    from executor.bench.planning import CASES

    names = [c.name for c in CASES]
    if value not in names:
        raise at.error("cases", f"unknown case {value!r}; the planning cases are {', '.join(names)}", item=i)
    return value


def _values(key: str, value, at: _Locator) -> list:
    opt = OPTIONS[key]
    values = value if isinstance(value, list) else [value]
    if not values:
        raise at.error(key, f"{key}: give at least one value")
    choices = opt.choices or (_planners() if key == "planner" else ())
    for i, v in enumerate(values):
        if opt.number:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
                raise at.error(key, f"{key}: {v!r} is not a positive number", item=i if isinstance(value, list) else None)
        elif choices and v not in choices:
            shown = ", ".join(str(c).lower() if isinstance(c, bool) else str(c) for c in choices)
            raise at.error(key, f"{key}: unknown value {v!r}; one of {shown}", item=i if isinstance(value, list) else None)
    if len({json.dumps(v) for v in values}) != len(values):
        raise at.error(key, f"{key}: a value is listed twice")
    return [float(v) if opt.number else v for v in values]


def _positive(value, key: str, at: _Locator, *, whole: bool = False, zero: bool = False) -> float:
    ok = not isinstance(value, bool) and isinstance(value, (int, float)) and (value >= 0 if zero else value > 0)
    if not ok or (whole and not isinstance(value, int)):
        raise at.error(key, f"{key}: {value!r} is not a {'whole' if whole else 'positive'} number{' (0 or more)' if zero else ''}")
    return float(value)


# -- identity ------------------------------------------------------------------------------
LIBRARIES = ("ompl", "pin", "coal", "numba", "numpy", "ruckig", "lark", "mujoco", "ray")


def code_identity() -> str:
    """The code version (git commit, "+changes" with a hash of uncommitted changes to the code)
    and the libraries' versions, as one string: part of every run's key."""
    import importlib.metadata as md
    import subprocess

    try:
        head = subprocess.run(["git", "-C", str(PROJECT), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10).stdout.strip()
        diff = subprocess.run(["git", "-C", str(PROJECT), "diff", "HEAD", "--", "dsl", "executor", "planners", "robots"],
                              capture_output=True, text=True, timeout=10).stdout  # fmt: skip
        version = (head or "no-git") + (f"+changes-{hashlib.sha256(diff.encode()).hexdigest()[:12]}" if diff else "")
    except (OSError, subprocess.SubprocessError):
        version = "no-git"
    libs = []
    for lib in LIBRARIES:
        try:
            libs.append(f"{lib}={md.version(lib)}")
        except md.PackageNotFoundError:
            libs.append(f"{lib}=-")
    return f"{version} {' '.join(libs)}"


def run_key(run: RunParams, code_version: str) -> str:
    """A hash of what determines a run's result: its parameters, its inputs' text (a task
    script, its scene and includes), the code version and the libraries'."""
    inputs = ""
    if run.kind == "task":
        inputs = _inputs_digest(Path(run.target))
    doc = json.dumps({**run.as_dict(), "target": Path(run.target).name if run.kind == "task" else run.target, "inputs": inputs,
                      "code": code_version}, sort_keys=True)  # fmt: skip
    return hashlib.sha256(doc.encode()).hexdigest()[:24]


@functools.lru_cache(maxsize=256)
def _inputs_digest(task: Path) -> str:
    """The task script's text and every file it reads (scene, includes, the scene's robot)."""
    from executor.load import load_task

    loaded = load_task(task)
    files = {task.resolve(), Path(loaded.scene.file).resolve()}
    files |= {Path(s.span.file).resolve() for s in loaded.graph.steps if s.span.file}
    h = hashlib.sha256()
    for f in sorted(files):
        h.update(f.name.encode())
        h.update(f.read_bytes() if f.is_file() else b"")
    return h.hexdigest()[:16]
