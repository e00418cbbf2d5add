# @package _global_
# The paper's five methods packed into one job (one controller group each), num_episodes seeds each.
batch_samplers:
  - {_target_: mppi_torch.samplers.NormalSampler, num_knots: null}
  - {_target_: mppi_torch.samplers.CubicSplineSampler, num_knots: 4}
  - {_target_: mppi_torch.samplers.CubicSplineSampler, num_knots: 8}
  - {_target_: mppi_torch.samplers.BezierSampler, num_knots: 4}
  - {_target_: mppi_torch.samplers.LinearInterpSampler, num_knots: 10}
