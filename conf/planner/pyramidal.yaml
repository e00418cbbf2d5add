# @package _global_
# pyramidal friction cones instead of elliptic ones (the walk and box planners have them already)
planner_preset: pyramidal
task:
  planner_model:
    cone: pyramidal
