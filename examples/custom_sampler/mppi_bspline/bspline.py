"""BSpline-kK: K control points, a clamped uniform B-spline of degree p (cubic by default).

Unlike a Bezier curve (one polynomial of degree K-1 over the whole horizon), each control point
of a B-spline moves only the p+1 spans it supports, so K can grow without the curve stiffening.
Clamped: the curve starts at the first control point and ends at the last.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from mppi_torch.samplers import Sampler


def bspline_basis(num_control_points: int, horizon: int, degree: int = 3) -> np.ndarray:
    """(H, K) clamped uniform B-spline basis at tau = t / (H-1), t = 0..H-1 (Cox-de Boor), float64."""
    if not 1 <= degree < num_control_points:
        raise ValueError(f"degree={degree} must satisfy 1 <= degree < K={num_control_points}")
    interior = np.linspace(0.0, 1.0, num_control_points - degree + 1)[1:-1]
    knots = np.concatenate([np.zeros(degree + 1), interior, np.ones(degree + 1)])
    tau = np.arange(horizon, dtype=np.float64) / max(horizon - 1, 1)
    # degree 0: the indicator of each knot span; tau = 1 belongs to the last non-empty span
    basis = np.zeros((horizon, knots.shape[0] - 1))
    for i in range(knots.shape[0] - 1):
        basis[:, i] = (knots[i] <= tau) & (tau < knots[i + 1])
    basis[tau == 1.0, num_control_points - 1] = 1.0
    for p in range(1, degree + 1):
        raised = np.zeros((horizon, knots.shape[0] - 1 - p))
        for i in range(raised.shape[1]):
            left, right = knots[i + p] - knots[i], knots[i + p + 1] - knots[i + 1]
            if left > 0:
                raised[:, i] += (tau - knots[i]) / left * basis[:, i]
            if right > 0:
                raised[:, i] += (knots[i + p + 1] - tau) / right * basis[:, i + 1]
        basis = raised
    return basis


class BSplineSampler(Sampler):
    """Gaussian noise at K control points read off the nominal, clamped uniform B-spline of
    ``degree`` through them (K >= degree + 1)."""

    name = "bspline"
    label_format = "BSpline-k{K}"
    param_names = ("degree",)

    def __init__(self, horizon: int, num_knots: int, sigma: Sequence[float], u_min: Sequence[float],
                 u_max: Sequence[float], degree: int = 3, **common) -> None:
        self.degree = int(degree)  # read by build_basis, which the base constructor calls
        super().__init__(horizon, num_knots, sigma, u_min, u_max, **common)

    def build_basis(self, knot_index: np.ndarray, horizon: int) -> np.ndarray:
        return bspline_basis(knot_index.shape[0], horizon, self.degree)
