"""The strategy of a two-arm step (thesis fig. 5.9), as a pure function with a reason.

Disjoint targets (and starts) -> 2 x 7 DOF in two processes, executed in parallel.
Otherwise, if the two goal configurations together are collision-free -> one 14-DOF
plan, executed simultaneously. Otherwise -> 2 x 7 DOF planned independently and
executed one after the other.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from executor.regions import Regions

CROSS_TOLERANCE_M = 0.005  # a target this close to the wall's plane is not crossed over


class Strategy(enum.Enum):
    PARALLEL = "parallel"  #: 2 x 7 DOF, two worlds with the wall, simultaneous execution
    JOINT = "joint"  #: one 14-DOF plan without the wall, simultaneous execution
    SEQUENTIAL = "sequential"  #: 2 x 7 DOF, executed one arm after the other
    SINGLE = "single"  #: one arm moves (7 DOF)
    HAND = "hand"  #: only a hand opens or closes

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class ArmSituation:
    """What the classifier needs of one arm in a step."""

    side: str
    start_y: float  # TCP y before the step [m]
    goal_y: float  # TCP y at the goal [m]
    carried_radius: float = 0.0  # footprint radius of the held object [m] (0: none)
    has_goal: bool = True  # False when the arm's IK found no goal


@dataclass(frozen=True)
class Decision:
    strategy: Strategy
    reason: str
    forced: bool = False  # by --strategy or the script's `using`: kept, never replaced by another
    wall_clear: bool = True  # both arms free of the virtual wall at their starts and goals
    goal_pair: dict | None = None  # joint: the collision-free pair of goal configurations found
    combined_free: bool | None = None  # the two goal configurations together: free, colliding, unknown
    first: str | None = None  # sequential: the arm that must go first (the other's goal is free only once it has left)


def classify(
    left: ArmSituation,
    right: ArmSituation,
    regions: Regions,
    combined_goal_free: bool | None,
    forced: Strategy | None = None,
    forced_by: str = "",
    wall_clear: bool = True,
) -> Decision:
    """Decide per fig. 5.9. ``combined_goal_free`` None: unknown (no goal for an arm).

    ``wall_clear`` False: some part of an arm touches the wall in its start or goal
    configuration although the TCPs lie outside the band (5.1.2's first condition).
    """
    th_l = regions.threshold("left", left.carried_radius)
    th_r = regions.threshold("right", right.carried_radius)
    facts = []
    for arm, th in ((left, th_l), (right, th_r)):
        name = f"Th_{arm.side[0]}"
        where = "outside" if regions.disjoint(arm.side, arm.goal_y, arm.carried_radius) else "inside"
        crossed = (arm.side == "left" and arm.goal_y < regions.wall_y - CROSS_TOLERANCE_M) or (
            arm.side == "right" and arm.goal_y > regions.wall_y + CROSS_TOLERANCE_M
        )
        facts.append(
            f"{arm.side} target y = {arm.goal_y:+.2f} m is {where} the shared band ({name} = {th:+.2f} m){', crossed over' if crossed else ''}"
        )
        if regions.disjoint(arm.side, arm.goal_y, arm.carried_radius) and not regions.disjoint(arm.side, arm.start_y, arm.carried_radius):
            facts.append(f"{arm.side} start y = {arm.start_y:+.2f} m is inside it")
    if forced is not None:
        return Decision(forced, f"{forced_by}; " + "; ".join(facts), forced=True, wall_clear=wall_clear, combined_free=combined_goal_free)
    disjoint = all(regions.disjoint(a.side, y, a.carried_radius) for a in (left, right) for y in (a.start_y, a.goal_y))
    if disjoint and not wall_clear:  # (a forced parallel step is checked by validation instead)
        facts.append("but an arm touches the virtual wall in its start or goal configuration")
        disjoint = False
    if disjoint:
        return Decision(Strategy.PARALLEL, "; ".join(facts) + ": the arms cannot meet")
    if combined_goal_free:
        return Decision(Strategy.JOINT, "; ".join(facts) + "; combined goal configuration is collision-free")
    if combined_goal_free is None:
        return Decision(Strategy.SEQUENTIAL, "; ".join(facts) + "; no combined goal to check")
    return Decision(Strategy.SEQUENTIAL, "; ".join(facts) + "; the two goal configurations collide")
