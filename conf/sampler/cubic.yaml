# CubicSpline-kK: noise at K knots, cubic spline through them
name: cubic
num_knots: 4
boundary: not-a-knot
