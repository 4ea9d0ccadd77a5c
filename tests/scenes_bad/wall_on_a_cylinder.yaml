# expect: object_types.pot.wall: a wall belongs to a box, thinner than half its width and than its height
# expect: object_types.crate.wall: a wall belongs to a box, thinner than half its width and than its height
name: bad
object_types:
  pot: {cylinder: {radius: 0.05, height: 0.1}, grasps: [{kind: side, height: 0.05}], mass: 0.3, friction: 0.6, wall: 0.005}
  crate: {box: {size: [0.2, 0.2, 0.04]}, grasps: [{kind: top, height: 0.1}], mass: 0.3, friction: 0.6, wall: 0.05}
obstacles:
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
    support: true
objects:
  - {name: pot_1, type: pot, pose: {x: 0.60, y: 0.2, z: 0.766}}
  - {name: crate_1, type: crate, pose: {x: 0.60, y: -0.2, z: 0.766}}
