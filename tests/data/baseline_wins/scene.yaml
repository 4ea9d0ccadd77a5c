name: baseline_wins
description: "a dual-Panda goal (plan-task bench goal 10 of seed 1) whose CP-SAT plan, after validation banned jobs, moves more than the nearest-pairs-first baseline"
robot: panda_dual
start: ready
obstacles:
- name: table
  box:
    size:
    - 0.6
    - 1.4
    - 0.75
  pose:
    x: 0.55
    y: 0.0
    z: 0.375
  support: true
objects:
- name: red_1
  type: cube
  pose:
    x: 0.71
    y: -0.48
    z: 0.75
    yaw: 16.8
- name: blue_1
  type: cube
  pose:
    x: 0.35
    y: 0.24
    z: 0.75
    yaw: 25.0
- name: red_2
  type: cube
  pose:
    x: 0.59
    y: 0.24
    z: 0.75
    yaw: 47.8
- name: blue_2
  type: cube
  pose:
    x: 0.47
    y: 0.48
    z: 0.75
    yaw: 70.1
- name: red_3
  type: cube
  pose:
    x: 0.35
    y: -0.48
    z: 0.75
    yaw: 11.3
slots:
- name: R1
  pose:
    x: 0.59
    y: 0.48
    z: 0.75
- name: R2
  pose:
    x: 0.35
    y: 0.36
    z: 0.75
- name: R3
  pose:
    x: 0.59
    y: -0.12
    z: 0.75
- name: B1
  pose:
    x: 0.71
    y: -0.6
    z: 0.75
- name: B2
  pose:
    x: 0.59
    y: -0.6
    z: 0.75
