# Bezier-cpK: noise at K control points, Bernstein reconstruction
name: bezier
num_knots: 4
