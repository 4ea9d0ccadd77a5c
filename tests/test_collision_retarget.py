"""A checker pointed at world after world (``retarget``) answers as a fresh one built there.

Validation builds one collision model per setting and moves it from world to world
(object poses, what each hand holds, allowed contacts); any pair it got wrong would be
a collision validation misses or invents. Random worlds of two scenes, random
configurations near the scene's start (a mix of free and colliding ones).
"""

from __future__ import annotations

import numpy as np
import pytest

from robots.collision import BACKENDS, CollisionChecker
from robots.world import Attachment, Pose

SETTINGS = [
    dict(wall=False, moving=None),
    dict(wall=False, moving=["left_arm", "right_arm"]),
    dict(wall=True, moving=["left_arm", "right_arm"]),
    dict(wall=False, moving=["right_arm"]),
    dict(wall=True, moving=["left_arm"]),
]


def _random_world(scene, rng):
    state = scene.initial_state({})
    names = list(scene.objects)
    held = rng.choice(names, size=2, replace=False)
    for side, name in zip(("left", "right"), held, strict=True):
        if rng.random() < 0.6:  # this hand holds an object, a few cm below its TCP
            state.attachments[side] = Attachment(
                str(name), side, Pose.from_xyz_yaw(0.0, 0.0, float(rng.uniform(0.02, 0.08)), float(rng.uniform(-3, 3)))
            )
    if rng.random() < 0.2:  # both hands on one object (a hand-over's transfer, a two-handed carry)
        state.attachments["right"] = Attachment(str(held[0]), "right", Pose.from_xyz_yaw(0.0, 0.05, 0.05, 1.0))
        state.attachments["left"] = Attachment(str(held[0]), "left", Pose.from_xyz_yaw(0.0, -0.05, 0.05, -1.0))
    for name in names:
        if rng.random() < 0.3:  # moved somewhere on or above the table
            x, y, z = rng.uniform(0.4, 0.9), rng.uniform(-0.6, 0.6), rng.uniform(0.70, 1.0)
            state.objects[name] = Pose.from_xyz_yaw(x, y, z, rng.uniform(-3, 3))
    allowed = [(str(n), str(rng.choice(["left", "right"]))) for n in rng.choice(names, size=int(rng.integers(0, 3)), replace=False)]
    return state, allowed


def _below(model, joint, joints):
    while joint > 0:
        if joint in joints:
            return True
        joint = model.parents[joint]
    return False


