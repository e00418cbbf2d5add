# @package _global_
# elliptic cones' frictional-to-normal impedance ratio 10 instead of 100 (MJPC's quadruped)
planner_preset: impratio10
task:
  planner_model:
    impratio: 10.0
