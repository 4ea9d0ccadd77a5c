"""The strategy table of fig. 5.9, and the computed thresholds."""

from __future__ import annotations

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
