# @package _global_
# fast, and a 20 ms planning step over the same 0.4 s (H = 20): the cheapest planner
planner_preset: fast_dt20
task:
  planner_model:
    cone: pyramidal
    solver_iterations: 3
    ls_iterations: 5
    tolerance: 1.0e-6
    terrain_condim: 1
    timestep: 0.02
mppi:
  horizon: 20
