# expect: obstacles[0].colour: unknown key
name: bad
obstacles:
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
    support: true
    colour: red
