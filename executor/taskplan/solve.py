"""CP-SAT (OR-Tools) over the cost model (issue 23.3), deterministic: one search worker, a
fixed seed and a deterministic time limit.

1. The lower bound: over every assignment of objects to arms and targets (every slot of a
   fill entry one of its objects, every `place` object its target, no object twice), the
   least max(sum left, sum right) -- the makespan were every step parallel. The solver's
   bound on it is what ``--explain`` prints: no schedule of the model's jobs is shorter.
2. Assignment and pairing in one model: which arm takes which object where, and which left
   and right targets share a synchronous step (a grab step and a place step each); a pair
   costs its two steps -- the longer arm's time where they can be parallel or joint, the sum
   where they must be sequential, more where an arm ends in the shared band (the next step
   cannot be parallel) -- a job without a partner runs alone; minimise the sum.
3. Order: the pairs in the order that makes each next transit shortest from where the arms
   stand (nearest first), each after the steps that move away what stands on its targets; the
   predicted durations follow the arms from step to step.

An object standing on a target at the start must move (stage 1 and 2), never in the pair that
fills its spot; steps that would wait for each other in a ring through a pair run that pair as
two steps, and a ring of single jobs is cut from stage 2's model, which is solved again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from executor.taskplan.goal import _natural
from executor.taskplan.model import Cover, Job, Model, longer_arm_s, mover
from executor.taskplan.relay import Relay

#: a pair whose steps cannot run in parallel costs this much more in the pairing: its joint
#: steps ran 1.1x their prediction where parallel ones ran 1.0x (DLR logo, measured)
NOT_PARALLEL_FACTOR = 1.1
#: ... and the step after one that leaves an empty hand in the shared band runs joint instead of
#: parallel: the robot's ``band_exit_s`` (robots/<robot>/profile.yaml) is added to such a step
MAX_CYCLE_CUTS = 20  # steps that would wait for each other (objects standing on each other's targets): cut, solved again
MAX_DETERMINISTIC_S = 0.5  # CP-SAT's deterministic time limit of the assignment and pairing (one worker: the same answer every time)
BOUND_DETERMINISTIC_S = 0.2  # ... and of the lower bound
LIMIT_SCALES = (1, 4, 16)  # a solve that stops knowing nothing (UNKNOWN) goes on to 4x, then 16x its limit


@dataclass
class Step:
    left: Job | None
    right: Job | None
    grab_s: float = 0.0
    place_s: float = 0.0
    grab_strategy: str = ""
    place_strategy: str = ""
    relay: Relay | None = None  # an object both arms take in turn (left and right are None then)

    @property
    def jobs(self) -> list[Job]:
        return [j for j in (self.left, self.right) if j is not None]


class Unplannable(Exception):
    """The model has no plan for a reason other than reach (which ``None`` from a solve means):
    the message says which."""


@dataclass
class Plan:
    steps: list[Step]
    home_s: float
    lower_bound_s: float  # the solver's bound on max(sum left, sum right) (the baseline: its own)
    status: str  # the solvers' statuses

    @property
    def makespan_s(self) -> float:
        return sum(s.grab_s + s.place_s for s in self.steps) + self.home_s


def _ms(t: float) -> int:
    return round(1000 * t)


def _solver(seed: int, limit_s: float | None = None):
    from ortools.sat.python import cp_model

    s = cp_model.CpSolver()
    s.parameters.num_workers = 1
    s.parameters.random_seed = seed
    s.parameters.max_deterministic_time = limit_s or MAX_DETERMINISTIC_S
    # the full linear relaxation (every constraint's LP, cuts): the assignment-and-pairing model's
    # bound then meets its best solution -- the DLR logo's proven OPTIMAL in 0.3 s of wall time,
    # where the default relaxation (level 1) left the bound at half the objective and stopped
    # FEASIBLE at the limit after 2.1 s, still improving
    s.parameters.linearization_level = 2
    return s


def _solved(m, seed: int, limit_s: float):
    """CP-SAT on ``m`` within ``limit_s`` (deterministic), the limit x4 and x16 where the solver
    stopped knowing nothing yet (UNKNOWN: a large goal) -- never read as "no assignment": (solver, status)."""
    from ortools.sat.python import cp_model

    for scale in LIMIT_SCALES:
        solver = _solver(seed, limit_s * scale)
        status = solver.Solve(m)
        if status != cp_model.UNKNOWN:
            break
    return solver, status


def lower_bound(model: Model, seed: int, banned_jobs: set) -> tuple[float, str] | None:
    """Stage 1: min max(sum left, sum right) over every assignment of the model's jobs -- the
    solver's bound on it; None where no assignment reaches every target."""
    from ortools.sat.python import cp_model

    m, jobs, x, relays, r = _assignment(model, banned_jobs)
    total = {s: sum(_ms(jobs[i].duration_s) * x[i] for i in range(len(jobs)) if jobs[i].arm == s)
             + sum(_ms(rl.giver_s if rl.giver == s else rl.receiver_s) * r[k] for k, rl in enumerate(relays)) for s in ("left", "right")}  # fmt: skip
    M = m.NewIntVar(0, sum(_ms(j.duration_s) for j in jobs) + sum(_ms(rl.duration_s) for rl in relays) + 1, "makespan")
    m.Add(total["left"] <= M)
    m.Add(total["right"] <= M)
    m.Minimize(M)
    solver, status = _solved(m, seed, BOUND_DETERMINISTIC_S)
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return None
    return solver.BestObjectiveBound() / 1000, solver.StatusName(status)


