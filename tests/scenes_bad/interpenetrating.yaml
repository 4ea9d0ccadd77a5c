# expect: object 'cube_1' interpenetrates object 'cube_2'
name: bad
obstacles:
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
    support: true
objects:
  - {name: cube_1, type: cube, pose: {x: 0.60, y: 0.0, z: 0.766}}
  - {name: cube_2, type: cube, pose: {x: 0.63, y: 0.0, z: 0.766}}
