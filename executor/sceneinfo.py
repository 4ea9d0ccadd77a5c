"""The plain scene facts the task language's checks need (dsl never sees robots/)."""

from __future__ import annotations

from dsl.lower import SceneInfo
from robots.scene import Scene
from robots.spec import RobotSpec
from robots.world import WorldState


def scene_info(scene: Scene, spec: RobotSpec, world: WorldState | None = None) -> SceneInfo:
    """The scene's facts; ``world``: where its objects stand now (a served robot's), held ones on no support."""
    poses = {n: o.pose for n, o in scene.objects.items()} if world is None else dict(world.objects)
    held = {a.object for a in world.attachments.values()} if world is not None else set()
    supports = {}
    for s in scene.supports:
        x, y, _ = s.pose.position
        supports[s.name] = (x, y, s.top_z())
    on = {}
    for name in scene.objects:
        if name in held:
            continue
        x, y, z = poses[name].position
        # where supports overlap (the side tables meet the main table's corners) the
        # object belongs to the support whose centre is nearest
        under = [s for s in scene.supports if abs(s.top_z() - z) <= 0.002 and s.contains_xy(x, y)]
        if under:
            on[name] = min(under, key=lambda s: (s.pose.position[0] - x) ** 2 + (s.pose.position[1] - y) ** 2).name
    return SceneInfo(
        objects={n: poses[n].position for n in scene.objects},
        supports=supports,
        object_support=on,
        slots={n: s.pose.position for n, s in scene.slots.items()},
        configurations=tuple(spec.configurations),
        default_start=scene.start,
        object_types={n: o.type.name for n, o in scene.objects.items()},
        object_hands={n: o.type.hands for n, o in scene.objects.items()},
    )
