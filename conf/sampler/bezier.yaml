# Bezier-cpK: noise at K control points, Bernstein reconstruction
_target_: mppi_torch.samplers.BezierSampler
num_knots: 4
