# MPPI, the paper's update (the default): importance-weighted mean of the samples. Its temperature
# lambda and weighting (softmax on raw costs, or minmax on costs rescaled to [0, 1], the reference
# code's) are recorded in the rows' lambda and weighting columns; mppi.temperature / mppi.weighting
# are their old, deprecated names
_target_: mppi_torch.optimizers.MPPI
params:
  temperature: 0.1
  weighting: minmax
