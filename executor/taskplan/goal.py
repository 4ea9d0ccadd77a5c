"""A plan-task goal file (YAML), checked whole; every mistake one ``file:line:col`` message.

scene: scenes/dlr_logo.yaml           # relative to the goal file
start: cubes_5_2                      # optional: the scene's start otherwise
place:                                # objects to given targets
  carafe: {at: [0.70, 0.30, 0.766, 0]}   # x, y, z [m], yaw [deg]: the object's bottom centre
  glass_1: tray_spot                     # a slot
fill:                                 # slots filled by objects the planner chooses
  - {slots: "D*", objects: "cube_*"}     # globs, as in the language
  - {slots: [L1, L2, R1], type: cube}
"""

from __future__ import annotations

import dataclasses
import fnmatch
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from dsl.confine import outside
from executor.errors import InputError
from executor.world import overlap_problem, resting_problem
from executor.yamlfile import read_yaml, where
from robots.scene import Scene, load_scene
from robots.spec import RobotSpec, load_robot
from robots.world import Pose


class GoalError(InputError):
    """A goal file that cannot be planned: one message with file:line:col."""


class Unreachable(GoalError):
    """A well-formed goal this robot cannot reach: no arm takes one of its objects, no
    assignment covers its targets, or validation refused every way left (a benchmark's random
    goal is drawn again on it; a mistake in the file is a plain GoalError)."""


@dataclass(frozen=True)
class Target:
    """Where an object goes: a slot (name) or a pose; ``label`` as the script writes it."""

    pose: Pose
    label: str
    slot: str | None = None
    occupant: str | None = None  # an object of the goal standing there at the start: it must leave first


@dataclass
class Goal:
    path: Path
    scene: Scene
    scene_text: str  # the scene's path as the goal wrote it
    start: str | None
    place: dict[str, Target] = field(default_factory=dict)  # object -> target
    fill: list[tuple[list[Target], list[str]]] = field(default_factory=list)  # (slots, the objects that may fill them)
    already: dict[str, str] = field(default_factory=dict)  # target -> the object that stands there at the start and may stay
    spec: RobotSpec | None = None  # the scene's robot (loaded once: the start is checked against it, the model plans with it)

    @property
    def objects(self) -> list[str]:
        out = list(self.place)
        for _, objs in self.fill:
            out += [o for o in objs if o not in out]
        return out

    def all_targets(self) -> list[Target]:
        return list(self.place.values()) + [t for slots, _ in self.fill for t in slots]


KEYS = ("scene", "start", "place", "fill")


class _At:
    """file:line:col of a key's value (or of the n-th item of a list value)."""

    def __init__(self, path: Path, node) -> None:
        self.path, self.node = path, node

    def error(self, message: str, node=None) -> GoalError:
        return GoalError(f"{where(self.path, node if node is not None else self.node)}: {message}")


def _child(node, key: str):
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            if k.value == key:
                return k, v
    return None, None


