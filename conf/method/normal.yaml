# @package _global_
# Normal: the sampler conf/sampler/normal.yaml (a knot at every step)
defaults:
  - override /sampler: normal
