name: retreat_blocked
description: "a bench plan-task goal (two colours, 22 cubes): the right hand grabs red_11 beside blue_11, which it put down a step before"
robot: justin
start: cubes_5_2
obstacles:
- name: table
  box:
    size:
    - 0.68
    - 1.28
    - 0.766
  pose:
    x: 0.68
    y: 0.0
    z: 0.383
  support: true
- name: side_table_left
  box:
    size:
    - 0.95
    - 0.44
    - 0.766
  pose:
    x: 0.375
    y: 0.78
    z: 0.383
  support: true
- name: side_table_right
  box:
    size:
    - 0.95
    - 0.44
    - 0.766
  pose:
    x: 0.375
    y: -0.78
    z: 0.383
  support: true
objects:
- name: red_1
  type: cube
  pose:
    x: 0.86
    y: -0.04
    z: 0.766
    yaw: 63.8
- name: blue_1
  type: cube
  pose:
    x: 0.26
    y: -0.82
    z: 0.766
    yaw: 18.4
- name: red_2
  type: cube
  pose:
    x: 0.74
    y: 0.7
    z: 0.766
    yaw: 85.3
- name: blue_2
  type: cube
  pose:
    x: 0.26
    y: 0.7
    z: 0.766
    yaw: 45.0
- name: red_3
  type: cube
  pose:
    x: 0.74
    y: -0.4
    z: 0.766
    yaw: 40.8
- name: blue_3
  type: cube
  pose:
    x: 0.62
    y: -0.28
    z: 0.766
    yaw: 22.4
- name: red_4
  type: cube
  pose:
    x: 0.14
    y: -0.7
    z: 0.766
    yaw: 48.0
- name: blue_4
  type: cube
  pose:
    x: 0.62
    y: 0.7
    z: 0.766
    yaw: 77.8
- name: red_5
  type: cube
  pose:
    x: 0.5
    y: 0.32
    z: 0.766
    yaw: 6.5
- name: blue_5
  type: cube
  pose:
    x: 0.86
    y: 0.32
    z: 0.766
    yaw: 59.2
- name: red_6
  type: cube
  pose:
    x: 0.62
    y: -0.52
    z: 0.766
    yaw: 13.2
- name: blue_6
  type: cube
  pose:
    x: 0.5
    y: 0.44
    z: 0.766
    yaw: 20.3
- name: red_7
  type: cube
  pose:
    x: 0.62
    y: -0.7
    z: 0.766
    yaw: 76.8
- name: blue_7
  type: cube
  pose:
    x: 0.86
    y: -0.52
    z: 0.766
    yaw: 6.5
- name: red_8
  type: cube
  pose:
    x: 0.5
    y: -0.16
    z: 0.766
    yaw: 65.9
- name: blue_8
  type: cube
  pose:
    x: 0.5
    y: 0.08
    z: 0.766
    yaw: 5.2
- name: red_9
  type: cube
  pose:
    x: 0.74
    y: -0.7
    z: 0.766
    yaw: 45.9
- name: blue_9
  type: cube
  pose:
    x: 0.5
    y: 0.7
    z: 0.766
    yaw: 56.1
- name: red_10
  type: cube
  pose:
    x: 0.74
    y: 0.44
    z: 0.766
    yaw: 13.2
- name: blue_10
  type: cube
  pose:
    x: 0.38
    y: -0.7
    z: 0.766
    yaw: 72.2
- name: red_11
  type: cube
  pose:
    x: 0.5
    y: -0.28
    z: 0.766
    yaw: 19.9
- name: blue_11
  type: cube
  pose:
    x: 0.86
    y: 0.2
    z: 0.766
    yaw: 42.8
slots:
- name: R1
  pose:
    x: 0.62
    y: -0.04
    z: 0.766
- name: R2
  pose:
    x: 0.62
    y: -0.4
    z: 0.766
- name: R3
  pose:
    x: 0.14
    y: 0.82
    z: 0.766
- name: R4
  pose:
    x: 0.38
    y: 0.7
    z: 0.766
- name: R5
  pose:
    x: 0.5
    y: -0.82
    z: 0.766
- name: R6
  pose:
    x: 0.5
    y: 0.2
    z: 0.766
- name: R7
  pose:
    x: 0.74
    y: 0.82
    z: 0.766
- name: R8
  pose:
    x: 0.86
    y: -0.28
    z: 0.766
- name: R9
  pose:
    x: 0.62
    y: 0.44
    z: 0.766
- name: R10
  pose:
    x: 0.74
    y: -0.82
    z: 0.766
- name: R11
  pose:
    x: 0.74
    y: 0.08
    z: 0.766
- name: B1
  pose:
    x: 0.5
    y: -0.52
    z: 0.766
- name: B2
  pose:
    x: 0.74
    y: -0.04
    z: 0.766
- name: B3
  pose:
    x: 0.62
    y: 0.32
    z: 0.766
- name: B4
  pose:
    x: 0.86
    y: -0.4
    z: 0.766
- name: B5
  pose:
    x: 0.86
    y: 0.44
    z: 0.766
- name: B6
  pose:
    x: 0.86
    y: 0.08
    z: 0.766
- name: B7
  pose:
    x: 0.62
    y: 0.08
    z: 0.766
- name: B8
  pose:
    x: 0.5
    y: -0.7
    z: 0.766
- name: B9
  pose:
    x: 0.26
    y: -0.7
    z: 0.766
- name: B10
  pose:
    x: 0.62
    y: -0.16
    z: 0.766
- name: B11
  pose:
    x: 0.5
    y: -0.04
    z: 0.766
wall:
  enabled: true
  center:
  - 0.7
  - 0.0
  - 1.091
  size:
  - 0.7
  - 0.004
  - 0.65
