# @package _global_
# LinearInterp-w10: the sampler conf/sampler/linear.yaml with K = 10
defaults:
  - override /sampler: linear
sampler:
  num_knots: 10
