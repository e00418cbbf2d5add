# Normal: independent Gaussian noise at every one of the H steps
_target_: mppi_torch.samplers.NormalSampler
num_knots: null