def load_goal(path: str | Path, text: str | None = None, root: Path | None = None) -> Goal:
    """The goal at ``path`` (``text``: its text, as if it were that file -- a server's
    submission); ``root``: the scene must lie inside this folder."""
    path = Path(path)
    data, top = read_yaml(path, GoalError, "goal file", text)
    at = _At(path, top)
    if not isinstance(data, dict):
        raise at.error("a goal is a mapping: scene, start, place, fill")
    for key in data:
        if key not in KEYS:
            raise at.error(f"unknown key {key!r}; a goal has {', '.join(KEYS)}", _child(top, key)[0])
    if not isinstance(data.get("scene"), str):
        raise at.error("the goal needs its scene (scene: FILE, relative to the goal file)", _child(top, "scene")[1])
    scene_path = (path.parent / data["scene"]).resolve()
    if problem := outside(path.parent / data["scene"], root, "scene", data["scene"]):
        raise at.error(problem, _child(top, "scene")[1])
    if not scene_path.is_file():
        raise at.error(f"no scene {data['scene']} (relative to the goal: {scene_path})", _child(top, "scene")[1])
    scene = load_scene(scene_path)
    goal = Goal(path, scene, data["scene"], data.get("start"), spec=load_robot(scene.robot))
    if goal.start is not None:
        starts = sorted(goal.spec.configurations)
        if not isinstance(goal.start, str) or goal.start not in starts:
            what = f"no configuration {goal.start!r}" + (_near(goal.start, starts) if isinstance(goal.start, str) else "")
            raise at.error(f"{what}; start names one of the robot's: {', '.join(starts)}", _child(top, "start")[1])
    taken: dict[str, str] = {}  # slot -> the entry that takes it
    _, place_node = _child(top, "place")
    for name, value in (data.get("place") or {}).items():
        knode, vnode = _child(place_node, name)
        if name not in scene.objects:
            if any(sup.name == name for sup in scene.supports):
                raise at.error(f"{name} is a support (objects stand on it), not an object a hand moves", knode)
            raise at.error(f"unknown object {name!r}" + _near(name, scene.objects), knode)
        goal.place[name] = _target(value, scene, at, vnode, taken, f"place {name}")
        if goal.place[name].slot is None and (problem := resting_problem(scene, name, goal.place[name].pose)):
            raise at.error(f"{name}'s target {goal.place[name].label}: {problem}", vnode)
    _, fill_node = _child(top, "fill")
    fills = data.get("fill") or []
    if not isinstance(fills, list):
        raise at.error("fill is a list of {slots: ..., objects: ... | type: ...}", fill_node)
    placed = set(goal.place)
    for i, entry in enumerate(fills):
        node = fill_node.value[i]
        if not isinstance(entry, dict) or "slots" not in entry or set(entry) - {"slots", "objects", "type"}:
            raise at.error("a fill entry is {slots: GLOB or [names], objects: GLOB or [names] and/or type: TYPE}", node)
        slots = _names(entry["slots"], sorted(scene.slots, key=_natural), "slot", at, _child(node, "slots")[1])
        for s in slots:
            if s in taken:
                raise at.error(f"slot {s} is filled twice ({taken[s]} and this entry)", _child(node, "slots")[1])
            taken[s] = f"fill entry {i + 1}"
        objs = _names(entry.get("objects", "*"), sorted(scene.objects, key=_natural), "object", at, _child(node, "objects")[1] or node)
        if "type" in entry:
            objs = [o for o in objs if scene.objects[o].type.name == entry["type"]]
            if not objs:
                raise at.error(f"no object of type {entry['type']!r} among them", _child(node, "type")[1])
        objs = [o for o in objs if o not in placed]
        goal.fill.append(([Target(scene.slot(s).pose, s, s) for s in slots], objs))
    if not goal.place and not goal.fill:
        raise at.error("nothing to do: give place (objects to targets) or fill (slots to fill)")
    _apart(goal, at, place_node, fill_node)
    _occupied(goal, at, place_node, fill_node)
    for o in goal.objects:  # what plan-task cannot carry: said before any planning
        if scene.object(o).type.hands == 2:
            node = _child(place_node, o)[0] if o in goal.place else fill_node
            raise at.error(f"{o} (a {scene.object(o).type.name}) is carried with both hands, which plan-task does not plan: "
                           f"write its steps yourself (grab_both {o}, place_both {o} at ...) and leave it out of the goal", node)  # fmt: skip
    return goal


def _apart(goal: Goal, at: _At, place_node, fill_node) -> None:
    """No two targets of the goal so close that what stands on them would overlap: each of
    ``place``'s objects at its target against the others', and against each slot to fill
    (with the widest object that may fill it)."""
    scene = goal.scene
    names = list(goal.place)
    for k, name in enumerate(names):
        node = _child(place_node, name)[1]
        for other in names[:k]:
            if problem := overlap_problem(scene, {name: goal.place[name].pose, other: goal.place[other].pose}, name):
                raise at.error(f"the targets of {other} and {name} are too close: {problem.replace(' at its target', ' there')}", node)
        for slots, objs in goal.fill:
            if not objs:
                continue
            widest = max(objs, key=lambda o: scene.object(o).type.footprint_radius)
            for t in slots:
                if overlap_problem(scene, {name: goal.place[name].pose, widest: t.pose}, name):  # (place's objects fill no slot)
                    raise at.error(f"{name}'s target {goal.place[name].label} overlaps slot {t.label} (to be filled, by {widest} "
                                   f"say): the two objects would stand in each other's way", node)  # fmt: skip


def _enough(goal: Goal, at: _At, fill_node) -> None:
    """As many objects as slots, per fill entry and in all, once what is in place already stays."""
    if not goal.place and not any(slots for slots, _ in goal.fill):
        raise at.error(f"nothing to do: every target holds one of its objects at the start already ({_short(sorted(goal.already, key=_natural))})")
    stay = f" ({_short([f'{o} stands on {t} already' for t, o in sorted(goal.already.items())])})" if goal.already else ""
    pool = {o for _, objs in goal.fill for o in objs}
    need = sum(len(slots) for slots, _ in goal.fill)
    if need > len(pool):
        raise at.error(f"{_n(need, 'slot')} to fill but only {_n(len(pool), 'object')} may fill them{stay}", fill_node)
    for slots, objs in goal.fill:
        if len(slots) > len(objs):
            raise at.error(f"{_n(len(slots), 'slot')} ({_short([s.label for s in slots])}) but {_n(len(objs), 'object')} that may fill them{stay}", fill_node)


IN_PLACE_M = 0.02  # an object this close to its target (horizontally) stands on it already and stays


