# LinearInterp-wK: noise at K waypoints, piecewise-linear reconstruction
_target_: mppi_torch.samplers.LinearInterpSampler
num_knots: 10
