# @package _global_
# The optimizer study's other samplers (Normal, CubicSpline-k8, Bezier-cp4, LinearInterp-w10), at fewer seeds
batch_samplers:
  - {_target_: mppi_torch.samplers.NormalSampler, num_knots: null}
  - {_target_: mppi_torch.samplers.CubicSplineSampler, num_knots: 8}
  - {_target_: mppi_torch.samplers.BezierSampler, num_knots: 4}
  - {_target_: mppi_torch.samplers.LinearInterpSampler, num_knots: 10}
num_episodes: 3
