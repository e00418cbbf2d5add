# @package _global_
# CubicSpline-k8: the sampler conf/sampler/cubic.yaml with K = 8
defaults:
  - override /sampler: cubic
sampler:
  num_knots: 8
