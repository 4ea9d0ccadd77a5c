fill:
- objects: red_*
  slots: R*
- objects: blue_*
  slots: B*
scene: scene.yaml
start: ready
