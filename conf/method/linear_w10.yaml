# @package _global_
# LinearInterp-w10
sampler:
  name: linear
  num_knots: 10
