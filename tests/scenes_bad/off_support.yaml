# expect: object 'glass_1' at (2.000, 0.000) is not over any support (table)
name: bad
obstacles:
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
    support: true
objects:
  - {name: glass_1, type: glass, pose: {x: 2.0, y: 0.0, z: 0.766}}
