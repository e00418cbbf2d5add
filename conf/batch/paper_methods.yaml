# @package _global_
# The paper's five methods packed into one job (one controller group each), num_episodes seeds each.
batch_samplers:
  - {name: normal, num_knots: null}
  - {name: cubic, num_knots: 4}
  - {name: cubic, num_knots: 8}
  - {name: bezier, num_knots: 4}
  - {name: linear, num_knots: 10}
