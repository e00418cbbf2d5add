# ZOH-kK: noise at K knots, each held constant over its H/K steps (hydrax's zero-order hold)
_target_: mppi_torch.samplers.zoh.ZOHSampler
num_knots: 4