def _assignment(model: Model, banned_jobs: set):
    """The model with one bool per job and one per relay: every fill slot gets one of its
    objects, every `place` object its target, no object twice."""
    from ortools.sat.python import cp_model

    jobs = [j for j in model.jobs if j.key not in banned_jobs]
    relays = [rl for rl in model.relays if rl.key not in banned_jobs]
    m = cp_model.CpModel()
    x = [m.NewBoolVar(f"x{i}") for i in range(len(jobs))]
    r = [m.NewBoolVar(f"r{k}") for k in range(len(relays))]
    by_target: dict[str, list] = {}
    by_obj: dict[str, list] = {}
    for v, j in [*zip(x, jobs, strict=True), *zip(r, relays, strict=True)]:
        by_target.setdefault(j.target.label, []).append((v, j))
        by_obj.setdefault(j.obj, []).append((v, j))
    for slots, _ in model.goal.fill:
        for s in slots:
            m.Add(sum(v for v, _ in by_target.get(s.label, [])) == 1)
    for o, t in model.goal.place.items():
        m.Add(sum(v for v, j in by_obj.get(o, []) if j.target.label == t.label) == 1)
    for got in by_obj.values():
        m.Add(sum(v for v, _ in got) <= 1)
    for t in model.goal.all_targets():  # what stands on a target leaves it
        if t.occupant is not None:
            m.Add(sum(v for v, _ in by_obj.get(t.occupant, [])) == 1)
    return m, jobs, x, relays, r


