# expect: objects[1].name: duplicate name 'cube_1' (first used at objects[0])
name: bad
obstacles:
  - name: table
    box: {size: [0.68, 1.28, 0.766]}
    pose: {x: 0.68, y: 0.0, z: 0.383}
    support: true
objects:
  - {name: cube_1, type: cube, pose: {x: 0.6, y: 0.0, z: 0.766}}
  - {name: cube_1, type: cube, pose: {x: 0.8, y: 0.0, z: 0.766}}
