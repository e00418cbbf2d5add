"""What a basis does to iid knot noise: per-step variance, variance matching, polynomial spectrum,
and the factor that correlates knot noise along the horizon. Bases are (H, K), numpy or torch."""

from __future__ import annotations

import math

import numpy as np
import torch

from .bases import check_horizon


def _basis_array(basis: np.ndarray | torch.Tensor) -> np.ndarray:
    """A 2-D float64 numpy copy of an (H, K) basis (numpy or torch, any device)."""
    array = basis.detach().cpu().double().numpy() if isinstance(basis, torch.Tensor) else np.asarray(basis, dtype=np.float64)
    if array.ndim != 2 or array.shape[0] < 1 or array.shape[1] < 1:
        raise ValueError(f"basis must be a non-empty 2-D (H, K) matrix, got shape {array.shape}")
    return array


def per_step_variance_ratio(basis: np.ndarray | torch.Tensor) -> np.ndarray:
    """Var(u_t) / sigma^2 for iid N(0, sigma^2) knot noise: sum_k basis[t, k]^2. Returns (H,).

    All ones for the identity basis (Normal) and 1 at the knots of the interpolating bases
    (linear, cubic). Between knots hat functions (linear) give < 1, as they average independent
    knots; cubic splines go either side of 1 (their overshoot); Bernstein (Bezier) dips inside.
    """
    return np.sum(np.square(_basis_array(basis)), axis=1)


def variance_matching_scale(basis: np.ndarray | torch.Tensor) -> float:
    """Factor on the knot sigma that gives the Normal sampler's per-step variance on average.

    sqrt(H / sum_{t,k} basis[t, k]^2) for an (H, K) basis: with knot sigma multiplied by it, the
    per-step control variance averaged over the horizon, mean_t Var(u_t), equals sigma^2. It
    matches the horizon average, not every step: the ratio still varies along the horizon (see
    per_step_variance_ratio), and clipping to the actuator limits is not accounted for.
    """
    array = _basis_array(basis)
    total = float(np.sum(np.square(array)))
    if not total > 0:
        raise ValueError(f"basis has zero energy (sum of squares {total}); no scale matches its variance")
    return math.sqrt(array.shape[0] / total)


def discrete_orthonormal_polynomials(horizon: int) -> np.ndarray:
    """(H, H) matrix whose column d is the degree-d polynomial on t = 0..H-1, orthonormal on that grid.

    Built by Arnoldi (each column is t times the previous one, orthogonalised twice against all
    before it) rather than by QR of a Vandermonde matrix, whose condition number grows
    exponentially with the degree and loses the high degrees of a 40-step horizon to rounding.
    """
    check_horizon(horizon)
    x = np.linspace(-1.0, 1.0, horizon) if horizon > 1 else np.zeros(1)
    columns = np.zeros((horizon, horizon))
    columns[:, 0] = 1.0 / math.sqrt(horizon)
    for degree in range(1, horizon):
        q = x * columns[:, degree - 1]
        for _ in range(2):
            q -= columns[:, :degree] @ (columns[:, :degree].T @ q)
        columns[:, degree] = q / np.linalg.norm(q)
    return columns


def polynomial_noise_spectrum(basis: np.ndarray | torch.Tensor) -> np.ndarray:
    """Variance / sigma^2 of each polynomial degree in the noise a basis draws. Returns (H,).

    For iid N(0, sigma^2) knot noise the control noise ``basis @ eps`` has covariance
    sigma^2 basis basis^T; entry d is its variance along the degree-d discrete orthonormal
    polynomial (``discrete_orthonormal_polynomials``). The entries sum to
    ``per_step_variance_ratio(basis).sum()``. Two bases with the same per-step variance can
    explore very different shapes: with K = 4, H = 40 the cubic spline and Bezier span the same
    cubics, but the spline puts 18 % of its noise in the cubic term and Bezier 1.7 %. Normal
    (identity basis) gives all ones.
    """
    array = _basis_array(basis)
    polynomials = discrete_orthonormal_polynomials(array.shape[0])
    return np.sum(np.square(polynomials.T @ array), axis=1)


def knot_noise_factor(knot_times: np.ndarray, correlation_steps: float) -> np.ndarray:
    """(K, K) matrix L with L L^T = C, C_ij = exp(-((t_i - t_j) / ell)^2 / 2), ell = correlation_steps.

    Knot noise ``L @ eps`` (eps iid N(0, 1)) keeps every knot's variance at 1 (C has a unit
    diagonal) and correlates knots ``ell`` control steps apart by exp(-1/2); ell = 0 gives the
    identity (independent knots, the paper's sampling). For the Normal sampler (a knot per step)
    this is temporally correlated per-step noise. The factor comes from C's eigendecomposition,
    not Cholesky, because C is numerically singular once ell spans several knot spacings.
    """
    times = np.asarray(knot_times, dtype=np.float64)
    if not (math.isfinite(correlation_steps) and correlation_steps >= 0):
        raise ValueError(f"noise correlation length must be finite and >= 0 control steps, got {correlation_steps}")
    if correlation_steps == 0:
        return np.eye(times.shape[0])
    lag = (times[:, None] - times[None, :]) / correlation_steps
    values, vectors = np.linalg.eigh(np.exp(-0.5 * lag**2))
    factor = vectors * np.sqrt(np.clip(values, 0.0, None))
    # the clipped round-off moves the diagonal off 1 by ~1e-16; rescale the rows so it is exact
    return factor / np.linalg.norm(factor, axis=1, keepdims=True)