def assign_and_pair(model: Model, seed: int, banned_jobs: set, banned_pairs: set) -> tuple[list[Step], str] | None:
    """Stage 2: which arm takes which object where, and which left and right targets share a
    step, in one model. A pair's cost is its two steps (the longer arm, or the sum where they
    must run in turn) for the typical job of each arm and target; the objects chosen add what
    their own jobs take beyond that typical one."""
    from ortools.sat.python import cp_model

    m, jobs, x, relays, r = _assignment(model, banned_jobs)
    typical: dict[tuple[str, str], Job] = {}  # (arm, target) -> its shortest job
    for j in jobs:
        k = (j.arm, j.target.label)
        if k not in typical or j.duration_s < typical[k].duration_s:
            typical[k] = j
    band_exit = model.spec.band_exit_s
    z = {}  # (arm, target) -> the arm puts something there
    for arm, t in typical:
        z[arm, t] = m.NewBoolVar(f"z{arm}{t}")
        m.Add(z[arm, t] == sum(x[i] for i, j in enumerate(jobs) if j.arm == arm and j.target.label == t))
    y, cost = {}, {}
    for (al, tl), jl in typical.items():
        if al != "left":
            continue
        for (ar, tr), jr in typical.items():
            if ar != "right" or tl == tr or (tl, tr) in banned_pairs:
                continue
            g, gs = model.step_s(jl, jr, "grab")
            p, ps = model.step_s(jl, jr, "place")
            shared = gs != "parallel" or ps != "parallel"
            stays = model.ends_in_band(jl) or model.ends_in_band(jr)  # it leaves an arm in the band: the next step is not parallel either
            y[tl, tr] = m.NewBoolVar(f"y{tl}_{tr}")
            cost[tl, tr] = _ms((g + p) * (NOT_PARALLEL_FACTOR if shared else 1.0) + (band_exit if stays else 0.0))
            m.AddImplication(y[tl, tr], z["left", tl])
            m.AddImplication(y[tl, tr], z["right", tr])
    single = {}
    for (arm, t), j in typical.items():
        partners = [v for (tl, tr), v in y.items() if (tl if arm == "left" else tr) == t]
        m.Add(sum(partners) <= z[arm, t])
        single[arm, t] = _ms(j.duration_s + (band_exit if model.ends_in_band(j) else 0.0)) * (z[arm, t] - sum(partners))
    stands_on = {t.occupant: t.label for t in model.goal.all_targets() if t.occupant is not None}
    for i, j in enumerate(jobs):  # a pair cannot put one object where the other stood: it must have left before
        if j.obj in stands_on:
            v = y.get((stands_on[j.obj], j.target.label) if j.arm == "right" else (j.target.label, stands_on[j.obj]))
            if v is not None:
                m.AddBoolOr([v.Not(), x[i].Not()])
    extra = sum(_ms(j.duration_s - typical[j.arm, j.target.label].duration_s) * x[i] for i, j in enumerate(jobs))
    # a relay's steps run alone; after a hand-over the giver stands in the band (backed off), as
    # after a crossing: the next step is not parallel either (a put-down's giver goes home)
    alone = sum(_ms(rl.duration_s + (band_exit if rl.how == "handover" else 0.0)) * r[k] for k, rl in enumerate(relays))
    m.Minimize(sum(cost[k] * v for k, v in y.items()) + sum(single.values()) + extra + alone)
    for _cut in range(MAX_CYCLE_CUTS + 1):
        solver, status = _solved(m, seed, MAX_DETERMINISTIC_S)
        if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            return None
        chosen = {(j.arm, j.target.label): (i, j) for i, j in enumerate(jobs) if solver.Value(x[i])}
        steps, used, why = [], set(), []
        for (tl, tr), v in y.items():
            if solver.Value(v):
                steps.append(Step(chosen["left", tl][1], chosen["right", tr][1]))
                why.append([v, x[chosen["left", tl][0]], x[chosen["right", tr][0]]])
                used |= {("left", tl), ("right", tr)}
        for k, (i, j) in sorted(chosen.items()):
            if k not in used:
                steps.append(Step(j, None) if j.arm == "left" else Step(None, j))
                why.append([x[i]])
        for k, rl in enumerate(relays):
            if solver.Value(r[k]):
                steps.append(Step(None, None, relay=rl))
                why.append([r[k]])
        cycle = _split_rings(model, steps, why)
        if cycle is None:
            return steps, solver.StatusName(status)
        # single jobs that wait for each other whatever the pairing: not all of these choices again
        involved = [v for k in cycle for v in why[k]]
        m.Add(sum(involved) <= len(involved) - 1)
    raise Unplannable(
        f"every assignment the solver found in {MAX_CYCLE_CUTS + 1} tries had steps that wait for each other in a ring "
        "(objects standing on each other's targets, each to leave before the other arrives)"
    )


def _split_rings(model: Model, steps: list[Step], why: list[list]) -> list[int] | None:
    """Steps that wait for each other in a ring through a pair (each of its two jobs waits for
    another step, which waits for the pair's other job): the pair whose two jobs alone cost least
    over it runs as two steps, until no ring is left -- as the baseline does. (A cut and a new
    solve instead took more than 20 solves on dense goals, each optimum another ring.) Returns
    a ring left among single jobs and relays (the objects' own order), or None; ``steps`` and
    ``why`` are changed in place."""
    while (cycle := find_cycle(steps)) is not None:
        pairs = [k for k in cycle if steps[k].left and steps[k].right]
        if not pairs:
            return cycle

        def loss(k: int) -> float:
            jl, jr = steps[k].left, steps[k].right
            return jl.duration_s + jr.duration_s - sum(model.step_s(jl, jr, phase)[0] for phase in ("grab", "place"))

        k = min(pairs, key=lambda k: (loss(k), k))
        st, (_, xl, xr) = steps[k], why[k]
        steps[k : k + 1] = [Step(st.left, None), Step(None, st.right)]
        why[k : k + 1] = [[xl], [xr]]
    return None


