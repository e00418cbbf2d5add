# BSpline-kK: noise at K control points, clamped uniform B-spline of the given degree through them
_target_: mppi_bspline.BSplineSampler
num_knots: 6
params:
  degree: 3
