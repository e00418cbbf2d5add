# CubicSpline-kK: noise at K knots, cubic spline through them
_target_: mppi_torch.samplers.CubicSplineSampler
num_knots: 4
params:
  boundary: not-a-knot  # end condition: not-a-knot (scipy's default, the reference's), natural, clamped
