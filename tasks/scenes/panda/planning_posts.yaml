# bench planning's Panda cases (issue 24): a wall of short posts (cylinders as tall as they are
# wide, 0.15 m apart: a grid of ball-like obstacles -- the scene language has boxes and
# cylinders) across the table, the right hand pointing down from in front of it to behind it.
# Start and goal in bench planning.
name: panda_planning_posts
description: "Panda planning: a wall of short posts across the table"
robot: panda_dual
start: ready
obstacles:
  - name: table
    box: {size: [0.60, 1.40, 0.75]}
    pose: {x: 0.55, y: 0.0, z: 0.375}
    support: true
  - {name: post_1, cylinder: {radius: 0.05, height: 0.10}, pose: {x: 0.55, y: -0.45, z: 0.82}}
  - {name: post_2, cylinder: {radius: 0.05, height: 0.10}, pose: {x: 0.55, y: -0.45, z: 0.94}}
  - {name: post_3, cylinder: {radius: 0.05, height: 0.10}, pose: {x: 0.55, y: -0.30, z: 0.82}}
  - {name: post_4, cylinder: {radius: 0.05, height: 0.10}, pose: {x: 0.55, y: -0.30, z: 0.94}}
  - {name: post_5, cylinder: {radius: 0.05, height: 0.10}, pose: {x: 0.55, y: -0.15, z: 0.82}}
  - {name: post_6, cylinder: {radius: 0.05, height: 0.10}, pose: {x: 0.55, y: -0.15, z: 0.94}}
wall:
  enabled: false
