# bench planning's Panda cases (issue 24): the right hand, pointing forward, from the lower
# compartment of a shelf into the one above it -- out, up past the board, back in. Start and
# goal in bench planning.
name: panda_planning_shelf
description: "Panda planning: a shelf of two compartments in front of the right arm"
robot: panda_dual
start: ready
obstacles:
  - name: table
    box: {size: [0.60, 1.40, 0.75]}
    pose: {x: 0.55, y: 0.0, z: 0.375}
    support: true
  - {name: board_low, box: {size: [0.30, 0.56, 0.02]}, pose: {x: 0.70, y: -0.30, z: 0.84}}
  - {name: board_mid, box: {size: [0.30, 0.56, 0.02]}, pose: {x: 0.70, y: -0.30, z: 1.10}}
  - {name: board_top, box: {size: [0.30, 0.56, 0.02]}, pose: {x: 0.70, y: -0.30, z: 1.36}}
  - {name: side_right, box: {size: [0.30, 0.02, 0.54]}, pose: {x: 0.70, y: -0.59, z: 1.10}}
  - {name: side_left, box: {size: [0.30, 0.02, 0.54]}, pose: {x: 0.70, y: -0.01, z: 1.10}}
  - {name: back, box: {size: [0.02, 0.60, 0.54]}, pose: {x: 0.86, y: -0.30, z: 1.10}}
wall:
  enabled: false
