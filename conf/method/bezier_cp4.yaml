# @package _global_
# Bezier-cp4
sampler:
  name: bezier
  num_knots: 4
