# Thesis 4.3, one-arm scenario II, case 4 (table 4.3): the tea box `teabox` is the
# target, the other objects are obstacles; start table 4.1.
name: obstacles_case4
description: "One-arm obstacles, case 4: tea box among 4 obstacles (thesis table 4.3)"
robot: justin
start: table_4_1
obstacles:
  # Main table (4.2.1): 0.766 x 1.28 x 0.68 m (H x W x D), front edge 0.34 m in
  # front of the robot's base: x 0.34..1.02, y -0.64..0.64, top at z = 0.766.
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
    support: true
objects:
# Object z is the bottom face: 0.766 (the thesis prints 0.77; its object origins sat 4 mm above the table top).
  - {name: glass_1, type: glass, pose: {x: 0.38, y: -0.6, z: 0.766}}
  - {name: carafe, type: carafe, pose: {x: 0.78, y: -0.6, z: 0.766}}
  - {name: teabox_2, type: teabox, pose: {x: 0.38, y: -0.3, z: 0.766}}
  - {name: glass_2, type: glass, pose: {x: 0.78, y: -0.3, z: 0.766}}
  - {name: teabox, type: teabox, pose: {x: 0.58, y: -0.45, z: 0.766}}
