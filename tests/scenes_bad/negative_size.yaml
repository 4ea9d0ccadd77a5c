# expect: obstacles[0].box.size[1]: must be positive, got -1.28
name: bad
obstacles:
  - name: table
    box: {size: [0.68, -1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
