# Two Pandas (robots/panda_dual): eight cubes from the table's sides laid out as two
# columns and a middle cube (a DLR-logo-like arrangement scaled to the Panda's reach,
# on a 0.12 m grid: the gripper is 0.20 m wide).
name: panda_logo
description: "Two Pandas: cubes from the sides into two letter columns and the middle (DLR-logo-like)"
robot: panda_dual
start: ready
obstacles:
  - name: table
    box: {size: [0.60, 1.40, 0.75]}
    pose: {x: 0.55, y: 0.0, z: 0.375}
    support: true
objects:
  - {name: cube_l1, type: cube, pose: {x: 0.40, y: 0.50, z: 0.75, yaw: 0}}
  - {name: cube_l2, type: cube, pose: {x: 0.52, y: 0.50, z: 0.75, yaw: 30}}
  - {name: cube_l3, type: cube, pose: {x: 0.64, y: 0.50, z: 0.75, yaw: -20}}
  - {name: cube_l4, type: cube, pose: {x: 0.46, y: 0.62, z: 0.75, yaw: 10}}
  - {name: cube_r1, type: cube, pose: {x: 0.40, y: -0.50, z: 0.75, yaw: 0}}
  - {name: cube_r2, type: cube, pose: {x: 0.52, y: -0.50, z: 0.75, yaw: -30}}
  - {name: cube_r3, type: cube, pose: {x: 0.64, y: -0.50, z: 0.75, yaw: 20}}
  - {name: cube_r4, type: cube, pose: {x: 0.46, y: -0.62, z: 0.75, yaw: -10}}
slots:
  - {name: D1, pose: {x: 0.42, y: 0.24, z: 0.75}}
  - {name: D2, pose: {x: 0.54, y: 0.24, z: 0.75}}
  - {name: D3, pose: {x: 0.66, y: 0.24, z: 0.75}}
  - {name: R1, pose: {x: 0.42, y: -0.24, z: 0.75}}
  - {name: R2, pose: {x: 0.54, y: -0.24, z: 0.75}}
  - {name: R3, pose: {x: 0.66, y: -0.24, z: 0.75}}
  - {name: M1, pose: {x: 0.48, y: 0.06, z: 0.75}}
  - {name: M2, pose: {x: 0.60, y: -0.06, z: 0.75}}
