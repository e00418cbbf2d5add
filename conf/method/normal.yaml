# @package _global_
# Normal
sampler:
  name: normal
  num_knots: null
