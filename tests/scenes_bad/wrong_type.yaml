# expect: obstacles[0].box.size: expected a list of numbers, got a string
name: bad
obstacles:
  - name: table
    box: {size: big}
    pose: {x: 0.68, y: 0.0, z: 0.383}
