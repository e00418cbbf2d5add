# MPPI, the paper's update (the default): importance-weighted mean of the samples; its temperature
# and weighting are mppi.temperature / mppi.weighting
_target_: mppi_torch.optimizers.MPPI
params: {}
