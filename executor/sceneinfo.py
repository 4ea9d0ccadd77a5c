"""The plain scene facts the task language's checks need (dsl never sees robots/)."""

from __future__ import annotations

from dsl.lower import SceneInfo
from robots.scene import Scene
from robots.spec import RobotSpec


def scene_info(scene: Scene, spec: RobotSpec) -> SceneInfo:
    supports = {}
    for s in scene.supports:
        x, y, _ = s.pose.position
        supports[s.name] = (x, y, s.top_z())
    on = {}
    for name, obj in scene.objects.items():
        x, y, z = obj.pose.position
        # where supports overlap (the side tables meet the main table's corners) the
        # object belongs to the support whose centre is nearest
        under = [s for s in scene.supports if abs(s.top_z() - z) <= 0.002 and s.contains_xy(x, y)]
        if under:
            on[name] = min(under, key=lambda s: (s.pose.position[0] - x) ** 2 + (s.pose.position[1] - y) ** 2).name
    return SceneInfo(
        objects={n: o.pose.position for n, o in scene.objects.items()},
        supports=supports,
        object_support=on,
        slots={n: s.pose.position for n, s in scene.slots.items()},
        configurations=tuple(spec.configurations),
        default_start=scene.start,
        object_types={n: o.type.name for n, o in scene.objects.items()},
        object_hands={n: o.type.hands for n, o in scene.objects.items()},
    )
