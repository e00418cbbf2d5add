# @package _global_
# The optimizer study's four-knot samplers (CubicSpline-k4, ZOH-k4), at its full seed count
batch_samplers:
  - {_target_: mppi_torch.samplers.CubicSplineSampler, num_knots: 4}
  - {_target_: mppi_torch.samplers.zoh.ZOHSampler, num_knots: 4}
num_episodes: 10
