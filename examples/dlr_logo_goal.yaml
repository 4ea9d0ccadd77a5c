# bimanual plan-task examples/dlr_logo_goal.yaml -o logo.task --explain
# The DLR logo of tasks/dlr_logo.task, said as a goal: fill the D, L and R slots with the cubes.
scene: ../tasks/scenes/dlr_logo.yaml
start: cubes_5_2
fill:
  - {slots: ["D*", "L*", "R*"], objects: "cube_*"}
