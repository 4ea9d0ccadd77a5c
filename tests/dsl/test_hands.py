"""The rules of holding (dsl/hands.py), each refusal in full: message, hint, the other objects
it involves, whether it may be a note of an earlier error. Lowering reports exactly these
(tests/dsl/test_invalid.py checks them in scripts)."""

from __future__ import annotations

from dsl import hands
from dsl.hands import Refusal


def held(left=None, right=None):
    return {"left": left, "right": right}


def test_grab_needs_an_empty_hand_and_an_object_the_other_does_not_hold():
    assert hands.grab(held(), "left", "cube", 1, "cube") is None
    assert hands.grab(held(right=("other", 2)), "left", "cube", 1, "cube") is None
    assert hands.grab(held(), "left", "tray", 2, "tray") == Refusal("tray (a tray) is carried with both hands", "grab_both tray")
    assert hands.grab(held(), "right", "box", 2, "open box") == Refusal("box (an open box) is carried with both hands", "grab_both box")
    assert hands.grab(held(left=("c1", 4)), "left", "c2", 1, "cube") == Refusal(
        "the left hand already holds c1 (grabbed on line 4)", "place c1 first", ("c1",)
    )
    assert hands.grab(held(right=("c1", 0)), "right", "c2", 1, "cube") == Refusal(
        "the right hand already holds c1 (held before this script)", "place c1 first", ("c1",)
    )
    assert hands.grab(held(right=("c1", 7)), "left", "c1", 1, "cube") == Refusal(
        "c1 is held by the right hand (grabbed on line 7)", "a hand-over needs the other hand to place it first"
    )
    assert hands.grab(held(left=("c1", 3)), "right", "c1", 1, "cube").message == "c1 is held by the left hand (grabbed on line 3)"


def test_place_needs_the_object_in_that_hand_alone():
    assert hands.place(held(left=("c1", 3)), "left", "c1") is None
    assert hands.place(held(), "left", "c1") == Refusal("the left hand does not hold c1 (it is empty)", "grab left c1 first", follows=True)
    assert hands.place(held(left=("c2", 3), right=("c1", 4)), "left", "c1") == Refusal(
        "the left hand does not hold c1 (it holds c2)", "grab left c1 first", follows=True
    )
    assert hands.place(held(right=("c1", 3)), "right", "c1") is None
    assert hands.place(held(("t", 3), ("t", 3)), "right", "t") == Refusal(
        "t is held by both hands: one hand cannot put it down", "place_both t at SLOT"
    )


def test_a_hand_lets_go_unless_both_hold_the_object():
    assert hands.let_go(held(), "left") is None
    assert hands.let_go(held(left=("c1", 3)), "left") is None
    assert hands.let_go(held(left=("c1", 3), right=("c2", 4)), "left") is None
    assert hands.let_go(held(right=("c1", 3)), "left") is None
    assert hands.let_go(held(("t", 3), ("t", 3)), "left") == Refusal(
        "t is held by both hands: one hand cannot let go of it", "place_both t at SLOT"
    )
    assert hands.let_go(held(("t", 3), ("t", 3)), "right") is not None


def test_a_handover_needs_the_giver_holding_a_one_handed_object_and_the_receiver_empty():
    assert hands.handover(held(left=("c1", 3)), "left", "right", "c1", 1, "cube") is None
    assert hands.handover(held(right=("c1", 3)), "right", "left", "c1", 1, "cube") is None
    assert hands.handover(held(("t", 3), ("t", 3)), "left", "right", "t", 2, "open box") == Refusal(
        "t (an open box) is carried with both hands: it is not handed over", "place_both t at SLOT"
    )
    assert hands.handover(held(right=("c1", 3)), "left", "right", "c1", 1, "cube") == Refusal(
        "the left hand does not hold c1 (it is empty): it has nothing to hand over", "grab left c1 first", follows=True
    )
    assert hands.handover(held(("c1", 3), ("c2", 5)), "left", "right", "c1", 1, "cube") == Refusal(
        "the right hand cannot take c1: it holds c2 (grabbed on line 5)", "place right c2 first", ("c2",)
    )


def test_grab_both_needs_a_two_handed_object_and_both_hands_free():
    assert hands.grab_both(held(), "t", 2, "tray") is None
    assert hands.grab_both(held(), "c", 1, "cube") == Refusal(
        "c (a cube) is held with one hand: grab_both takes a two-handed object", "grab left c (or right)"
    )
    assert hands.grab_both(held(left=("c", 4)), "t", 2, "tray") == Refusal(
        "grab_both needs both hands free: the left hand already holds c (grabbed on line 4)", "place left c first", ("c",)
    )
    assert hands.grab_both(held(right=("d", 0)), "t", 2, "tray") == Refusal(
        "grab_both needs both hands free: the right hand already holds d (held before this script)", "place right d first", ("d",)
    )


def test_place_both_needs_both_hands_on_the_object():
    assert hands.place_both(held(("t", 3), ("t", 3)), "t", 2, "tray") is None
    assert hands.place_both(held(right=("t", 3)), "t", 2, "tray") == Refusal(
        "place_both t: the left hand does not hold it (it is empty)", "grab_both t first", follows=True
    )
    assert hands.place_both(held(left=("t", 3)), "t", 2, "tray") == Refusal(
        "place_both t: the right hand does not hold it (it is empty)", "grab_both t first", follows=True
    )
    # a one-handed object: the hint names the hand that holds it
    assert hands.place_both(held(right=("c", 3)), "c", 1, "cube") == Refusal(
        "place_both c: the left hand does not hold it (it is empty)", "c is a cube, held with one hand: place right c at SLOT", follows=True
    )
    assert hands.place_both(held(left=("c", 3), right=("d", 4)), "c", 1, "egg") == Refusal(
        "place_both c: the right hand does not hold it (it holds d)", "c is an egg, held with one hand: place left c at SLOT", follows=True
    )
    assert hands.place_both(held(), "c", 1, "cube").hint == "c is a cube, held with one hand: place left c at SLOT"


def test_the_words_of_the_rules():
    assert [hands.other("left"), hands.other("right")] == ["right", "left"]
    assert hands.holds(held(left=("c", 1)), "left") == "it holds c" and hands.holds(held(), "right") == "it is empty"
    assert hands.grabbed(12) == "grabbed on line 12" and hands.grabbed(0) == "held before this script"
    assert [hands._a(w) for w in ("apple", "egg", "ice", "open box", "urn", "cube", "tray", "Apple")] == [
        "an apple", "an egg", "an ice", "an open box", "an urn", "a cube", "a tray", "a Apple"
    ]  # fmt: skip
