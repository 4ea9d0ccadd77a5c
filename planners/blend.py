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
  v_in along it, and join the outgoing one r_out after it, with v_out along that one. Every
  joint's velocity follows one S-curve, v(t) = v_in + (v_out - v_in) h(t / tau), whose
  derivative h' is a trapezoid (it rises over rho tau, stays, falls over rho tau):
  acceleration is zero at both ends (the blend joins the straight pieces without a jump in
  acceleration), the velocity is a convex mix of two velocities within the limits, the peak
  acceleration is |dv| / (tau (1 - rho)) and the peak jerk |dv| / (tau^2 rho (1 - rho)).
  :func:`blend_time` gives the shortest tau meeting both for every joint. h is symmetric,
  so the blend covers tau (v_in + v_out) / 2: r_in = tau |v_in| / 2, r_out = tau |v_out| / 2.

Velocity, acceleration **and jerk** limits are met by construction in both kinds of piece
(and verified from the sampled positions, planners/verify.py, before the planner returns).

A corner's speed starts at the largest whose blend fits in ``SEGMENT_SHARE`` of each
adjoining segment and ``BLEND_RADIUS_RAD`` of the corner (at most the full speed along its
segments: the fastest velocity along each that keeps every joint within its limit), then
is lowered where a straight piece could not speed up or slow down between two blends in its
length (a forward and a backward pass with the exact jerk-limited distance). Only the
blends leave the checked path, so only they are checked: their distance from the path stays
below ``max_deviation_rad`` (Euclidean, joint space; on a grid four times finer than the
samples, plus what the curve can do between two grid points) and every sample, and every
state between consecutive samples at the planning resolution, is collision-free (the
planner's checker, with its padding). A corner whose blend fails, or whose straight
neighbours still cannot reach its speed without running past their segment, is slowed
(``SPEED_LEVELS``; a slower corner has a smaller blend) down to stopping at the corner, as
``segments`` timing does. The same path, limits and checker give the same trajectory.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import ruckig

from planners.errors import PlannersError
from planners.trajectory import Trajectory, ruckig_samples, sample_times

MAX_DEVIATION_RAD = 0.15  # default bound on a blend's distance from the path [rad]
BLEND_RADIUS_RAD = 1.0  # largest distance from a corner at which its blend begins or ends [rad]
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
        top = float(limits[0]) * (1 - 1e-9)  # at the limit exactly, Ruckig may refuse the input
        inp.current_velocity, inp.target_velocity = [min(speed_a, top)], [min(speed_b, top)]
        inp.current_acceleration = inp.target_acceleration = [0.0]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = ([float(x)] for x in limits)
        self.traj = ruckig.Trajectory(1)
        try:
            self.ok = otg1.calculate(inp, self.traj) in (ruckig.Result.Working, ruckig.Result.Finished)
        except ruckig.RuckigError:  # an input it cannot time: the corners around it are slowed
            self.ok = False
        self.duration = self.traj.duration if self.ok else 0.0
        ext = self.traj.position_extrema[0]
        # a profile that cannot slow down (or speed up) in time runs past the segment's end
        self.overshoot = self.ok and not (ext.min >= -1e-9 and ext.max <= self.length + 1e-9)

    def at_time(self, t: float):
        p, v, acc = self.traj.at_time(t)
        return self.a + p[0] * self.e, v[0] * self.e, acc[0] * self.e

    def sample(self, ts: np.ndarray):
        """Positions, velocities, accelerations at the times ts: the profile's cubic pieces at all
        times at once (planners.trajectory.ruckig_samples), then one outer product."""
        pva = ruckig_samples(self.traj, np.asarray(ts, float))[:, :, 0]
        return self.a + pva[:, :1] * self.e, pva[:, 1:2] * self.e, pva[:, 2:3] * self.e


class _Blend:
    """From (start, v_in) to (start + tau (v_in + v_out) / 2, v_out): the velocity follows
    one S-curve h for every joint, v = v_in + (v_out - v_in) h(t / tau), h with a
    trapezoidal derivative (jerk ramps of ``rho`` tau at both ends)."""

    def __init__(self, start: np.ndarray, v_in: np.ndarray, v_out: np.ndarray, tau: float, rho: float) -> None:
        self.start, self.v_in, self.dv, self.duration, self.rho = start, v_in, v_out - v_in, tau, rho

    def at_time(self, t: float):
        tau = self.duration
        x = min(max(t / tau, 0.0), 1.0)
        H, h, a = _s_curve(x, self.rho)
        return self.start + tau * (self.v_in * x + self.dv * H), self.v_in + self.dv * h, self.dv * (a / tau)

    def sample(self, ts: np.ndarray):
        """``at_time`` at every time of ts at once: (positions, velocities, accelerations)."""
        tau = self.duration
        x = np.clip(np.asarray(ts, float) / tau, 0.0, 1.0)
        H, h, a = _s_curves(x, self.rho)
        return (
            self.start + tau * (np.outer(x, self.v_in) + np.outer(H, self.dv)),
            self.v_in + np.outer(h, self.dv),
            np.outer(a / tau, self.dv),
        )


def _s_curve(x: float, rho: float) -> tuple[float, float, float]:
    """Integral H, value h and slope h' of the normalised S-curve at x in [0, 1]: h' rises
    linearly over [0, rho] to 1 / (1 - rho), stays, falls over [1 - rho, 1]; h(1) = 1, H(1) = 1/2."""
    A = 1.0 / (1.0 - rho)

    def first(u):  # the jerk ramp at the start
        return A * u**3 / (6 * rho), A * u**2 / (2 * rho), A * u / rho

    if x <= rho:
        return first(x)
    H1, h1, _ = first(rho)
    if x <= 1.0 - rho:
        u = x - rho
        return H1 + h1 * u + A * u**2 / 2, h1 + A * u, A
    # the end mirrors the start: h(x) = 1 - h(1 - x)
    u = 1.0 - x
    Hu, hu, au = first(u)
    H_mid = H1 + h1 * (1 - 2 * rho) + A * (1 - 2 * rho) ** 2 / 2  # H(1 - rho)
    return H_mid + (x - 1 + rho) - (H1 - Hu), 1.0 - hu, au


def _s_curves(x: np.ndarray, rho: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``_s_curve`` at every x of an array."""
    A = 1.0 / (1.0 - rho)
    H1, h1 = A * rho**3 / (6 * rho), A * rho**2 / (2 * rho)  # as _s_curve's first(rho), to the last bit
    H_mid = H1 + h1 * (1 - 2 * rho) + A * (1 - 2 * rho) ** 2 / 2
    u = np.where(x <= rho, x, np.where(x <= 1.0 - rho, x - rho, 1.0 - x))
    ramp_H, ramp_h, ramp_a = A * u**3 / (6 * rho), A * u**2 / (2 * rho), A * u / rho
    start, end = x <= rho, x > 1.0 - rho
    H = np.where(start, ramp_H, np.where(end, H_mid + (x - 1 + rho) - (H1 - ramp_H), H1 + h1 * u + A * u**2 / 2))
    h = np.where(start, ramp_h, np.where(end, 1.0 - ramp_h, h1 + A * u))
    a = np.where(start | end, ramp_a, A)
    return H, h, a


def blend_time(dv: np.ndarray, amax: np.ndarray, jmax: np.ndarray) -> tuple[float, float]:
    """Shortest S-curve blend (tau, rho) for a velocity change dv within the joints' limits.

    Peak acceleration |dv| / (tau (1 - rho)), peak jerk |dv| / (tau^2 rho (1 - rho)): with
    D = max |dv| / a and E = max |dv| / j, tau = D + E / D (acceleration reaches its limit)
    or, when E > D^2, the triangle tau = 2 sqrt(E).
    """
    d = np.abs(dv)
    return _blend_time_of(float(np.max(d / amax)), float(np.max(d / jmax)))


def _blend_time_of(D: float, E: float) -> tuple[float, float]:
    """``blend_time`` from D = max |dv| / a and E = max |dv| / j."""
    if D <= 1e-12:
        return 1e-9, 0.5
    if E <= D * D:
        tau = D + E / D
        return tau, max((E / D) / tau, 1e-9)
    return 2.0 * math.sqrt(E), 0.5


def _speed_change_distance(u: float, w: float, acc: float, jerk: float) -> float:
    """Shortest distance over which a 1-D jerk-limited profile changes speed from u to w."""
    dv = abs(w - u)
    T = dv / acc + acc / jerk if dv >= acc * acc / jerk else 2.0 * math.sqrt(dv / jerk)
    return 0.5 * T * (u + w)


@dataclass
class _Corner:
    speed: float  # factor of the full speed along both segments
    tau: float
    rho: float
    r_in: float
    r_out: float


class _Geometry:
    """The path's segments and the blend a corner gets at a given speed."""

    def __init__(self, path, vmax, amax, jmax) -> None:
        d = np.diff(path, axis=0)
        self.path, self.amax, self.jmax = path, amax, jmax
        self.lengths = np.linalg.norm(d, axis=1)
        self.e = d / self.lengths[:, None]
        self.limits = [_axis_limits(ek, vmax, amax, jmax) for ek in self.e]  # along each segment
        self.v_full = np.array([lim[0] for lim in self.limits])  # full speed along each segment [rad/s]
        # a corner's velocity change at s x full speed is s times the one at full speed: its
        # blend's D and E (``blend_time``) are s times these, so a corner costs no array work
        D1, E1 = [0.0] * len(path), [0.0] * len(path)
        for i in range(1, len(path) - 1):
            w = np.abs(self.v_full[i] * self.e[i] - self.v_full[i - 1] * self.e[i - 1])
            D1[i], E1[i] = float(np.max(w / amax)), float(np.max(w / jmax))
        # the scalars the corner search reads thousands of times, as Python floats (the same values)
        self._D1, self._E1, self._v, self._len = D1, E1, self.v_full.tolist(), self.lengths.tolist()
        self._acc, self._jerk = [float(lim[1]) for lim in self.limits], [float(lim[2]) for lim in self.limits]

    def corner(self, i: int, s: float) -> _Corner | None:
        """Corner i passed at ``s`` x the full speed of its segments (None: a stop)."""
        if s <= 1e-6:
            return None
        tau, rho = _blend_time_of(s * self._D1[i], s * self._E1[i])
        return _Corner(s, tau, rho, 0.5 * tau * s * self._v[i - 1], 0.5 * tau * s * self._v[i])

    def fastest_fitting(self, i: int) -> float:
        """The largest speed factor whose blend fits near corner i (the blend grows with the speed)."""
        room_in = min(BLEND_RADIUS_RAD, SEGMENT_SHARE * self._len[i - 1])
        room_out = min(BLEND_RADIUS_RAD, SEGMENT_SHARE * self._len[i])
        D1, E1, v_in, v_out = self._D1[i], self._E1[i], self._v[i - 1], self._v[i]

        def fits(s):  # corner(i, s) fits, without building it
            if s <= 1e-6:
                return True
            tau = _blend_time_of(s * D1, s * E1)[0]
            return 0.5 * tau * s * v_in <= room_in and 0.5 * tau * s * v_out <= room_out

        return _largest(fits, 1.0)

    def piece_fits(self, k: int, a: _Corner | None, b: _Corner | None) -> bool:
        """Can the straight piece on segment k change speed from corner a's to corner b's in its room?"""
        room = self._len[k] - (a.r_out if a else 0.0) - (b.r_in if b else 0.0)
        u, w = (a.speed if a else 0.0) * self._v[k], (b.speed if b else 0.0) * self._v[k]
        return room >= 0 and _speed_change_distance(u, w, self._acc[k], self._jerk[k]) <= room * (1 - 1e-6)


def _largest(ok: Callable[[float], bool], hi: float) -> float:
    """The largest s in [0, hi] with ok(s), for ok true below some threshold (bisection)."""
    if ok(hi):
        return hi
    lo = 0.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def _plan_speeds(g: _Geometry, level: list[int]) -> list[_Corner | None]:
    """Corner speeds: each corner's level x its fastest fitting blend, then lowered where a
    straight piece could not speed up (forward pass) or slow down (backward pass) in time."""
    m = len(g.path)
    speed = [0.0] * m
    for i in range(1, m - 1):
        speed[i] = SPEED_LEVELS[level[i]] * g.fastest_fitting(i)
    corners: list[_Corner | None] = [None] + [g.corner(i, speed[i]) for i in range(1, m - 1)] + [None]
    for order in (range(1, m - 1), range(m - 2, 0, -1)):
        for i in order:
            if corners[i] is None:
                continue
            k, other = (i - 1, i - 1) if order.step == 1 else (i, i + 1)  # segment, its other corner

            def fits(s, i=i, k=k, other=other, forward=order.step == 1):
                c = g.corner(i, s)
                return g.piece_fits(k, corners[other], c) if forward else g.piece_fits(k, c, corners[other])

            corners[i] = g.corner(i, _largest(fits, corners[i].speed))
    return corners


def _samples(piece, dt: float) -> np.ndarray:
    return piece.sample(sample_times(piece.duration, dt))[0]


def distances_to_segment(P: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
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
    polyline_free: Callable[[np.ndarray], bool] | None = None,
) -> tuple[Trajectory, BlendStats]:
    """Time a piecewise-linear path (k x n) [rad] with blended corners.

    ``is_valid``: the planner's state check for the blends (None: only the deviation bound);
    ``polyline_free``: the same check for a blend's samples and the states between them at
    the resolution in one call (the fast core's), used instead of ``is_valid`` when given.
    """
    path, pieces, stats = _blended(
        path, max_velocity, max_acceleration, max_jerk, dt, is_valid, resolution_rad, max_deviation_rad, polyline_free
    )
    if pieces is None:
        return Trajectory.hold(joint_names, path[0], dt), stats
    return Trajectory.from_pieces(pieces, joint_names, path[-1], dt), stats


def continuous_duration(path: np.ndarray, max_velocity, max_acceleration, max_jerk, dt: float) -> float:
    """The duration ``time_continuous`` (without a state check) gives the path, without
    sampling its trajectory: to compare candidate paths by how quickly they run."""
    _, pieces, _ = _blended(path, max_velocity, max_acceleration, max_jerk, dt, None, 0.0, MAX_DEVIATION_RAD, None)
    return float(np.cumsum([p.duration for p in pieces if p.duration > 0])[-1]) if pieces else 0.0


def _blended(path, max_velocity, max_acceleration, max_jerk, dt, is_valid, resolution_rad, max_deviation_rad, polyline_free):
    """``time_continuous``'s pieces: (the path without repeated points, the pieces or None
    for a single point, the stats)."""
    path = np.asarray(path, float)
    keep = [0] + [k for k in range(1, len(path)) if np.max(np.abs(path[k] - path[k - 1])) >= 1e-12]
    path = path[keep]
    m = len(path)
    if m == 1:
        return path, None, BlendStats(0, 0, 0, 0.0)
    if polyline_free is None and is_valid is not None:
        polyline_free = lambda P: _states_free(P, is_valid, resolution_rad)  # noqa: E731
    vmax, amax, jmax = (np.asarray(x, float) for x in (max_velocity, max_acceleration, max_jerk))
    g = _Geometry(path, vmax, amax, jmax)
    e, v_full, limits = g.e, g.v_full, g.limits
    level = [0] * m
    stop = len(SPEED_LEVELS) - 1
    otg1 = ruckig.Ruckig(1)
    checked: dict[tuple, tuple[bool, float]] = {}  # blend checks by (corner, its exact speed)
    while True:
        corners = _plan_speeds(g, level)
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
            blend = _Blend(end, b.speed * v_full[k] * e[k], b.speed * v_full[i] * e[i], b.tau, b.rho)
            key = (i, b.speed)
            if key not in checked:
                # the deviation on a 4x finer grid, plus what the curve can do between two of its
                # points (half the step at the blend's top speed): a bound on the whole curve
                fine = _samples(blend, dt / 4)
                step = 0.5 * max(float(np.linalg.norm(blend.v_in)), float(np.linalg.norm(blend.v_in + blend.dv))) * dt / 4
                dist = np.minimum(distances_to_segment(fine, path[k], path[i]), distances_to_segment(fine, path[i], path[i + 1]))
                dev = float(np.max(dist)) + step
                ok = dev <= max_deviation_rad and (polyline_free is None or polyline_free(_samples(blend, dt)))
                checked[key] = (ok, dev)
            ok, dev = checked[key]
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
    interior = range(1, m - 1)
    return path, pieces, BlendStats(
        m - 2, sum(1 for i in interior if corners[i] is None), sum(1 for i in interior if level[i] > 0), max(devs)
    )
