# Issue 12 / thesis 2.2: a tray carried with both hands across the table.
name: tray_blocked
description: "A 0.40 x 0.30 x 0.05 m tray on the main table, carried with both hands across it"
robot: justin
start: crossing_5_5
obstacles:
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
    support: true
objects:
  # the tray's long axis across the robot (yaw 90 deg): one hand at each end; it goes from
  # the table's near edge to its far half
  - {name: tray_1, type: tray, pose: {x: 0.50, y: 0.0, z: 0.766, yaw: 90}}
  - {name: cube_1, type: cube, pose: {x: 0.85, y: 0.05, z: 0.766}}
slots:
  - {name: tray_spot, pose: {x: 0.85, y: 0.0, z: 0.766, yaw: 90}}
  - {name: tray_home, pose: {x: 0.50, y: 0.0, z: 0.766, yaw: 90}}
wall:
  enabled: false
