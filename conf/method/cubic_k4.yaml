# @package _global_
# CubicSpline-k4
sampler:
  name: cubic
  num_knots: 4
