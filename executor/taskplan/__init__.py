"""``bimanual plan-task GOAL.yaml``: the script writes itself (issue 23).

goal.py   the goal file: which objects go where (place), which slots to fill with what (fill)
model.py  the cost model from our own parts: IK reach per arm, object and target, the
          timing's rest-to-rest bound for every operation, which pairs may share a
          parallel or joint step (the classifier's regions, the combined goal checked)
solve.py  CP-SAT: objects to arms and slots (the lower bound), then the left and right
          jobs paired into synchronous steps, then their order
script.py the script written, validated, and solved again with what validation refused
"""
