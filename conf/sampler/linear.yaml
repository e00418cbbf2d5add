# LinearInterp-wK: noise at K waypoints, piecewise-linear reconstruction
name: linear
num_knots: 10