def moves(st: Step) -> list[tuple[str, object]]:
    """(object, target) of each object a step moves."""
    return [(st.relay.obj, st.relay.target)] if st.relay is not None else [(j.obj, j.target) for j in st.jobs]


def predecessors(steps: list[Step]) -> list[set[int]]:
    """Per step, the steps that must come before it: those that move away an object standing on
    one of its targets (a step of its own when it moves that object itself: a pair that cannot be)."""
    mover_of = {obj: k for k, st in enumerate(steps) for obj, _ in moves(st)}
    return [{mover_of[t.occupant] for obj, t in moves(st) if t.occupant in mover_of and t.occupant != obj} for st in steps]


def find_cycle(steps: list[Step]) -> list[int] | None:
    """Steps that wait for each other (a cycle of ``predecessors``), or None."""
    pred = predecessors(steps)
    state = [0] * len(steps)  # 0 new, 1 on the path, 2 done
    path: list[int] = []

    def visit(k: int) -> list[int] | None:
        state[k] = 1
        path.append(k)
        for p in sorted(pred[k]):
            if state[p] == 1:
                return path[path.index(p) :]
            if state[p] == 0 and (got := visit(p)) is not None:
                return got
        state[k] = 2
        path.pop()
        return None

    for k in range(len(steps)):
        if state[k] == 0 and (got := visit(k)) is not None:
            return got
    return None


def topological(steps: list[Step]) -> list[Step]:
    """``steps`` in their order where no step must wait for a later one; else each step as soon
    as what it waits for has gone before (the order's own ranking among those ready)."""
    pred = predecessors(steps)
    done: set[int] = set()
    out = []
    while len(out) < len(steps):
        k = next(k for k in range(len(steps)) if k not in done and pred[k] <= done)
        done.add(k)
        out.append(steps[k])
    return out


def _mover(model: Model):
    """move_s(side, from, to): the model's duration of one straight arm motion; where each arm starts."""
    spec = model.spec
    return mover(spec), {s: model.q0[spec.indices(spec.arm(s).group)].copy() for s in spec.arms}


def order(model: Model, steps: list[Step]) -> tuple[list[Step], float]:
    """Stage 3: the pairs that can run in parallel first (an arm that ends a step inside the
    shared band makes the next step non-parallel too), the others after them; within each,
    the farthest targets first -- an object put down near the robot first would stand in the
    way of the hand carrying the next one past it (the precedence of 23.2); a step whose target
    another object stands on comes after the step that moves that one away (``topological``)."""
    spec, kin = model.spec, model.kin
    mount = {s: kin.frame_pose(model.q0, spec.arm(s).mount).translation[:2] for s in spec.arms}

    def far(st: Step) -> float:
        ends = [(j.target, j.arm) for j in st.jobs] or [(st.relay.target, st.relay.receiver)]
        return -max(float(np.hypot(*(np.asarray(t.pose.position[:2]) - mount[arm]))) for t, arm in ends)

    out = []
    for band in (False, True):  # a relay passes through the band
        out += sorted((s for s in steps if (s.relay is not None or any(model.in_band(j) for j in s.jobs)) == band), key=far)
    return evaluate(model, topological(out))


def evaluate(model: Model, steps: list[Step]) -> tuple[list[Step], float]:
    """The steps' predicted durations and strategies in this order (each judged from where the
    arms stand before it, as the classifier will), and the final `home`'s."""
    move_s, at = _mover(model)
    home_at = dict(at)
    kin, spec = model.kin, model.spec
    q = model.q0.copy()
    y = {s: float(kin.tcp_pose(q, s).translation[1]) for s in spec.arms}
    for st in steps:
        if st.relay is not None:
            rl = st.relay
            st.grab_s, st.place_s = rl.steps_s(move_s, at)
            st.grab_strategy, st.place_strategy = "single", rl.how
            at[rl.giver], at[rl.receiver] = rl.q_back, rl.q_place
            y[rl.giver], y[rl.receiver] = rl.back_y, rl.place_y
            continue
        grab = {j.arm: move_s(j.arm, at[j.arm], j.q_grasp) for j in st.jobs}
        place = {j.arm: j.transfer_s for j in st.jobs}
        st.grab_strategy = st.place_strategy = "single"
        if st.left and st.right:
            st.grab_strategy = model.strategy(st.left, st.right, "grab", y)
            st.place_strategy = model.strategy(st.left, st.right, "place")
        st.grab_s = sum(grab.values()) if st.grab_strategy == "sequential" else max(grab.values())
        st.place_s = sum(place.values()) if st.place_strategy == "sequential" else max(place.values())
        for j in st.jobs:
            at[j.arm] = j.q_place
            y[j.arm] = j.place_y
    return steps, max(move_s(s, at[s], home_at[s]) for s in at)


