# @package _global_
# terrain condim 1: every contact but the feet's frictionless (the feet have priority, condim 3)
planner_preset: body_frictionless
task:
  planner_model:
    terrain_condim: 1
