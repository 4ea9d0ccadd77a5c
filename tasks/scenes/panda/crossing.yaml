# Two Pandas (robots/panda_dual): one cube per side, each carried across the mid-plane
# (thesis 5.2.2's crossing, scaled to the Panda's reach): joint or sequential.
name: panda_crossing
description: "Two Pandas: the cubes cross over into the other arm's half (crossing scene, scaled)"
robot: panda_dual
start: ready
obstacles:
  - name: table
    box: {size: [0.60, 1.40, 0.75]}
    pose: {x: 0.55, y: 0.0, z: 0.375}
    support: true
objects:
  - {name: cube_left, type: cube, pose: {x: 0.45, y: 0.40, z: 0.75, yaw: 15}}
  - {name: cube_right, type: cube, pose: {x: 0.45, y: -0.40, z: 0.75, yaw: -15}}
slots:
  - {name: cross_left, pose: {x: 0.66, y: -0.12, z: 0.75}}
  - {name: cross_right, pose: {x: 0.44, y: 0.12, z: 0.75}}
