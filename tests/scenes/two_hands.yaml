# Tests of two hands on one object (issue 12): the tray of tasks/scenes/tray.yaml and a cube
# on each side, so that a hand can be full when both are needed.
name: two_hands
description: "A tray in front of the robot, a cube on either side of it"
robot: justin
start: crossing_5_5
obstacles:
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
    support: true
objects:
  - {name: tray_1, type: tray, pose: {x: 0.50, y: 0.0, z: 0.766, yaw: 90}}
  - {name: cube_l, type: cube, pose: {x: 0.55, y: 0.40, z: 0.766}}
  - {name: cube_r, type: cube, pose: {x: 0.55, y: -0.40, z: 0.766}}
slots:
  - {name: tray_spot, pose: {x: 0.85, y: 0.0, z: 0.766, yaw: 90}}
  - {name: spot_l, pose: {x: 0.70, y: 0.35, z: 0.766}}
  - {name: spot_r, pose: {x: 0.70, y: -0.35, z: 0.766}}
wall:
  enabled: false
