# @package _global_
# Newton capped at 8 iterations, MuJoCo's line search left alone (50 steps): the cap by itself,
# which on the stairs leaves a 0.4 s rollout's trunk a few millimetres from the converged one
# (docs/results/solver_iterations)
planner_preset: iter8
task:
  planner_model:
    solver_iterations: 8
