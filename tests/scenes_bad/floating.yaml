# expect: object 'cube_1' is floating 34.0 mm above support 'table'
name: bad
obstacles:
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
    support: true
objects:
  - {name: cube_1, type: cube, pose: {x: 0.60, y: 0.0, z: 0.80}}
