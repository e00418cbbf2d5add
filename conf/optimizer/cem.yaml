# The cross-entropy method: the elites' mean is the nominal, their spread per knot and joint (relative
# to the task's sigma, smoothed and bounded) the next control step's sampling spread
_target_: mppi_torch.optimizers.CEM
params:
  elite_fraction: 0.2   # of the N samples (6 of 30)
  std_smoothing: 0.5    # weight of the old spread in the refit
  std_floor: 1.0        # relative spread bounds (1 = the task's sigma); at 1.0 CEM walks, at 0.2 the
                        # spread collapses on flat ground (0/10 walks; docs/results/optimizers/)
  std_ceiling: 2.0
