# @package _global_
# Newton capped at 5 iterations, MuJoCo's line search left alone (50 steps): between iter8 and
# iter3, whose line search is capped at 5 as well
planner_preset: iter5
task:
  planner_model:
    solver_iterations: 5
