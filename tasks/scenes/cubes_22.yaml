# Thesis 5.2.1, two-arm scenario I: 11 cubes on each side table (table 5.1, yaw in
# degrees), to be moved to the main table; the virtual wall stands in the middle.
# The thesis' target places came from an unpublished file: ours are two 0.12 m grids,
# l1..l11 left and r1..r11 right, all outside the shared band (the thesis designed
# this scenario so that every step can run in parallel). Start: table 5.2.
name: cubes_22
description: "Two-arm cubes: 22 cubes from the side tables to the main table (thesis 5.2.1)"
robot: justin
start: cubes_5_2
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
  - {name: cube_1, type: cube, pose: {x: 0.156, y: 0.675, z: 0.766, yaw: 37.09}}
  - {name: cube_2, type: cube, pose: {x: 0.34, y: 0.797, z: 0.766, yaw: 41.55}}
  - {name: cube_3, type: cube, pose: {x: 0.292, y: 0.617, z: 0.766, yaw: 16.44}}
  - {name: cube_4, type: cube, pose: {x: 0.324, y: 0.908, z: 0.766, yaw: 11.43}}
  - {name: cube_5, type: cube, pose: {x: 0.01, y: 0.854, z: 0.766, yaw: 13.89}}
  - {name: cube_6, type: cube, pose: {x: 0.787, y: 0.8, z: 0.766, yaw: 38.81}}
  - {name: cube_7, type: cube, pose: {x: 0.003, y: 0.751, z: 0.766, yaw: 24.89}}
  - {name: cube_8, type: cube, pose: {x: 0.119, y: 0.942, z: 0.766, yaw: 13.03}}
  - {name: cube_9, type: cube, pose: {x: 0.394, y: 0.614, z: 0.766, yaw: 36.98}}
  - {name: cube_10, type: cube, pose: {x: 0.023, y: 0.602, z: 0.766, yaw: 30.54}}
  - {name: cube_11, type: cube, pose: {x: 0.217, y: 0.942, z: 0.766, yaw: 25.51}}
  - {name: cube_12, type: cube, pose: {x: 0.249, y: -0.696, z: 0.766, yaw: -15.73}}
  - {name: cube_13, type: cube, pose: {x: 0.377, y: -0.613, z: 0.766, yaw: -9.23}}
  - {name: cube_14, type: cube, pose: {x: 0.289, y: -0.866, z: 0.766, yaw: -22.74}}
  - {name: cube_15, type: cube, pose: {x: 0.068, y: -0.682, z: 0.766, yaw: -2.83}}
  - {name: cube_16, type: cube, pose: {x: 0.108, y: -0.84, z: 0.766, yaw: -0.38}}
  - {name: cube_17, type: cube, pose: {x: 0.365, y: -0.75, z: 0.766, yaw: -41.69}}
  - {name: cube_18, type: cube, pose: {x: 0.069, y: -0.946, z: 0.766, yaw: -14.28}}
  - {name: cube_19, type: cube, pose: {x: 0.192, y: -0.938, z: 0.766, yaw: -8.35}}
  - {name: cube_20, type: cube, pose: {x: 0.002, y: -0.79, z: 0.766, yaw: -18.98}}
  - {name: cube_21, type: cube, pose: {x: 0.39, y: -0.878, z: 0.766, yaw: -30.01}}
  - {name: cube_22, type: cube, pose: {x: 0.178, y: -0.606, z: 0.766, yaw: -8.08}}
slots:
  - {name: l1, pose: {x: 0.5, y: 0.26, z: 0.766}}
  - {name: l2, pose: {x: 0.5, y: 0.38, z: 0.766}}
  - {name: l3, pose: {x: 0.5, y: 0.5, z: 0.766}}
  - {name: l4, pose: {x: 0.62, y: 0.26, z: 0.766}}
  - {name: l5, pose: {x: 0.62, y: 0.38, z: 0.766}}
  - {name: l6, pose: {x: 0.62, y: 0.5, z: 0.766}}
  - {name: l7, pose: {x: 0.74, y: 0.26, z: 0.766}}
  - {name: l8, pose: {x: 0.74, y: 0.38, z: 0.766}}
  - {name: l9, pose: {x: 0.74, y: 0.5, z: 0.766}}
  - {name: l10, pose: {x: 0.86, y: 0.26, z: 0.766}}
  - {name: l11, pose: {x: 0.86, y: 0.38, z: 0.766}}
  - {name: r1, pose: {x: 0.5, y: -0.26, z: 0.766}}
  - {name: r2, pose: {x: 0.5, y: -0.38, z: 0.766}}
  - {name: r3, pose: {x: 0.5, y: -0.5, z: 0.766}}
  - {name: r4, pose: {x: 0.62, y: -0.26, z: 0.766}}
  - {name: r5, pose: {x: 0.62, y: -0.38, z: 0.766}}
  - {name: r6, pose: {x: 0.62, y: -0.5, z: 0.766}}
  - {name: r7, pose: {x: 0.74, y: -0.26, z: 0.766}}
  - {name: r8, pose: {x: 0.74, y: -0.38, z: 0.766}}
  - {name: r9, pose: {x: 0.74, y: -0.5, z: 0.766}}
  - {name: r10, pose: {x: 0.86, y: -0.26, z: 0.766}}
  - {name: r11, pose: {x: 0.86, y: -0.38, z: 0.766}}
wall:
  # Thesis 5.2.1.1: 0.65 x 0.004 x 0.7 m (H x W x D) on the mid-plane, standing on
  # the main table: x 0.35..1.05, z 0.766..1.416.
  enabled: true
  center: [0.70, 0.0, 1.091]
  size: [0.70, 0.004, 0.65]
