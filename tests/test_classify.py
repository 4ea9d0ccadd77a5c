"""The strategy table of fig. 5.9, and the computed thresholds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from executor.classify import ArmSituation, Strategy, classify
from executor.regions import Regions, hand_extent, regions_for

R = Regions(wall_y=0.0, hand_extent_m=0.10, margin_m=0.02)  # Th = +-0.12 m empty-handed


@pytest.mark.parametrize(
    ("ly", "ry", "lr", "rr", "combined", "expected", "words"),
    [
        (0.40, -0.40, 0.0, 0.0, True, Strategy.PARALLEL, "cannot meet"),  # disjoint
        (0.40, -0.40, 0.0, 0.0, False, Strategy.PARALLEL, "cannot meet"),  # disjoint: goals never both checked
        (0.05, -0.40, 0.0, 0.0, True, Strategy.JOINT, "combined goal configuration is collision-free"),  # shared band
        (-0.10, 0.10, 0.0, 0.0, True, Strategy.JOINT, "crossed over"),  # crossed, goals free
        (-0.10, 0.10, 0.0, 0.0, False, Strategy.SEQUENTIAL, "collide"),  # crossed, goals collide
        (0.14, -0.40, 0.0, 0.0, True, Strategy.PARALLEL, "cannot meet"),  # empty hand at 0.14 m: outside
        (0.14, -0.40, 0.042, 0.0, True, Strategy.JOINT, "inside"),  # carrying a cube: the band grows
        (0.05, -0.05, 0.0, 0.0, None, Strategy.SEQUENTIAL, "no combined goal"),  # an arm has no goal
    ],
)
def test_table(ly, ry, lr, rr, combined, expected, words):
    d = classify(ArmSituation("left", 0.5, ly, lr), ArmSituation("right", -0.5, ry, rr), R, combined)
    assert d.strategy is expected
    assert words in d.reason


def test_start_inside_the_band_is_not_disjoint():
    d = classify(ArmSituation("left", 0.02, 0.40), ArmSituation("right", -0.5, -0.40), R, True)
    assert d.strategy is Strategy.JOINT and "left start y = +0.02 m is inside it" in d.reason


def test_wall_contact_rules_out_parallel():
    d = classify(ArmSituation("left", 0.5, 0.40), ArmSituation("right", -0.5, -0.40), R, False, wall_clear=False)
    assert d.strategy is Strategy.SEQUENTIAL and "virtual wall" in d.reason


def test_forced():
    d = classify(ArmSituation("left", 0.5, 0.40), ArmSituation("right", -0.5, -0.40), R, True, Strategy.JOINT, "forced by --strategy joint")
    assert d.strategy is Strategy.JOINT and d.reason.startswith("forced by --strategy joint")


def test_thresholds_are_computed_from_the_hand(spec, scenes):
    regions = regions_for(spec, scenes["dlr_logo"])
    extent = hand_extent(spec, "left")
    assert extent == pytest.approx(hand_extent(spec, "right"))
    assert 0.05 < extent < 0.2  # fingers 0.065 m off the axis, plus widths and padding
    assert regions.threshold("left") == pytest.approx(extent + regions.margin_m)
    assert regions.threshold("right", 0.042) == pytest.approx(-(extent + regions.margin_m + 0.042))
    assert "Th_l" in regions.describe()


def test_hand_extents_are_the_padded_reach_around_the_tcp(spec):
    """Issue 20.19 (mutation testing): the figures the README states, for both robots -- the
    open hand's padded reach around its TCP (Justin 0.097 m; the Panda's open gripper 0.114 m)."""
    from robots.spec import load_robot

    panda = load_robot("panda_dual")
    for robot, value in ((spec, 0.09732), (panda, 0.11440)):
        for side in ("left", "right"):
            assert hand_extent(robot, side) == pytest.approx(value, abs=1e-5), (robot.name, side)


def test_the_regions_describe_themselves(spec, scenes):
    assert regions_for(spec, scenes["dlr_logo"]).describe() == (
        "virtual wall at y = +0.000 m; hand extent 0.097 m + margin 0.020 m -> Th_l = +0.117 m, Th_r = -0.117 m "
        "(empty hands; + the carried object's radius)"
    )


def test_a_target_on_the_threshold_is_outside_the_band():
    for side, sign in (("left", 1.0), ("right", -1.0)):
        th = R.threshold(side)
        assert th == pytest.approx(sign * 0.12)
        assert R.disjoint(side, th) and not R.disjoint(side, th - sign * 1e-9)
        assert R.threshold(side, carried_radius=0.05) == pytest.approx(sign * 0.17)


def test_a_hand_of_capsules_reaches_as_far_as_its_farthest_capsule_end(spec):
    """hand_extent for capsules and cylinders (neither robot's hand has one today): the farthest
    end of the axis from the TCP's approach axis, plus the radius, plus the padding."""
    import coal
    import pinocchio as pin

    from robots.kinematics import Kinematics

    kin = Kinematics.shared(spec)
    arm = spec.arm("left")
    q = spec.neutral()
    tcp = kin.tcp_pose(q, "left")
    go = next(g for g in spec.geometry.geometryObjects if spec.model.frames[g.parentFrame].name in arm.hand_links)
    link = spec.model.frames[go.parentFrame].name
    saved_geometry, saved_placement = go.geometry, pin.SE3(go.placement)  # a copy: go.placement is a view
    try:
        for make in (lambda: coal.Capsule(0.012, 0.1), lambda: coal.Cylinder(0.012, 0.1)):  # radius, length: half 0.05
            for flip in (False, True):
                # the axis along the TCP's x, 0.25 m out along it, so that this body is the farthest
                R = tcp.rotation @ (pin.utils.rotate("y", math.pi / 2) if not flip else pin.utils.rotate("y", -math.pi / 2))
                world = pin.SE3(R, tcp.translation + tcp.rotation @ np.array([0.25, 0.0, 0.0]))
                go.geometry, go.placement = make(), kin.frame_pose(q, link).actInv(world)
                h = go.geometry.halfLength
                assert h == pytest.approx(0.05)
                ends = [tcp.actInv(world.act(np.array([0.0, 0.0, z]))) for z in (-h, h)]
                far = [float(np.hypot(e[0], e[1])) for e in ends]
                assert abs(far[0] - far[1]) > 0.09  # one end out at 0.30 m, the other in at 0.20 m
                assert hand_extent(spec, "left") == pytest.approx(max(far) + 0.012 + spec.padding_m, abs=1e-9)
    finally:
        go.geometry, go.placement = saved_geometry, saved_placement
    assert hand_extent(spec, "left") == pytest.approx(0.09732, abs=1e-5)


def test_a_threshold_is_for_the_left_or_the_right_hand():
    with pytest.raises(ValueError, match="no side 'both'"):
        R.threshold("both")


def _extent_by_corners(spec, side, q):
    """The hand's padded reach around the TCP axis from pinocchio's own geometry placements:
    every corner of every box of the hand (the check of hand_extent's arithmetic)."""
    import itertools

    import pinocchio as pin

    from robots.kinematics import Kinematics

    kin = Kinematics.shared(spec)
    model, data = spec.model, spec.model.createData()
    gdata = pin.GeometryData(spec.geometry)
    pin.forwardKinematics(model, data, kin.pin_q(q))
    pin.updateGeometryPlacements(model, data, spec.geometry, gdata)
    tcp = kin.tcp_pose(q, side)
    links = set(spec.arm(side).hand_links)
    best = 0.0
    for k, go in enumerate(spec.geometry.geometryObjects):
        if model.frames[go.parentFrame].name in links and hasattr(go.geometry, "halfSide"):
            for c in itertools.product((-1, 1), repeat=3):
                p = tcp.actInv(gdata.oMg[k].act(np.array(c) * go.geometry.halfSide))
                best = max(best, float(np.hypot(p[0], p[1])))
    return best + spec.padding_m


def test_the_hand_extent_is_that_of_the_open_hand(spec):
    """With an open shape that spreads the fingers, the extent is the open hand's, to every box corner."""
    from types import MappingProxyType

    hand = spec.arm("left").hand
    shapes = spec.hand_configurations
    spread = np.full(len(spec.indices(hand)), -0.35)  # every finger joint bent back
    q = spec.neutral()
    q[spec.indices(hand)] = spread
    object.__setattr__(spec, "hand_configurations", MappingProxyType({**shapes, hand: MappingProxyType({**shapes[hand], "open": spread})}))
    try:
        opened = hand_extent(spec, "left")
        assert opened == pytest.approx(_extent_by_corners(spec, "left", q), abs=1e-9)
        assert opened > 0.09732 + 0.005  # wider than the hand as it stands open today
    finally:
        object.__setattr__(spec, "hand_configurations", shapes)
    assert hand_extent(spec, "left") == pytest.approx(_extent_by_corners(spec, "left", spec.neutral()), abs=1e-9)
