# expect: obstacles[0].pose.z: missing required field
# expect: objects[0].pose.yaw: expected a number, got a string
# expect: objects[1].type: missing required field
name: bad
obstacles:
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0}
objects:
  - {name: cube_1, type: cube, pose: {x: 0.6, y: 0.0, z: 0.766, yaw: north}}
  - {name: cube_2, pose: {x: 0.7, y: 0.0, z: 0.766}}
