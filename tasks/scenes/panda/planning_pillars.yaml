# bench planning's Panda cases (issue 24): the right hand, pointing down, from in front of a row
# of pillars on the table to behind it; the pillars stand 0.10 m apart, closer than the hand is
# wide, so it goes over them. Start and goal in bench planning.
name: panda_planning_pillars
description: "Panda planning: a row of pillars on the table between the hand's start and goal"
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
wall:
  enabled: false
