# @package _global_
# ZOH-k4: the sampler conf/sampler/zoh.yaml with K = 4
defaults:
  - override /sampler: zoh
sampler:
  num_knots: 4
