# @package _global_
# CubicSpline-k4 alone, 3 seeds: the real-time study's widest N and its cheaper planner
batch_samplers:
  - {_target_: mppi_torch.samplers.CubicSplineSampler, num_knots: 4}
num_episodes: 3
