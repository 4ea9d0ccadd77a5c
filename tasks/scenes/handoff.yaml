# Issue 12: cubes passed to the other side of the table -- through hand-off spots in the
# shared band, and hand to hand. The thesis' tables (4.2.1, 5.2.1.1) and start (table 5.5).
name: handoff
description: "Two cubes per side table, hand-off spots in the shared band, targets on the other side"
robot: justin
start: crossing_5_5
obstacles:
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
    support: true
  - name: side_table_left
    box: {size: [0.95, 0.44, 0.766]}
    pose: {x: 0.375, y: 0.78, z: 0.383}
    support: true
  - name: side_table_right
    box: {size: [0.95, 0.44, 0.766]}
    pose: {x: 0.375, y: -0.78, z: 0.383}
    support: true
objects:
  - {name: cube_l1, type: cube, pose: {x: 0.26, y: 0.78, z: 0.766, yaw: 15.74}}
  - {name: cube_l2, type: cube, pose: {x: 0.44, y: 0.72, z: 0.766}}
  - {name: cube_r1, type: cube, pose: {x: 0.26, y: -0.78, z: 0.766, yaw: -15.74}}
  - {name: cube_r2, type: cube, pose: {x: 0.44, y: -0.72, z: 0.766}}
slots:
  # hand-off spots: each hand puts its cubes down just past the middle, on the other's side
  # (spot_l*: the left hand's cubes, right of the middle) ...
  - {name: spot_l1, pose: {x: 0.50, y: -0.07, z: 0.766}}
  - {name: spot_l2, pose: {x: 0.76, y: -0.07, z: 0.766}}
  - {name: spot_r1, pose: {x: 0.63, y: 0.07, z: 0.766}}
  - {name: spot_r2, pose: {x: 0.50, y: 0.09, z: 0.766}}
  # ... and the other hand takes them on to its own side
  - {name: left_1, pose: {x: 0.50, y: 0.28, z: 0.766}}
  - {name: left_2, pose: {x: 0.65, y: 0.32, z: 0.766}}
  - {name: right_1, pose: {x: 0.50, y: -0.28, z: 0.766}}
  - {name: right_2, pose: {x: 0.65, y: -0.32, z: 0.766}}
  - {name: drop_right, pose: {x: 0.75, y: -0.30, z: 0.766}}
  # where the crossed swap (swap_cross.task) ends: from left_1 / right_1, 0.28 m beside the
  # body, a hand cannot rise straight up (the elbow stands 2.4 deg from its limit), which a
  # robot needs to leave a cube it put down (physics plans that straight piece; issue 21)
  - {name: swap_left, pose: {x: 0.62, y: 0.30, z: 0.766}}
  - {name: swap_right, pose: {x: 0.62, y: -0.30, z: 0.766}}
wall:
  enabled: false