def _pairs_by_the_rules(spec, chk, state, allowed, moving):
    """The pairs robots/collision.py's docstring says are checked, decided pair by pair."""
    model, gm = spec.model, chk.geometry_model
    holders: dict[str, set[str]] = {}
    for side, a in sorted(state.attachments.items()):
        holders.setdefault(a.object, set()).add(side)
    holder = {o: min(sides) for o, sides in holders.items()}  # an object both hold moves with the first
    arm_joints = {model.getJointId(j) for a in spec.arms.values() for j in spec.group(a.group)}
    moving_joints = None if moving is None else {model.getJointId(j) for g in moving for j in spec.group(g)}
    hands = {side: set(a.hand_links) for side, a in spec.arms.items()}
    info = []
    for i, b in enumerate(chk.bodies):
        name = b.name.split(":", 1)[1] if ":" in b.name else b.name
        side = holder.get(name) if b.kind == "object" else None
        joint = model.frames[model.getFrameId(spec.arm(side).tcp)].parentJoint if side else gm.geometryObjects[i].parentJoint
        moves = moving_joints is None or _below(model, joint, moving_joints)
        info.append((b.kind, name, side, joint, moves, _below(model, joint, arm_joints)))
    out = set()
    for i, (ki, ni, si, ji, mi, ai) in enumerate(info):
        for j in range(i + 1, len(info)):
            kj, nj, sj, jj, mj, aj = info[j]
            if not (mi or mj):
                continue  # nothing of the pair moves
            if ki == kj == "robot":
                if ji == jj or model.parents[ji] == jj or model.parents[jj] == ji:
                    continue
                if frozenset((ni, nj)) in spec.disabled_pairs or any(ni in h and nj in h for h in hands.values()):
                    continue
            elif ki == "robot":
                if kj == "wall" and not ai:
                    continue
                if kj == "object" and any(ni in hands[s] for s in holders.get(nj, set()) | {s for o, s in allowed if o == nj}):
                    continue
            else:
                if not (si or sj):
                    continue  # the static world among itself
                if "wall" in (ki, kj) and not (aj if ki == "wall" else ai):
                    continue
            out.add((i, j))
    return out


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("scene_name", ["cubes_22", "crossing"])
def test_retargeted_checker_agrees_with_a_fresh_one(spec, scenes, scene_name, backend):
    scene = scenes[scene_name]
    rng = np.random.default_rng(7)
    q0 = spec.configuration(scene.start)
    lo, hi = spec.lower, spec.upper
    compared = colliding = 0
    for setting in SETTINGS:
        moved = CollisionChecker(spec, scene, scene.initial_state({}), backend=backend, **setting)
        for _ in range(6):
            state, allowed = _random_world(scene, rng)
            moved.retarget(state, allowed)
            fresh = CollisionChecker(spec, scene, state, allowed=allowed, backend=backend, **setting)
            assert moved.n_pairs == fresh.n_pairs
            assert sorted(map(tuple, moved.pairs)) == sorted(map(tuple, fresh.pairs))
            assert {(int(i), int(j)) for i, j in moved.pairs} == _pairs_by_the_rules(spec, moved, state, allowed, setting["moving"])
            for _ in range(25):
                q = np.clip(q0 + rng.normal(0.0, 0.6, q0.shape), lo, hi)
                free = fresh.is_free(q)
                assert moved.is_free(q) == free
                assert sorted(map(str, moved.contacts(q))) == sorted(map(str, fresh.contacts(q)))
                compared += 1
                colliding += not free
            # the same world with other allowed contacts: only the pairs change (a fast path)
            other = [(str(n), side) for n in list(scene.objects)[:2] for side in ("left", "right")]
            moved.retarget(state, other)
            fresh = CollisionChecker(spec, scene, state, allowed=other, backend=backend, **setting)
            assert sorted(map(tuple, moved.pairs)) == sorted(map(tuple, fresh.pairs))
            assert {(int(i), int(j)) for i, j in moved.pairs} == _pairs_by_the_rules(spec, moved, state, other, setting["moving"])
            for _ in range(10):
                q = np.clip(q0 + rng.normal(0.0, 0.6, q0.shape), lo, hi)
                assert moved.is_free(q) == fresh.is_free(q)
            # and with objects left out (``ignore``): they are in no pair, the rest as before
            left_out = [str(n) for n in rng.choice(list(scene.objects), size=min(3, len(scene.objects) - 1), replace=False)]
            moved.retarget(state, allowed, left_out)
            fresh = CollisionChecker(spec, scene, state, allowed=allowed, ignore=left_out, backend=backend, **setting)
            gone = {i for i, b in enumerate(moved.bodies) if b.name.removeprefix("object:") in left_out}
            expect = {p for p in _pairs_by_the_rules(spec, moved, state, allowed, setting["moving"]) if not gone & set(p)}
            assert {(int(i), int(j)) for i, j in moved.pairs} == expect == {(int(i), int(j)) for i, j in fresh.pairs}
            for _ in range(10):
                q = np.clip(q0 + rng.normal(0.0, 0.6, q0.shape), lo, hi)
                assert moved.is_free(q) == fresh.is_free(q)
    assert 0.1 * compared < colliding < 0.9 * compared  # both kinds of answer were compared


def test_retarget_back_to_the_first_world(spec, scenes):
    """Pointing a checker away and back restores its answers exactly."""
    scene = scenes["cubes_22"]
    rng = np.random.default_rng(3)
    start = scene.initial_state({})
    chk = CollisionChecker(spec, scene, start, wall=False)
    q0 = spec.configuration(scene.start)
    qs = [np.clip(q0 + rng.normal(0.0, 0.5, q0.shape), spec.lower, spec.upper) for _ in range(40)]
    before = [chk.is_free(q) for q in qs]
    for _ in range(5):
        chk.retarget(*_random_world(scene, rng))
    chk.retarget(start)
    assert [chk.is_free(q) for q in qs] == before
