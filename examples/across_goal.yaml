# A goal whose cubes must change sides (issue 23): cube_3 stands on the left side table and goes
# to the right half of the main table, where only the right arm reaches; cube_12 comes the other
# way, near the middle, where the right arm can carry it across alone. plan-task chooses, per
# cube, between one arm crossing, a hand-over and a put-down in the middle for the other hand:
#   bimanual plan-task examples/across_goal.yaml -o across.task --explain
#   bimanual plan-task examples/across_goal.yaml -o across.task --relay put-down   # force one way
scene: ../tasks/scenes/dlr_logo.yaml
place:
  cube_3: {at: [0.60, -0.35, 0.766, 0]}
  cube_12: {at: [0.60, 0.18, 0.766, 0]}
