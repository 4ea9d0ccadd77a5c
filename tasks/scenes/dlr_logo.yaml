# Thesis 6.3, the real-robot test: cubes from the side tables laid out as the letters
# DLR on the main table. The real cubes lay at random; we use table 5.1's 22 cubes.
# Letters on a 0.12 m grid (4 rows x 3 columns; a hand needs ~0.09 m beside a cube),
# read from the robot: D on its left (y > 0), L in the middle, R on its right.
# D1..D8, L1..L6, R1..R7 number each letter's cubes row by row from the far row.
name: dlr_logo
description: "DLR logo: 21 cubes from the side tables laid out as the letters D, L, R (thesis 6.3)"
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
  - {name: D1, pose: {x: 0.86, y: 0.52, z: 0.766}}
  - {name: D2, pose: {x: 0.86, y: 0.4, z: 0.766}}
  - {name: D3, pose: {x: 0.74, y: 0.52, z: 0.766}}
  - {name: D4, pose: {x: 0.74, y: 0.28, z: 0.766}}
  - {name: D5, pose: {x: 0.62, y: 0.52, z: 0.766}}
  - {name: D6, pose: {x: 0.62, y: 0.28, z: 0.766}}
  - {name: D7, pose: {x: 0.5, y: 0.52, z: 0.766}}
  - {name: D8, pose: {x: 0.5, y: 0.4, z: 0.766}}
  - {name: L1, pose: {x: 0.86, y: 0.12, z: 0.766}}
  - {name: L2, pose: {x: 0.74, y: 0.12, z: 0.766}}
  - {name: L3, pose: {x: 0.62, y: 0.12, z: 0.766}}
  - {name: L4, pose: {x: 0.5, y: 0.12, z: 0.766}}
  - {name: L5, pose: {x: 0.5, y: 0.0, z: 0.766}}
  - {name: L6, pose: {x: 0.5, y: -0.12, z: 0.766}}
  - {name: R1, pose: {x: 0.86, y: -0.28, z: 0.766}}
  - {name: R2, pose: {x: 0.86, y: -0.4, z: 0.766}}
  - {name: R3, pose: {x: 0.74, y: -0.28, z: 0.766}}
  - {name: R4, pose: {x: 0.74, y: -0.52, z: 0.766}}
  - {name: R5, pose: {x: 0.62, y: -0.28, z: 0.766}}
  - {name: R6, pose: {x: 0.62, y: -0.4, z: 0.766}}
  - {name: R7, pose: {x: 0.5, y: -0.28, z: 0.766}}
  - {name: R8, pose: {x: 0.5, y: -0.52, z: 0.766}}
wall:
  # Thesis 5.2.1.1: 0.65 x 0.004 x 0.7 m (H x W x D) on the mid-plane, standing on
  # the main table: x 0.35..1.05, z 0.766..1.416.
  enabled: true
  center: [0.70, 0.0, 1.091]
  size: [0.70, 0.004, 0.65]
