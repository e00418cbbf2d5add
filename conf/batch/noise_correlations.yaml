# @package _global_
# Temporally correlated knot noise (sampler.noise_correlation, in control steps) packed into one job:
# Normal at the three correlation lengths that succeeded on the CPU (docs/results/normal_correlation:
# 3.25-13 steps; 1.5 and 26 failed), and the paper's CubicSpline-k4 with its knots correlated over their
# spacing (13 steps at H = 40). num_episodes seeds each.
batch_samplers:
  - {_target_: mppi_torch.samplers.NormalSampler, num_knots: null, noise_correlation: 3.25}
  - {_target_: mppi_torch.samplers.NormalSampler, num_knots: null, noise_correlation: 6.5}
  - {_target_: mppi_torch.samplers.NormalSampler, num_knots: null, noise_correlation: 13}
  - {_target_: mppi_torch.samplers.CubicSplineSampler, num_knots: 4, noise_correlation: 13}
