# @package _global_
# The real-time study's samplers (CubicSpline-k4, CubicSpline-k8, Bezier-cp4), 3 seeds each
batch_samplers:
  - {_target_: mppi_torch.samplers.CubicSplineSampler, num_knots: 4}
  - {_target_: mppi_torch.samplers.CubicSplineSampler, num_knots: 8}
  - {_target_: mppi_torch.samplers.BezierSampler, num_knots: 4}
num_episodes: 3
