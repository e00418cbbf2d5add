"""The paper's four sampling strategies as leaf classes of `Sampler`.

- Normal: K = H, identity basis (independent Gaussian noise per step; the matmul is skipped);
- CubicSpline-kK: column j is the cubic spline through the unit vector e_j at the knot times;
- Bezier-cpK: Bernstein basis B_i^{K-1}(t / (H-1));
- LinearInterp-wK: piecewise-linear hat functions at the knot indices.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import torch

from .bases import SPLINE_BOUNDARY_CONDITIONS, bezier_basis, check_horizon, cubic_spline_basis, linear_interp_basis
from .base import Sampler


class NormalSampler(Sampler):
    """Independent Gaussian noise at every step (K = H, identity basis); num_knots is ignored."""

    name = "normal"
    label_format = "Normal"
    one_knot_per_step = True

    def __init__(
        self,
        horizon: int,
        sigma: Sequence[float],
        u_min: Sequence[float],
        u_max: Sequence[float],
        noise_correlation: float = 0.0,
        hold_first_knot: bool = False,
        num_knots: int | None = None,
    ) -> None:
        check_horizon(horizon)
        super().__init__(horizon, horizon, sigma, u_min, u_max, noise_correlation, hold_first_knot)

    def knot_steps(self, horizon: int, num_knots: int) -> np.ndarray:
        return np.arange(horizon)

    def build_basis(self, knot_index: np.ndarray, horizon: int) -> np.ndarray:
        return np.eye(horizon)

    def interpolate(self, knots: torch.Tensor) -> torch.Tensor:
        return knots  # identity basis: skip the matmul

    def knots_of(self, trajectory: torch.Tensor) -> torch.Tensor:
        return trajectory

    def fit_knots(self, trajectory: torch.Tensor) -> torch.Tensor:
        return trajectory


class CubicSplineSampler(Sampler):
    """Gaussian noise at K knots, full trajectory by a cubic spline through them (``boundary``: the
    end condition, one of SPLINE_BOUNDARY_CONDITIONS; the reference code uses 'not-a-knot')."""

    name = "cubic"
    label_format = "CubicSpline-k{K}"
    param_names = ("boundary",)

    def __init__(
        self,
        horizon: int,
        num_knots: int,
        sigma: Sequence[float],
        u_min: Sequence[float],
        u_max: Sequence[float],
        boundary: str = "not-a-knot",
        noise_correlation: float = 0.0,
        hold_first_knot: bool = False,
    ) -> None:
        if boundary not in SPLINE_BOUNDARY_CONDITIONS:
            raise ValueError(f"unknown spline boundary condition {boundary!r}; choose one of {SPLINE_BOUNDARY_CONDITIONS}")
        self.boundary = boundary  # read by build_basis, which the base constructor calls
        super().__init__(horizon, num_knots, sigma, u_min, u_max, noise_correlation, hold_first_knot)

    def build_basis(self, knot_index: np.ndarray, horizon: int) -> np.ndarray:
        return cubic_spline_basis(knot_index, np.arange(horizon), self.boundary)


class BezierSampler(Sampler):
    """Gaussian noise at K control points read off the nominal, Bernstein-basis reconstruction.

    The curve only passes through its first and last control points, so in trajectory mode the
    nominal is not reproduced by its own control points: that is the paper's method, kept as is
    (`perturb`, MPPIConfig.sample_around='nominal', adds the noise to the nominal itself instead).
    """

    name = "bezier"
    label_format = "Bezier-cp{K}"

    def build_basis(self, knot_index: np.ndarray, horizon: int) -> np.ndarray:
        return bezier_basis(knot_index.shape[0], horizon)


class LinearInterpSampler(Sampler):
    """Gaussian noise at K waypoints (rounded uniform steps), piecewise-linear reconstruction."""

    name = "linear"
    label_format = "LinearInterp-w{K}"

    def build_basis(self, knot_index: np.ndarray, horizon: int) -> np.ndarray:
        return linear_interp_basis(knot_index, np.arange(horizon))
