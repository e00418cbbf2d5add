# @package _global_
# Newton capped at 3 iterations and 5 line-search steps (DIAL-MPC's planner caps at 2 and 5)
planner_preset: iter3
task:
  planner_model:
    solver_iterations: 3
    ls_iterations: 5
