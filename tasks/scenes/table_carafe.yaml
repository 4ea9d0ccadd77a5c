# Thesis 4.2, one-arm scenario I: a carafe on the empty table; start table 4.1.
# `bimanual reach` moves the carafe over the table; this is its initial place.
name: table_carafe
description: "One-arm table: a carafe to grasp with the right hand (thesis 4.2)"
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
  - {name: carafe, type: carafe, pose: {x: 0.7, y: -0.3, z: 0.766}}
