# @package _global_
# CubicSpline-k4: the sampler conf/sampler/cubic.yaml with K = 4
defaults:
  - override /sampler: cubic
sampler:
  num_knots: 4
