# bench planning's Panda cases (issue 24): the row of pillars of planning_pillars.yaml with a bar
# of short posts above it: the hand, pointing down, passes between the pillars' tops and the
# bar, or round the row's end. Start and goal in bench planning.
name: panda_planning_pillars_posts
description: "Panda planning: pillars on the table, a bar of posts above them"
robot: panda_dual
start: ready
obstacles:
  - name: table
    box: {size: [0.60, 1.40, 0.75]}
    pose: {x: 0.55, y: 0.0, z: 0.375}
    support: true
  - {name: pillar_1, cylinder: {radius: 0.03, height: 0.30}, pose: {x: 0.55, y: -0.50, z: 0.90}}
  - {name: pillar_2, cylinder: {radius: 0.03, height: 0.30}, pose: {x: 0.55, y: -0.40, z: 0.90}}
  - {name: pillar_3, cylinder: {radius: 0.03, height: 0.30}, pose: {x: 0.55, y: -0.30, z: 0.90}}
  - {name: pillar_4, cylinder: {radius: 0.03, height: 0.30}, pose: {x: 0.55, y: -0.20, z: 0.90}}
  - {name: pillar_5, cylinder: {radius: 0.03, height: 0.30}, pose: {x: 0.55, y: -0.10, z: 0.90}}
  - {name: post_1, cylinder: {radius: 0.05, height: 0.10}, pose: {x: 0.55, y: -0.50, z: 1.40}}
  - {name: post_2, cylinder: {radius: 0.05, height: 0.10}, pose: {x: 0.55, y: -0.40, z: 1.40}}
  - {name: post_3, cylinder: {radius: 0.05, height: 0.10}, pose: {x: 0.55, y: -0.30, z: 1.40}}
  - {name: post_4, cylinder: {radius: 0.05, height: 0.10}, pose: {x: 0.55, y: -0.20, z: 1.40}}
  - {name: post_5, cylinder: {radius: 0.05, height: 0.10}, pose: {x: 0.55, y: -0.10, z: 1.40}}
wall:
  enabled: false
