# Thesis 4.4, one-arm scenario III: a shelf, front edge 0.65 m from the robot.
# Our reading of the source (its corner points are garbled): boards 0.60 m deep
# (x 0.65..1.25) and 0.90 m wide, 0.019 m thick, their TOP faces at 1.074, 1.364,
# 1.674 and 2.054 m (table 4.5's objects stand at z = 1.075 on the lowest); a closed
# cabinet below the lowest board, side walls and a back wall. Table 4.6 leaves the
# idle left hand at y = 0.37..0.50, x = 0.70, z = 1.1: a shelf centred on the robot
# would swallow it, so ours stands in front of the planning right arm, y -0.60..0.30
# (usable about y -0.55..0.25, which holds all of table 4.5). Start: table 4.6.
name: shelf
description: "One-arm shelf: tea box between a glass and a carafe (thesis 4.4, table 4.5)"
robot: justin
start: shelf_4_6
obstacles:
  - name: board_1
    box: {size: [0.60, 0.90, 0.019]}
    pose: {x: 0.95, y: -0.15, z: 1.0645}
    support: true
  - name: board_2
    box: {size: [0.60, 0.90, 0.019]}
    pose: {x: 0.95, y: -0.15, z: 1.3545}
    support: true
  - name: board_3
    box: {size: [0.60, 0.90, 0.019]}
    pose: {x: 0.95, y: -0.15, z: 1.6645}
    support: true
  - name: board_4
    box: {size: [0.60, 0.90, 0.019]}
    pose: {x: 0.95, y: -0.15, z: 2.0445}
    support: true
  - name: cabinet
    box: {size: [0.60, 0.90, 1.0455]}
    pose: {x: 0.95, y: -0.15, z: 0.52275}
  - name: side_wall_left
    box: {size: [0.60, 0.02, 1.10]}
    pose: {x: 0.95, y: 0.31, z: 1.60}
  - name: side_wall_right
    box: {size: [0.60, 0.02, 1.10]}
    pose: {x: 0.95, y: -0.61, z: 1.60}
  - name: back_wall
    box: {size: [0.02, 0.94, 1.10]}
    pose: {x: 1.26, y: -0.15, z: 1.60}
objects:
  # Table 4.5, on the lowest board (top at 1.074 m).
  - {name: glass_1, type: glass, pose: {x: 1.0, y: -0.4, z: 1.074}}
  - {name: carafe, type: carafe, pose: {x: 1.0, y: 0.0, z: 1.074}}
  - {name: teabox, type: teabox, pose: {x: 1.05, y: -0.2, z: 1.074}}
