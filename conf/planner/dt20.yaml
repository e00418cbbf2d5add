# @package _global_
# a 20 ms planning step over the same 0.4 s look-ahead (H = 20); the control period stays 10 ms
planner_preset: dt20
task:
  planner_model:
    timestep: 0.02
mppi:
  horizon: 20
