# Predictive sampling: N - 1 samples around the nominal plus the nominal itself; the best one wins
_target_: mppi_torch.optimizers.PredictiveSampling
params: {}
