"""How a task runs (``bimanual run``'s options, a campaign's row, a served run): the seed,
the strategy setting, the planner and its deadline, the timing, the collision back-end, what
is recorded and kept."""

from __future__ import annotations

import dataclasses
import math

from executor.strategies.context import PlanSettings

DEFAULT_DEADLINE_S = 5.0
#: a motion the search plans (it detours): searched this many times, the shortest timed motion
#: kept -- the DLR logo's detouring steps varied by up to 1.4x between seeds (2026-12-22)
DEFAULT_SEARCHES = 3
#: ... in physics (runs with straight approach pieces) once: with three the DLR logo moved 9 %
#: less on seeds 1-3 but placed 21 / 19 / 22 of its 22 cubes within 5 mm and 3 deg instead of
#: 22 / 20 / 22 (2026-12-22; seed 2's final `home`, whose start lay inside the padding, no longer
#: fails since the planner moves such a start out first)
PHYSICS_SEARCHES = 1


@dataclasses.dataclass(frozen=True)
class RunSettings:
    seed: int = 1
    strategy: str = "auto"  # auto | parallel | joint | sequential
    planner: str = "RRTConnect"
    deadline_s: float = DEFAULT_DEADLINE_S
    resolution_rad: float = math.radians(1.0)
    record: bool = False
    verbose: bool = False
    plan_ahead: bool = False  # thesis 7.1: plan the next step while this one executes
    realtime: bool = False  # execute at the robot's speed (wall-clock paced), as the real robot would
    keep_motions: bool = False  # keep every executed trajectory (Runner.motions), e.g. to export them
    timing: str = "continuous"  # continuous (corners blended) | segments (rest to rest on every piece)
    collision: str = "fast"  # fast | coal: the planners' collision back-end (the simulator re-checks with coal)
    #: > 0: a hand touches what it does not hold (a grab's object, a released one) only on straight
    #: pieces this long at a motion's ends (planners/approach.py); physics runs use APPROACH_M
    approach_m: float = 0.0
    search: str = "ompl"  # ompl | compiled: RRT-Connect and the smoother compiled beside the fast core (planners/rrt_kernel.py)
    #: a motion the search plans: the shortest of this many searches (PlanRequest.searches); None:
    #: DEFAULT_SEARCHES, PHYSICS_SEARCHES where a hand touches only on straight pieces (physics)
    searches: int | None = None

    def planning(self) -> PlanSettings:
        return PlanSettings(self.seed, self.strategy, self.planner, self.deadline_s, self.resolution_rad, self.timing, self.collision,
                            self.approach_m, self.search, self.searches_used)  # fmt: skip

    @property
    def searches_used(self) -> int:
        return self.searches or (PHYSICS_SEARCHES if self.approach_m > 0 else DEFAULT_SEARCHES)
