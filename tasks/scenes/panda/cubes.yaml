# Two Pandas on a stand (robots/panda_dual) in front of a table, cubes on either side:
# the cube scene of thesis 5.2.1 scaled to the Panda's reach (0.855 m from its base).
# The arm bases stand 0.80 m above the floor at y = +-0.30 m; the table top lies
# 0.05 m below them.
name: panda_cubes
description: "Two Pandas: cubes from the table's sides to its middle (cubes scene, scaled to the Panda)"
robot: panda_dual
start: ready
obstacles:
  - name: table
    box: {size: [0.60, 1.40, 0.75]}
    pose: {x: 0.55, y: 0.0, z: 0.375}
    support: true
objects:
  - {name: cube_l1, type: cube, pose: {x: 0.45, y: 0.45, z: 0.75, yaw: 10}}
  - {name: cube_l2, type: cube, pose: {x: 0.60, y: 0.50, z: 0.75, yaw: -20}}
  - {name: cube_r1, type: cube, pose: {x: 0.45, y: -0.45, z: 0.75, yaw: -10}}
  - {name: cube_r2, type: cube, pose: {x: 0.60, y: -0.50, z: 0.75, yaw: 20}}
slots:
  - {name: l1, pose: {x: 0.50, y: 0.20, z: 0.75}}
  - {name: l2, pose: {x: 0.62, y: 0.22, z: 0.75}}
  - {name: r1, pose: {x: 0.50, y: -0.20, z: 0.75}}
  - {name: r2, pose: {x: 0.62, y: -0.22, z: 0.75}}
  - {name: mid_left, pose: {x: 0.55, y: 0.08, z: 0.75}}
  - {name: mid_right, pose: {x: 0.55, y: -0.08, z: 0.75}}
