"""Workspace regions (thesis 5.1.1-5.1.2): the virtual wall and the thresholds Th_l, Th_r.

A left target with y >= Th_l lies in A1, a right target with y <= Th_r in B1: there
the arms cannot meet, and each may be planned alone behind the wall. Between the
thresholds lies the shared band (A2, B2). The thesis set the thresholds by hand per
scenario and asked for adaptive ones (5.1.2, 7.2); ours are computed: the hand's
lateral reach around its TCP (its padded bodies, fingers open) plus a margin, plus
the footprint radius of what the hand carries.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from robots.kinematics import Kinematics
from robots.scene import Scene
from robots.spec import HAND_OPEN, RobotSpec

MARGIN_M = 0.02  # beyond the hand's padded extent [m]


@dataclass(frozen=True)
class Regions:
    wall_y: float  # the wall's mid-plane [m]
    hand_extent_m: float  # the hand's reach around its TCP, padding included
    margin_m: float

    def threshold(self, side: str, carried_radius: float = 0.0) -> float:
        """Th_l (> 0) or Th_r (< 0) [m] for a hand carrying an object of that footprint radius."""
        d = self.hand_extent_m + self.margin_m + carried_radius
        if side not in ("left", "right"):
            raise ValueError(f"no side {side!r}: left or right")
        return self.wall_y + d if side == "left" else self.wall_y - d

    def disjoint(self, side: str, y: float, carried_radius: float = 0.0) -> bool:
        th = self.threshold(side, carried_radius)
        return y >= th if side == "left" else y <= th

    def describe(self) -> str:
        return (
            f"virtual wall at y = {self.wall_y:+.3f} m; hand extent {self.hand_extent_m:.3f} m + margin {self.margin_m:.3f} m "
            f"-> Th_l = {self.threshold('left'):+.3f} m, Th_r = {self.threshold('right'):+.3f} m (empty hands; + the carried object's radius)"
        )


def hand_extent(spec: RobotSpec, side: str) -> float:
    """Largest distance of the hand's padded bodies from the TCP's approach axis [m]."""
    kin = Kinematics.shared(spec)
    q = spec.neutral()
    arm = spec.arm(side)
    open_hand = arm.hand_shape(HAND_OPEN)
    if open_hand in spec.hand_configurations.get(arm.hand, {}):
        q[spec.indices(arm.hand)] = spec.hand_configuration(arm.hand, open_hand)
    tcp = kin.tcp_pose(q, side)
    best = 0.0
    links = set(arm.hand_links)
    for go in spec.geometry.geometryObjects:
        link = spec.model.frames[go.parentFrame].name
        if link not in links:
            continue
        frame = kin.frame_pose(q, link) * go.placement
        g = go.geometry
        if hasattr(g, "halfSide"):
            corners = [np.array(c) * g.halfSide for c in itertools.product((-1, 1), repeat=3)]
            pts = [frame.act(c) for c in corners]
            extra = 0.0
        else:
            r = float(getattr(g, "radius", 0.0))
            h = float(getattr(g, "halfLength", 0.0))
            pts = [frame.act(np.array([0, 0, z])) for z in (-h, h)]
            extra = r
        for p in pts:
            local = tcp.actInv(p)
            best = max(best, float(np.hypot(local[0], local[1])) + extra)
    return best + spec.padding_m


def regions_for(spec: RobotSpec, scene: Scene) -> Regions:
    extent = max(hand_extent(spec, s) for s in spec.arms)
    return Regions(wall_y=float(scene.wall.center[1]), hand_extent_m=extent, margin_m=MARGIN_M)