def uncrossed(model: Model, steps: list[Step], banned_jobs: set, banned_pairs: set) -> list[Step]:
    """A pair whose places cross over (the left hand's target to the right of the right
    hand's) takes its targets the other way round where both arms reach them so and that costs
    no more than the crossed place at CROSSED_PLACE_FACTOR its estimate: the arms then need not
    pass each other in a joint motion, which the model's longer-arm estimate undercounts
    (crossed joint places ran 1.5-2x their estimate in the DLR logo's executed runs). Done after
    the solver, not in its model: costed there, they made the solver pick other crossed pairs
    (it never proves this model optimal). (A local search over target and partner swaps with
    the model's sequence-aware cost was tried too: its cost is no guide -- the DLR logo ran
    54.9 s instead of 51.4 s, and it took 10 s.)"""
    index = {j.key: j for j in model.jobs if j.key not in banned_jobs}
    out = []
    for st in steps:
        left, right = st.left, st.right
        if left and right and left.place_y < right.place_y:
            l2, r2 = index.get((left.obj, "left", right.target.label)), index.get((right.obj, "right", left.target.label))
            if l2 and r2 and (l2.target.label, r2.target.label) not in banned_pairs:
                now = model.step_s(left, right, "grab")[0] + CROSSED_PLACE_FACTOR * model.step_s(left, right, "place")[0]
                then = sum(model.step_s(l2, r2, ph)[0] for ph in ("grab", "place"))
                swapped = Step(l2, r2)
                if then <= now and find_cycle([*out, swapped, *steps[len(out) + 1 :]]) is None:
                    st = swapped
        out.append(st)
    return out


CROSSED_PLACE_FACTOR = 1.5  # a crossed pair's place against its estimate, when ``uncrossed`` weighs the other way round


def solve(model: Model, seed: int = 1, banned_jobs: set | None = None, banned_pairs: set | None = None) -> Plan | None:
    """Stages 1-3. The two solves are independent: they run side by side (CP-SAT lets go of
    Python's lock while it searches), each with its one worker and deterministic limit -- the
    same answers as one after the other."""
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=1) as pool:
        bounding = pool.submit(lower_bound, model, seed, banned_jobs or set())
        got = assign_and_pair(model, seed, banned_jobs or set(), banned_pairs or set())
        bound = bounding.result()
    if got is None or bound is None:
        return None
    steps, status = got
    steps = uncrossed(model, steps, banned_jobs or set(), banned_pairs or set())
    steps, home = order(model, steps)
    steps, home = best_ways(model, steps, home, banned_jobs or set())
    return Plan(steps, home, bound[0], f"lower bound {bound[1]}, assignment and pairing {status}")


def best_ways(model: Model, steps: list[Step], home: float, banned_jobs: set) -> tuple[list[Step], float]:
    """Each object that changes sides the way that makes the whole plan shortest by the
    sequence-aware estimate (``evaluate``: every arm from where it stands), not the solver's
    sequence-free one: a hand-over's receiver comes from where its last place left it, not from
    the model's reference (on the dual Panda's relay goals the sequence-free estimate of a
    hand-over was up to twice the validated one)."""
    if not model.relays:
        return steps, home
    ways: dict[tuple[str, str], list[Step]] = {}
    for rl in model.relays:
        if rl.key not in banned_jobs:
            ways.setdefault((rl.obj, rl.target.label), []).append(Step(None, None, relay=rl))
    for j in model.jobs:
        if (j.obj, j.target.label) in ways and j.key not in banned_jobs:
            ways[j.obj, j.target.label].append(Step(j, None) if j.arm == "left" else Step(None, j))
    best = sum(st.grab_s + st.place_s for st in steps) + home
    for k, st in enumerate(list(steps)):
        one = st.relay or (st.jobs[0] if len(st.jobs) == 1 else None)
        for alt in ways.get((one.obj, one.target.label), []) if one is not None else []:
            trial = [*steps[:k], Step(alt.left, alt.right, relay=alt.relay), *steps[k + 1 :]]
            trial, h = evaluate(model, trial)
            total = sum(x.grab_s + x.place_s for x in trial) + h
            if total < best - 1e-9:
                steps, home, best = trial, h, total
    return evaluate(model, steps)


