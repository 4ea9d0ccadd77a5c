"""Why a goal cannot be reached, in words that name the real cause (issue 20.6).

A goal that fails validation is explained by what collides at its nearest IK solution (or
at the configuration itself, for a named configuration or `home`): link <-> object, link
<-> link, and -- where the other arm or what it holds is the obstacle -- which arm, and
which step put it there. "Try the other arm" is offered only where that arm reaches the
target and is not itself the obstacle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dsl.graph import Op, OpKind
from executor.goals import ArmGoal
from robots.collision import CollisionChecker, Contact
from robots.ik import IKSolver

CONTACTS_NAMED = 3  # a message names at most this many colliding pairs


@dataclass(frozen=True)
class Failure:
    message: str
    hint: str = ""
    notes: tuple[str, ...] = ()


def other_side(side: str) -> str:
    return "right" if side == "left" else "left"


def explain(
    op: Op,
    goal: ArmGoal,
    q: np.ndarray,
    chk: CollisionChecker,
    ik: dict[str, IKSolver],
    any_ik: bool,
    last_act: dict[str, str],
    start_name: str,
) -> Failure:
    """The failure of ``op``'s goal in the world ``q`` (whole robot) that ``chk`` checks.

    ``last_act``: side -> what that arm did last ("placed cube_c in step 3"), for naming the
    obstacle; ``start_name``: the start configuration's name (what `home` goes back to).
    """
    spec, side = chk.spec, op.arm
    idx = spec.indices(spec.arm(side).group)
    if goal.configuration is not None:
        at = q.copy()
        at[idx] = goal.configuration
        name = f"the start configuration '{start_name}'" if op.kind is OpKind.HOME else f"configuration '{op.configuration}'"
        return Failure(f"{op.describe()}: {name} collides: {named_contacts(chk.contacts(at))}", _obstacle_hint(side, chk, at, last_act))
    tried = (f"tried: {'; '.join(goal.preference)}",) if goal.preference else ()
    if not any_ik:
        return Failure(f"{op.describe()}: out of reach: no IK solution", _reach_hint(op, goal, q, ik, chk), tried)
    sol = _nearest_ik(goal, q, ik[side])
    if sol is None:  # solve_goal found IK but none here: be plain
        return Failure(f"{op.describe()}: every IK solution collides", "", tried)
    at = q.copy()
    at[idx] = sol
    contacts = chk.contacts(at)
    hint = _obstacle_hint(side, chk, at, last_act)
    return Failure(f"{op.describe()}: every IK solution collides; the nearest: {named_contacts(contacts)}", hint, tried)


def named_contacts(contacts: list[Contact]) -> str:
    if not contacts:
        return "no contact at its nearest solution (the others collide)"
    more = len(contacts) - CONTACTS_NAMED
    return ", ".join(map(str, contacts[:CONTACTS_NAMED])) + (f" and {more} more" if more > 0 else "")


def _nearest_ik(goal: ArmGoal, q: np.ndarray, solver: IKSolver) -> np.ndarray | None:
    for pose in goal.poses:
        res = solver.solve(q, pose.to_se3(), max_solutions=1)
        if res.found:
            return res.solutions[0]
    return None


def _obstacle_hint(side: str, chk: CollisionChecker, at: np.ndarray, last_act: dict[str, str]) -> str:
    other = other_side(side)
    if any(chk.arm_of(n) == other for c in chk.contacts(at) for n in (c.a, c.b)):
        did = f": it {last_act[other]}" if other in last_act else ""
        return f"the {other} arm is in the way{did}; move it first (in the step before, or in the same move_both)"
    return ""


def _reach_hint(op: Op, goal: ArmGoal, q: np.ndarray, ik: dict[str, IKSolver], chk: CollisionChecker) -> str:
    """Offer the other arm only where it reaches the target (grabs: where the object stands)."""
    if op.kind is not OpKind.GRAB or not goal.poses:
        return ""
    other = other_side(op.arm)
    if other not in ik or not any(ik[other].solve(q, p.to_se3(), max_solutions=1).found for p in goal.poses):
        return ""
    x, y, _ = chk.target_state.objects[op.object].position if chk.target_state is not None else goal.poses[0].position
    return f"{op.object} stands at ({x:.2f}, {y:.2f}) m, where the {other} arm reaches it: try the {other} arm"
