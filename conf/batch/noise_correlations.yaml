# @package _global_
# Temporally correlated knot noise (sampler.noise_correlation, in control steps) packed into one job:
# Normal at three correlation lengths around the four-knot spacing of H = 40 (13 steps), and the
# paper's CubicSpline-k4 with its knots correlated over that spacing. num_episodes seeds each.
batch_samplers:
  - {name: normal, num_knots: null, noise_correlation: 6.5}
  - {name: normal, num_knots: null, noise_correlation: 13}
  - {name: normal, num_knots: null, noise_correlation: 26}
  - {name: cubic, num_knots: 4, noise_correlation: 13}
