# bimanual campaign examples/campaign.yaml --db results.sqlite   (12 runs)
# then: bimanual campaign report results.sqlite -o report/
name: strategies-on-crossing
tasks: [../tasks/crossing.task, ../tasks/handoff.task]   # task scripts, relative to this file
cases: []                                                # or bench planning cases (one_arm_table, shelf, ...)
seeds: [1, 2, 3]                                         # or {from: 1, count: 100}
strategy: [auto, sequential]                             # any run option may be a list:
collision: [fast]                                        #   planner, deadline_s, timing, sim, ...
