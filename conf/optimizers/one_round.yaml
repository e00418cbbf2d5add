# @package _global_
# The optimizers with one sample-and-update round per control step, packed into one lockstep job
batch_optimizers:
  - {_target_: mppi_torch.optimizers.MPPI, params: {}}
  - {_target_: mppi_torch.optimizers.PredictiveSampling, params: {}}
  - {_target_: mppi_torch.optimizers.CEM, params: {elite_fraction: 0.2, std_smoothing: 0.5, std_floor: 0.2, std_ceiling: 2.0}}
  - {_target_: mppi_torch.optimizers.AdaptiveCovariance, params: {covariance: per_joint, learning_rate: null, prior_weight: 0.02}}
