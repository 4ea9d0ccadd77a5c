# Thesis 5.2.2, two-arm scenario II: one cube per side table at (0.26, +-0.78),
# yaw +-15.74 deg; targets inside the shared band, possibly crossed over; no wall.
# Start: table 5.5 (arms), table 5.2 (the rest).
name: crossing
description: "Two-arm crossing: two cubes into the shared band, crossed or not (thesis 5.2.2)"
robot: justin
start: crossing_5_5
obstacles:
  # Main table (4.2.1): 0.766 x 1.28 x 0.68 m (H x W x D), front edge 0.34 m in
  # front of the robot's base: x 0.34..1.02, y -0.64..0.64, top at z = 0.766.
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
    support: true
  # Side tables (5.2.1.1). The source's corner points are garbled; our reading: the
  # table 5.1 cubes lie at x 0.00..0.79, |y| 0.60..0.95, so each side table spans
  # x -0.10..0.85, |y| 0.56..1.00 at the main table's height (overlapping its corners).
  - name: side_table_left
    box: {size: [0.95, 0.44, 0.766]}
    pose: {x: 0.375, y: 0.78, z: 0.383}
    support: true
  - name: side_table_right
    box: {size: [0.95, 0.44, 0.766]}
    pose: {x: 0.375, y: -0.78, z: 0.383}
    support: true
objects:
# Object z is the bottom face: 0.766 (the thesis prints 0.77; its object origins sat 4 mm above the table top).
  - {name: cube_left, type: cube, pose: {x: 0.26, y: 0.78, z: 0.766, yaw: 15.74}}
  - {name: cube_right, type: cube, pose: {x: 0.26, y: -0.78, z: 0.766, yaw: -15.74}}
slots:
  # Targets inside the shared band: `near_*` on the arm's own side, `cross_*` on the other.
  - {name: near_left, pose: {x: 0.62, y: 0.08, z: 0.766}}
  - {name: near_right, pose: {x: 0.62, y: -0.08, z: 0.766}}
  - {name: cross_left, pose: {x: 0.72, y: -0.10, z: 0.766}}
  - {name: cross_right, pose: {x: 0.52, y: 0.10, z: 0.766}}
wall:
  enabled: false