def greedy(model: Model, banned_jobs: set | None = None, banned_pairs: set | None = None) -> Plan | None:
    """The baseline, nearest pairs first (the hand-written scripts' rule, thesis 5.2.1 fn. 5):
    each arm takes its objects nearest the main table's centre first, to the targets only it
    reaches (in natural order), then to the shared ones; the two arms take turns, and the k-th
    left job goes with the k-th right job, in that order (a pair validation refused: two
    one-arm steps)."""
    banned_jobs, banned_pairs = banned_jobs or set(), banned_pairs or set()
    goal = model.goal
    reach: dict[str, set[str]] = {}
    for j in model.jobs:
        reach.setdefault(j.target.label, set()).add(j.arm)
    centre = np.array(goal.scene.supports[0].pose.position[:2]) if goal.scene.supports else np.zeros(2)

    def dist(o: str) -> float:
        return float(np.linalg.norm(np.array(goal.scene.object(o).pose.position[:2]) - centre))

    free = {t.label for t in goal.all_targets()}
    taken: set[str] = set()
    lists: dict[str, list[Job]] = {"left": [], "right": []}
    leaves = {t.occupant for t in goal.all_targets() if t.occupant is not None}  # what stands on a target goes first
    first: dict[str, set[str]] = {}  # object -> the objects that must leave before it arrives

    def waits(obj: str, target) -> bool:
        """Taking ``obj`` to ``target`` would make two objects wait for each other."""
        todo, seen = [obj], set()
        while todo:
            o = todo.pop()
            if o == target.occupant and o != obj:  # (an object beside its own target leaves it as it is taken)
                return True
            seen.add(o)
            todo += [p for p, before in first.items() if o in before and p not in seen]
        return False

    fits = lambda j: j.key not in banned_jobs and (j.obj not in goal.place or goal.place[j.obj].label == j.target.label)  # noqa: E731
    cover = Cover([(j.obj, j.target.label) for j in [*model.jobs, *model.relays] if fits(j)], free)
    if cover.owner is None:
        return None
    progress = True
    while free and progress:
        progress = False
        for side in ("left", "right"):
            options = [j for j in model.jobs if j.arm == side and j.obj not in taken and j.target.label in free and fits(j) and not waits(j.obj, j.target)]
            # nearest first, of the jobs that leave every other target a way to be filled
            for j in sorted(options, key=lambda j: (j.obj not in leaves, len(reach.get(j.target.label, ())) > 1, dist(j.obj), _natural(j.target.label))):
                if cover.take(j.obj, j.target.label):
                    lists[side].append(j)
                    taken.add(j.obj)
                    free.discard(j.target.label)
                    if j.target.occupant is not None:
                        first.setdefault(j.obj, set()).add(j.target.occupant)
                    progress = True
                    break
    relays = []  # what neither arm takes alone: the quickest relay of an object not taken yet
    for rl in sorted(model.relays, key=lambda rl: (rl.duration_s, rl.key)):
        if rl.target.label in free and rl.obj not in taken and fits(rl) and cover.take(rl.obj, rl.target.label):
            relays.append(Step(None, None, relay=rl))
            taken.add(rl.obj)
            free.discard(rl.target.label)
    if free or leaves - taken:
        return None
    n = max(len(lists["left"]), len(lists["right"]))
    steps = []
    for k in range(n):
        jl, jr = (lists[s][k] if k < len(lists[s]) else None for s in ("left", "right"))
        if jl and jr and (jl.target.label, jr.target.label) in banned_pairs:
            steps += [Step(jl, None), Step(None, jr)]
        else:
            steps.append(Step(jl, jr))
    steps += relays
    while (cycle := find_cycle(steps)) is not None:  # pairs that wait for each other: apart (the objects' order has no cycle)
        k = next((k for k in cycle if steps[k].left and steps[k].right), None)
        if k is None:
            raise Unplannable("the objects that change sides would wait for each other in a ring (each standing on another's target)")
        st = steps[k]
        steps[k : k + 1] = [Step(st.left, None), Step(None, st.right)]
    steps, home = evaluate(model, topological(steps))
    return Plan(steps, home, longer_arm_s([j for st in steps for j in st.jobs]), "greedy: nearest pairs first")

