"""The rules of holding, checked while a script is lowered (which hand holds what).

``held`` maps each hand to (object, the line that grabbed it; 0: held before the script) or
None. A hand grabs only when it is empty and only what the other hand does not hold; it
places, opens and hands over only what it holds; an object that takes both hands (a tray)
is grabbed, carried and placed with both and never handed over; one held by both is put
down with both. Each rule returns the refusal -- message, hint, the other objects the error
involves -- or None; lowering reports it and goes on as the module docstring of
``dsl/lower.py`` says. These are the checks that keep a script from moving what no hand
holds (issue 20.19 measures the tests against them by mutation).
"""

from __future__ import annotations

from dataclasses import dataclass

ARMS = ("left", "right")
Held = dict[str, "tuple[str, int] | None"]


@dataclass(frozen=True)
class Refusal:
    message: str
    hint: str
    also: tuple[str, ...] = ()  # other objects the error is about (a later error about them is its note)
    #: "the hand does not hold it": a note of an earlier error about the object where there was one
    follows: bool = False


def other(arm: str) -> str:
    return "right" if arm == "left" else "left"


def holds(held: Held, arm: str) -> str:
    h = held[arm]
    return f"it holds {h[0]}" if h else "it is empty"


def grabbed(line: int) -> str:
    return f"grabbed on line {line}" if line else "held before this script"


def _a(word: str) -> str:
    return f"an {word}" if word[:1] in "aeiou" else f"a {word}"


def _holds_it(held: Held, arm: str, obj: str) -> bool:
    h = held[arm]
    return h is not None and h[0] == obj


def grab(held: Held, arm: str, obj: str, hands: int, kind: str) -> Refusal | None:
    """``grab ARM obj``: a one-handed object, an empty hand, not in the other hand."""
    if hands == 2:
        return Refusal(f"{obj} ({_a(kind)}) is carried with both hands", f"grab_both {obj}")
    h = held[arm]
    if h is not None:
        return Refusal(f"the {arm} hand already holds {h[0]} ({grabbed(h[1])})", f"place {h[0]} first", (h[0],))
    if _holds_it(held, other(arm), obj):
        return Refusal(
            f"{obj} is held by the {other(arm)} hand ({grabbed(held[other(arm)][1])})",  # type: ignore[index]
            "a hand-over needs the other hand to place it first",
        )
    return None


def place(held: Held, arm: str, obj: str) -> Refusal | None:
    """``place ARM obj ...``: the hand holds obj, and alone."""
    if not _holds_it(held, arm, obj):
        return Refusal(f"the {arm} hand does not hold {obj} ({holds(held, arm)})", f"grab {arm} {obj} first", follows=True)
    if _holds_it(held, other(arm), obj):
        return Refusal(f"{obj} is held by both hands: one hand cannot put it down", f"place_both {obj} at SLOT")
    return None


def let_go(held: Held, arm: str) -> Refusal | None:
    """``open ARM`` while the hand holds something: it lets go there, unless both hands hold it."""
    h = held[arm]
    if h is not None and _holds_it(held, other(arm), h[0]):
        return Refusal(f"{h[0]} is held by both hands: one hand cannot let go of it", f"place_both {h[0]} at SLOT")
    return None


def handover(held: Held, giver: str, receiver: str, obj: str, hands: int, kind: str) -> Refusal | None:
    """``handover obj from A to B`` (A and B the two hands): a one-handed object A holds, B empty."""
    if hands == 2:
        return Refusal(f"{obj} ({_a(kind)}) is carried with both hands: it is not handed over", f"place_both {obj} at SLOT")
    if not _holds_it(held, giver, obj):
        return Refusal(
            f"the {giver} hand does not hold {obj} ({holds(held, giver)}): it has nothing to hand over",
            f"grab {giver} {obj} first",
            follows=True,
        )
    full = held[receiver]
    if full is not None:
        return Refusal(
            f"the {receiver} hand cannot take {obj}: it holds {full[0]} ({grabbed(full[1])})",
            f"place {receiver} {full[0]} first",
            (full[0],),
        )
    return None


def grab_both(held: Held, obj: str, hands: int, kind: str) -> Refusal | None:
    """``grab_both obj``: a two-handed object, both hands empty."""
    if hands != 2:
        return Refusal(f"{obj} ({_a(kind)}) is held with one hand: grab_both takes a two-handed object", f"grab left {obj} (or right)")
    for arm in ARMS:
        full = held[arm]
        if full is not None:
            what = f"the {arm} hand already holds {full[0]} ({grabbed(full[1])})"
            return Refusal(f"grab_both needs both hands free: {what}", f"place {arm} {full[0]} first", (full[0],))
    return None


def place_both(held: Held, obj: str, hands: int, kind: str) -> Refusal | None:
    """``place_both obj ...``: both hands hold obj."""
    for arm in ARMS:
        if not _holds_it(held, arm, obj):
            holder = next((x for x in ARMS if _holds_it(held, x, obj)), arm)
            hint = f"grab_both {obj} first" if hands == 2 else f"{obj} is {_a(kind)}, held with one hand: place {holder} {obj} at SLOT"
            return Refusal(f"place_both {obj}: the {arm} hand does not hold it ({holds(held, arm)})", hint, follows=True)
    return None
