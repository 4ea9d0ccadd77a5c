# bench planning's Panda cases (issue 24): the right hand, pointing forward, from one
# compartment of a shelf to the one beside it -- out past the divider and in again. Start
# and goal in bench planning.
name: panda_planning_compartments
description: "Panda planning: a shelf with two compartments side by side"
robot: panda_dual
start: ready
obstacles:
  - name: table
    box: {size: [0.60, 1.40, 0.75]}
    pose: {x: 0.55, y: 0.0, z: 0.375}
    support: true
  - {name: board_low, box: {size: [0.30, 0.66, 0.02]}, pose: {x: 0.70, y: -0.27, z: 0.96}}
  - {name: board_top, box: {size: [0.30, 0.66, 0.02]}, pose: {x: 0.70, y: -0.27, z: 1.26}}
  - {name: divider, box: {size: [0.30, 0.02, 0.28]}, pose: {x: 0.70, y: -0.27, z: 1.11}}
  - {name: side_right, box: {size: [0.30, 0.02, 0.32]}, pose: {x: 0.70, y: -0.61, z: 1.11}}
  - {name: side_left, box: {size: [0.30, 0.02, 0.32]}, pose: {x: 0.70, y: 0.07, z: 1.11}}
  - {name: back, box: {size: [0.02, 0.70, 0.32]}, pose: {x: 0.86, y: -0.27, z: 1.11}}
wall:
  enabled: false
