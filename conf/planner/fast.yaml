# @package _global_
# everything at once: pyramidal cones, Newton capped at 3 / 5, frictionless non-foot contacts,
# a 1e-6 tolerance (at 10 ms)
planner_preset: fast
task:
  planner_model:
    cone: pyramidal
    solver_iterations: 3
    ls_iterations: 5
    tolerance: 1.0e-6
    terrain_condim: 1
