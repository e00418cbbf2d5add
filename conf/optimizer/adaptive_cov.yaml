# Rank-mu (CMA-ES style) adaptation of the knot noise covariance, learned online across control steps
_target_: mppi_torch.optimizers.AdaptiveCovariance
params:
  covariance: per_joint   # per_joint: a K x K matrix per joint; full: one Km x Km matrix
  learning_rate: null     # null: CMA-ES's default rank-mu rate for the dimension
  prior_weight: 0.02      # pull toward the initial covariance, so it cannot collapse
