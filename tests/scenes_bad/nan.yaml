# expect: objects[0].pose.x: must be finite, got nan
name: bad
obstacles:
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
    support: true
objects:
  - {name: cube_1, type: cube, pose: {x: .nan, y: 0.0, z: 0.766}}
