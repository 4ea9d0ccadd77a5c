# bimanual plan-task examples/panda_logo_goal.yaml -o panda_logo.task --explain
# tasks/panda/logo.task's layout on the dual Panda, said as a goal: every slot filled with the cubes.
scene: ../tasks/scenes/panda/logo.yaml
fill:
  - {slots: "*", objects: "*"}