def _occupied(goal: Goal, at: _At, place_node, fill_node) -> None:
    """Targets where an object stands at the start: one that may stay there stays (the target
    counts as done, ``goal.already``); another of the goal's objects makes the target wait for
    it to leave (``Target.occupant``: the plan moves it away first); any other object is an error."""
    scene = goal.scene
    reach = max((scene.object(o).type.footprint_radius for o in goal.objects), default=0.0)

    def standing(t: Target, within: float | None = None) -> str | None:
        """The object whose footprint overlaps what is put on t (``within``: the object whose
        position is within that distance of t's: it stands on t)."""
        for name, o in scene.objects.items():
            d = np.subtract(o.pose.position, t.pose.position)
            if abs(d[2]) < 0.5 * reach + 0.02 and math.hypot(d[0], d[1]) < (o.type.footprint_radius + reach if within is None else within):
                return name
        return None

    stays: set[str] = set()
    for name, t in list(goal.place.items()):
        if standing(t, IN_PLACE_M) == name:
            goal.already[t.label] = name
            stays.add(name)
            del goal.place[name]
    for slots, objs in goal.fill:
        for s in list(slots):
            o = standing(s, IN_PLACE_M)
            if o is not None and o in objs and o not in goal.place and o not in stays:
                goal.already[s.label] = o
                stays.add(o)
                slots.remove(s)
    goal.fill = [(slots, [o for o in objs if o not in stays]) for slots, objs in goal.fill]
    _enough(goal, at, fill_node)  # before what stands in the way: a slot left over is the first thing to say
    moving = set(goal.objects)
    for name, t in goal.place.items():  # (an object beside its own target leaves it as it is taken: no wait)
        occupant = standing(t)
        goal.place[name] = _clear(t, None if occupant == name else occupant, moving, goal.already, at, _child(place_node, name)[1])
    for name in goal.place:  # objects that stand on each other's targets: each would wait for the other
        ring, o = [name], goal.place[name].occupant
        while o in goal.place and o not in ring:
            ring.append(o)
            o = goal.place[o].occupant
        if o == name and len(ring) > 1:
            raise at.error(f"{' and '.join(ring)} stand on each other's targets: each would have to leave before the other arrives "
                           f"(plan-task does not put one aside first; give one of them another target)", _child(place_node, name)[0])  # fmt: skip
    for k, (slots, _) in enumerate(goal.fill):
        node = fill_node.value[k] if fill_node is not None else None
        slots[:] = [_clear(s, standing(s), moving, goal.already, at, node) for s in slots]
    goal.fill = [(slots, objs) for slots, objs in goal.fill if slots]


def _clear(t: Target, occupant: str | None, moving: set[str], already: dict[str, str], at: _At, node) -> Target:
    if occupant is None:
        return t
    if occupant in already.values():
        home = next(k for k, o in already.items() if o == occupant)
        raise at.error(f"{t.label} lies where {occupant} stands, which stays on {home} (in place already): what is put on "
                       f"{t.label} would stand on it", node)  # fmt: skip
    if occupant not in moving:
        raise at.error(f"{t.label} is taken by {occupant}, which stands there at the start and which the goal does not move "
                       f"(give it a target under place, or add it to a fill entry's objects)", node)  # fmt: skip
    return dataclasses.replace(t, occupant=occupant)


def _natural(name: str):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def _n(k: int, thing: str) -> str:
    return f"{k} {thing}" + ("" if k == 1 else "s")


def _short(names: list[str]) -> str:
    return ", ".join(names[:4]) + (f", … ({len(names)})" if len(names) > 4 else "")


def _near(name: str, names) -> str:
    import difflib

    close = difflib.get_close_matches(name, list(names), n=1)
    return f"; did you mean {close[0]!r}?" if close else ""


def _names(value, known: list[str], kind: str, at: _At, node) -> list[str]:
    patterns = value if isinstance(value, list) else [value]
    out: list[str] = []
    for p in patterns:
        if not isinstance(p, str):
            raise at.error(f"a {kind} name or glob, not {p!r}", node)
        hits = [n for n in known if fnmatch.fnmatchcase(n, p)] if any(c in p for c in "*?[") else ([p] if p in known else [])
        if not hits:
            raise at.error(f"no {kind} matches {p!r}" + ("" if any(c in p for c in "*?[") else _near(p, known)), node)
        out += [h for h in hits if h not in out]
    return out


def _target(value, scene: Scene, at: _At, node, taken: dict, who: str) -> Target:
    if isinstance(value, str):
        if value not in scene.slots:
            raise at.error(f"unknown slot {value!r}" + _near(value, scene.slots), node)
        if value in taken:
            raise at.error(f"slot {value} is filled twice ({taken[value]} and {who})", node)
        taken[value] = who
        return Target(scene.slot(value).pose, value, value)
    at_value = value.get("at") if isinstance(value, dict) else None
    if not (
        isinstance(at_value, list) and len(at_value) in (3, 4) and all(isinstance(v, (int, float)) and math.isfinite(v) for v in at_value)
    ):
        raise at.error("a target is a slot name or {at: [x, y, z, yaw]} (metres, degrees)", node)
    x, y, z, *yaw = (float(v) for v in at_value)
    yaw_deg = yaw[0] if yaw else 0.0
    return Target(Pose.from_xyz_yaw(x, y, z, math.radians(yaw_deg)), f"({x:g}, {y:g}, {z:g}, {yaw_deg:g})")
