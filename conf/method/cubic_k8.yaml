# @package _global_
# CubicSpline-k8
sampler:
  name: cubic
  num_knots: 8
