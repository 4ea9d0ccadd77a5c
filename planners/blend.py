"""Continuous timing of a whole path: the arm does not stop at its corners (issue 11).

``segments`` timing (planners/timing.py) stops at every corner of the smoothed path: each
straight piece runs from rest to rest, so that the motion stays exactly on the checked
segments. Here every interior corner is **blended**, as in linear-segments-with-blends
timing of industrial controllers:

* **Straight pieces** run on the segments themselves: a 1-D Ruckig profile of the
  distance along the segment, time-optimal under the tightest of the joints' velocity,
  acceleration and jerk limits (scaled by the segment's direction), from the speed the
  previous blend left with to the speed the next one needs. Exactly on the checked segment.
* **Blends** leave the incoming segment at distance r_in before the corner, with velocity
  v_in along it, and join the outgoing one r_out after it, with v_out along that one. The
  velocity moves from v_in to v_out along a smoothstep, v(t) = v_in + (v_out - v_in)
  h(t / tau) with h(x) = 3x^2 - 2x^3: acceleration and jerk are zero at both ends (they
  join the straight pieces without a jump in acceleration), the velocity is a convex mix of
  two velocities within the limits, the peak acceleration is 1.5 |dv| / tau and the peak
  jerk 6 |dv| / tau^2 -- tau is the shortest blend time meeting both, per joint. The blend
  covers tau (v_in + v_out) / 2, so r_in = tau |v_in| / 2 and r_out = tau |v_out| / 2.

Velocity, acceleration **and jerk** limits are met by construction in both kinds of piece
(and verified from the sampled positions, planners/verify.py, before the planner returns).

A corner's speed starts at the full speed along its segments (the fastest velocity along
each that keeps every joint within its limit), lowered until its blend fits in
``SEGMENT_SHARE`` of each adjoining segment and ``BLEND_RADIUS_RAD`` of the corner. Only
the blends leave the checked path, so only they are checked: their distance from the
path stays below ``max_deviation_rad`` (Euclidean, joint space) and every sample, and every
state between consecutive samples at the planning resolution, is collision-free (the
planner's checker, with its padding). A corner whose blend fails, or whose straight
neighbours cannot reach its speed without running past their segment, is slowed
(``SPEED_LEVELS``; a slower corner has a smaller blend) down to stopping at the corner, as
``segments`` timing does. The same path, limits and checker give the same trajectory.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import ruckig

from planners.errors import PlannersError
from planners.trajectory import Trajectory

MAX_DEVIATION_RAD = 0.15  # default bound on a blend's distance from the path [rad]
BLEND_RADIUS_RAD = 0.6  # largest distance from a corner at which its blend begins or ends [rad]
SEGMENT_SHARE = 0.5  # a blend takes at most this share of each adjoining segment
SPEED_LEVELS = (1.0, 0.75, 0.55, 0.4, 0.28, 0.18, 0.1, 0.0)  # corner speed factors tried in turn; last: stop


@dataclass(frozen=True)
class BlendStats:
    """How the continuous timing went for one path."""

    corners: int  # interior corners of the path
    stops: int  # corners the arm still stops at
    shrunk: int  # corners slowed below their first speed (a deviation, a collision, no room to brake)
    max_deviation_rad: float  # largest distance of a sample from the path


def _axis_limits(e: np.ndarray, vmax, amax, jmax) -> np.ndarray:
    """Velocity, acceleration and jerk limits along unit direction e (the tightest joint's)."""
    w = np.abs(e)
    with np.errstate(divide="ignore"):
        return np.array([float(np.min(np.where(w > 1e-12, x / w, np.inf))) for x in (vmax, amax, jmax)])


class _Straight:
    """A piece on a straight segment: q(t) = a + s(t) e, s a 1-D Ruckig profile.

    Every joint's velocity, acceleration and jerk is the profile's times |e_j|, within
    its limit since the profile's limits are the tightest of the joints' (phase
    synchronisation, made explicit).
    """

    def __init__(self, otg1, a, b, speed_a: float, speed_b: float, limits: np.ndarray) -> None:
        d = b - a
        self.length = float(np.linalg.norm(d))
        self.a, self.e = a, (d / self.length if self.length > 0 else np.zeros_like(d))
        inp = ruckig.InputParameter(1)
        inp.current_position, inp.target_position = [0.0], [self.length]
        inp.current_velocity, inp.target_velocity = [min(speed_a, limits[0])], [min(speed_b, limits[0])]
        inp.current_acceleration = inp.target_acceleration = [0.0]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = ([float(x)] for x in limits)
        self.traj = ruckig.Trajectory(1)
        self.ok = otg1.calculate(inp, self.traj) in (ruckig.Result.Working, ruckig.Result.Finished)
        self.duration = self.traj.duration if self.ok else 0.0
        ext = self.traj.position_extrema[0]
        # a profile that cannot slow down (or speed up) in time runs past the segment's end
        self.overshoot = self.ok and not (ext.min >= -1e-9 and ext.max <= self.length + 1e-9)

    def at_time(self, t: float):
        p, v, acc = self.traj.at_time(t)
        return self.a + p[0] * self.e, v[0] * self.e, acc[0] * self.e


class _Blend:
    """From (start, v_in) to (start + tau (v_in + v_out) / 2, v_out) along a smoothstep in velocity."""

    def __init__(self, start: np.ndarray, v_in: np.ndarray, v_out: np.ndarray, tau: float) -> None:
        self.start, self.v_in, self.dv, self.duration = start, v_in, v_out - v_in, tau

    def at_time(self, t: float):
        tau = self.duration
        x = min(max(t / tau, 0.0), 1.0)
        p = self.start + self.v_in * (x * tau) + self.dv * (tau * (x**3 - 0.5 * x**4))
        v = self.v_in + self.dv * (3 * x**2 - 2 * x**3)
        acc = self.dv * ((6 * x - 6 * x**2) / tau)
        return p, v, acc


def blend_time(dv: np.ndarray, amax: np.ndarray, jmax: np.ndarray) -> float:
    """Shortest smoothstep blend time for a velocity change dv: peak accel 1.5|dv|/tau, peak jerk 6|dv|/tau^2."""
    d = np.abs(dv)
    return float(max(np.max(1.5 * d / amax), np.max(np.sqrt(6.0 * d / jmax)), 1e-9))


@dataclass
class _Corner:
    speed: float  # factor of the full speed along both segments
    tau: float
    r_in: float
    r_out: float


def _corner(path, i, factor, e, v_full, lengths, amax, jmax, cap: float) -> _Corner | None:
    """Corner i's blend at speed factor ``factor`` x its largest fitting speed (None: a stop)."""
    if factor <= 0.0:
        return None

    def blend(s):
        tau = blend_time(s * (v_full[i] * e[i] - v_full[i - 1] * e[i - 1]), amax, jmax)
        return tau, 0.5 * tau * s * v_full[i - 1], 0.5 * tau * s * v_full[i]

    room_in = min(BLEND_RADIUS_RAD, SEGMENT_SHARE * lengths[i - 1])
    room_out = min(BLEND_RADIUS_RAD, SEGMENT_SHARE * lengths[i])

    def fits(s):
        _, r_in, r_out = blend(s)
        return r_in <= room_in and r_out <= room_out

    hi = cap
    if not fits(hi):  # the blend grows with the speed: bisect for the largest that fits
        lo = 0.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if fits(mid) else (lo, mid)
        hi = lo
    s = factor * hi
    if s <= 1e-6:
        return None
    tau, r_in, r_out = blend(s)
    return _Corner(s, tau, r_in, r_out)


def _samples(piece, dt: float) -> np.ndarray:
    T = piece.duration
    ts = np.arange(int(np.floor(T / dt + 1e-9)) + 1) * dt
    if T - ts[-1] > 1e-9:
        ts = np.append(ts, T)
    return np.array([piece.at_time(float(t))[0] for t in ts])


def _distance_to_segment(P: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    dd = float(d @ d)
    t = np.clip((P - a) @ d / dd, 0.0, 1.0) if dd > 0 else np.zeros(len(P))
    return np.linalg.norm(P - (a + t[:, None] * d), axis=1)


def _states_free(P: np.ndarray, is_valid, resolution_rad: float) -> bool:
    from planners.smoothing import segment_states

    return all(is_valid(s) for k in range(1, len(P)) for s in segment_states(P[k - 1], P[k], resolution_rad))


def time_continuous(
    path: np.ndarray,
    joint_names: tuple[str, ...],
    max_velocity: np.ndarray,
    max_acceleration: np.ndarray,
    max_jerk: np.ndarray,
    dt: float,
    is_valid: Callable[[np.ndarray], bool] | None = None,
    resolution_rad: float = float(np.radians(1.0)),
    max_deviation_rad: float = MAX_DEVIATION_RAD,
) -> tuple[Trajectory, BlendStats]:
    """Time a piecewise-linear path (k x n) [rad] with blended corners.

    ``is_valid``: the planner's state check for the blends (None: only the deviation bound).
    """
    path = np.asarray(path, float)
    keep = [0] + [k for k in range(1, len(path)) if np.max(np.abs(path[k] - path[k - 1])) >= 1e-12]
    path = path[keep]
    m = len(path)
    if m == 1:
        return Trajectory.hold(joint_names, path[0], dt), BlendStats(0, 0, 0, 0.0)
    vmax, amax, jmax = (np.asarray(x, float) for x in (max_velocity, max_acceleration, max_jerk))
    d = np.diff(path, axis=0)
    lengths = np.linalg.norm(d, axis=1)
    e = d / lengths[:, None]
    limits = [_axis_limits(ek, vmax, amax, jmax) for ek in e]
    v_full = np.array([lim[0] for lim in limits])  # full speed along each segment [rad/s]
    level = [0] * m
    stop = len(SPEED_LEVELS) - 1
    otg1 = ruckig.Ruckig(1)
    checked: dict[tuple[int, int], tuple[bool, float]] = {}  # blend checks by (corner, level)
    while True:
        corners = [None] + [_corner(path, i, SPEED_LEVELS[level[i]], e, v_full, lengths, amax, jmax, 1.0) for i in range(1, m - 1)] + [None]
        pieces: list = []
        bad: set[int] = set()
        devs = [0.0]
        for k in range(m - 1):  # straight piece on segment k, then the blend at corner k + 1
            a, b = corners[k], corners[k + 1]
            start = path[k] + (a.r_out if a else 0.0) * e[k]
            end = path[k + 1] - (b.r_in if b else 0.0) * e[k]
            straight = _Straight(otg1, start, end, a.speed * v_full[k] if a else 0.0, b.speed * v_full[k] if b else 0.0, limits[k])
            if not straight.ok or straight.overshoot:  # cannot brake or speed up in time: slow its corners
                bad.update(i for i in (k, k + 1) if corners[i] is not None)
                if not straight.ok:
                    break
            pieces.append(straight)
            if b is None:
                continue
            i = k + 1
            blend = _Blend(end, b.speed * v_full[k] * e[k], b.speed * v_full[i] * e[i], b.tau)
            if (i, level[i]) not in checked:
                P = _samples(blend, dt)
                dev = float(np.max(np.minimum(_distance_to_segment(P, path[k], path[i]), _distance_to_segment(P, path[i], path[i + 1]))))
                checked[(i, level[i])] = (dev <= max_deviation_rad and (is_valid is None or _states_free(P, is_valid, resolution_rad)), dev)
            ok, dev = checked[(i, level[i])]
            devs.append(dev)
            if not ok:
                bad.add(i)
            pieces.append(blend)
        if not bad:
            break
        changed = False
        for i in sorted(bad):
            if level[i] < stop:
                level[i] += 1
                changed = True
        if not changed:
            raise PlannersError("Ruckig could not time a rest-to-rest piece of the path")
    trajectory = _assemble(pieces, joint_names, path[-1], dt)
    interior = range(1, m - 1)
    return trajectory, BlendStats(
        m - 2, sum(1 for i in interior if corners[i] is None), sum(1 for i in interior if level[i] > 0), max(devs)
    )


def _assemble(pieces, joint_names, end: np.ndarray, dt: float) -> Trajectory:
    pieces = [p for p in pieces if p.duration > 0]
    starts = np.concatenate([[0.0], np.cumsum([p.duration for p in pieces])])
    T = float(starts[-1])
    times = np.arange(int(np.floor(T / dt + 1e-9)) + 1) * dt
    if T - times[-1] > 1e-9:
        times = np.append(times, T)
    n = len(end)
    P, V, A = np.empty((len(times), n)), np.empty((len(times), n)), np.empty((len(times), n))
    k = 0
    for i, t in enumerate(times):
        while k < len(pieces) - 1 and t > starts[k + 1]:
            k += 1
        if pieces:
            P[i], V[i], A[i] = pieces[k].at_time(min(t - starts[k], pieces[k].duration))
        else:
            P[i], V[i], A[i] = end, 0.0, 0.0
    P[-1], V[-1], A[-1] = end, 0.0, 0.0  # exactly at the path's end, at rest
    return Trajectory(tuple(joint_names), times, P, V, A, dt)
