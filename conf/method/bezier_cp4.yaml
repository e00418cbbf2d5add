# @package _global_
# Bezier-cp4: the sampler conf/sampler/bezier.yaml with K = 4
defaults:
  - override /sampler: bezier
sampler:
  num_knots: 4
