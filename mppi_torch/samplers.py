"""Sampling strategies for MPPI as linear maps from knot values to control trajectories.

With the knot times fixed, every strategy of the study is a linear map from K knot values to H
controls, ``u = basis @ knots`` with ``basis`` an (H, K) matrix:

- Normal: K = H, basis = I (independent Gaussian noise per step; the matmul is skipped);
- CubicSpline-kK: column j is the cubic spline through the unit vector e_j at the knot times;
- Bezier-cpK: Bernstein basis B_i^{K-1}(t / (H-1));
- LinearInterp-wK: piecewise-linear hat functions at the knot indices.

Knot indices are ``round(linspace(0, H-1, K))`` for every strategy: the nominal trajectory is read
at those steps (paper, section III) and the spline / hat bases are built on the same integer
times, as the reference implementation does. For H=40, K=4 the knots are exactly 0, 13, 26, 39.

Shapes: B controllers, N samples, H horizon steps, K knots, m action dimensions.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import torch
from torch import nn

SAMPLER_NAMES = ("normal", "cubic", "bezier", "linear")
SPLINE_BOUNDARY_CONDITIONS = ("not-a-knot", "natural", "clamped")
NOISE_SCALE_MODES = ("paper", "matched")  # knot sigma as configured / variance-matched to Normal


def knot_indices(horizon: int, num_knots: int) -> np.ndarray:
    """Integer knot steps uniform over [0, H-1], both ends included. Returns (K,) int64."""
    return np.rint(np.linspace(0.0, horizon - 1, num_knots)).astype(np.int64)


def cubic_spline_basis(knot_times: np.ndarray, eval_times: np.ndarray, boundary: str = "not-a-knot") -> np.ndarray:
    """(T, K) matrix mapping K knot values to the cubic spline evaluated at T times (float64).

    Column j is the spline through e_j. The slopes at the knots are linear in the knot values,
    ``s = S @ y``; the spline between knots is then the cubic Hermite interpolant of (y, s).
    Boundary conditions follow scipy.interpolate.CubicSpline, including its special cases:
    two knots with not-a-knot give a line, three knots with not-a-knot give the interpolating parabola.
    """
    if boundary not in SPLINE_BOUNDARY_CONDITIONS:
        raise ValueError(f"unknown spline boundary condition {boundary!r}; choose one of {SPLINE_BOUNDARY_CONDITIONS}")
    x = np.asarray(knot_times, dtype=np.float64)
    t = np.asarray(eval_times, dtype=np.float64)
    num_knots = x.shape[0]
    if num_knots < 2 or np.any(np.diff(x) <= 0):
        raise ValueError(f"cubic spline needs >= 2 strictly increasing knot times, got {x.tolist()}")
    h = np.diff(x)
    eye = np.eye(num_knots)
    # secant slopes d_i = (y_{i+1} - y_i) / h_i as a (K-1, K) linear map of y
    d = (eye[1:] - eye[:-1]) / h[:, None]

    if num_knots == 2 and boundary == "not-a-knot":
        slopes = np.vstack([d[0], d[0]])
    elif num_knots == 3 and boundary == "not-a-knot":
        # the not-a-knot cubic through three points degenerates to the parabola through them
        c2 = (d[1] - d[0]) / (x[2] - x[0])
        slopes = np.vstack([d[0] - c2 * h[0], d[0] + c2 * h[0], d[1] + c2 * h[1]])
    else:
        lhs = np.zeros((num_knots, num_knots))
        rhs = np.zeros((num_knots, num_knots))
        for i in range(1, num_knots - 1):
            lhs[i, i - 1] = h[i]
            lhs[i, i] = 2.0 * (h[i - 1] + h[i])
            lhs[i, i + 1] = h[i - 1]
            rhs[i] = 3.0 * (h[i] * d[i - 1] + h[i - 1] * d[i])
        if boundary == "not-a-knot":
            lhs[0, 0], lhs[0, 1] = h[1], h[0] + h[1]
            rhs[0] = ((h[0] + 2.0 * (h[0] + h[1])) * h[1] * d[0] + h[0] ** 2 * d[1]) / (h[0] + h[1])
            lhs[-1, -2], lhs[-1, -1] = h[-1] + h[-2], h[-2]
            rhs[-1] = (h[-1] ** 2 * d[-2] + (2.0 * (h[-2] + h[-1]) + h[-1]) * h[-2] * d[-1]) / (h[-2] + h[-1])
        elif boundary == "natural":
            lhs[0, 0], lhs[0, 1] = 2.0, 1.0
            rhs[0] = 3.0 * d[0]
            lhs[-1, -2], lhs[-1, -1] = 1.0, 2.0
            rhs[-1] = 3.0 * d[-1]
        else:  # clamped: zero slope at both ends
            lhs[0, 0] = 1.0
            lhs[-1, -1] = 1.0
        slopes = np.linalg.solve(lhs, rhs)

    segment = np.clip(np.searchsorted(x, t, side="right") - 1, 0, num_knots - 2)
    width = h[segment]
    s = (t - x[segment]) / width
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    rows = np.arange(t.shape[0])
    basis = np.zeros((t.shape[0], num_knots))
    basis[rows, segment] += h00
    basis[rows, segment + 1] += h01
    basis += (h10 * width)[:, None] * slopes[segment] + (h11 * width)[:, None] * slopes[segment + 1]
    return basis


def bezier_basis(num_control_points: int, horizon: int) -> np.ndarray:
    """(H, K) Bernstein basis B_i^{K-1}(t / (H-1)) for t = 0..H-1 (float64)."""
    degree = num_control_points - 1
    tau = np.arange(horizon, dtype=np.float64) / max(horizon - 1, 1)
    columns = [math.comb(degree, i) * tau**i * (1.0 - tau) ** (degree - i) for i in range(num_control_points)]
    return np.stack(columns, axis=1)


def linear_interp_basis(knot_times: np.ndarray, eval_times: np.ndarray) -> np.ndarray:
    """(T, K) hat-function basis of piecewise-linear interpolation (float64), as numpy.interp."""
    x = np.asarray(knot_times, dtype=np.float64)
    eye = np.eye(x.shape[0])
    return np.stack([np.interp(eval_times, x, eye[j]) for j in range(x.shape[0])], axis=1)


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
    _check_horizon(horizon)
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


@dataclass
class SampleBatch:
    """One iteration's samples.

    controls: (B, N, H, m) clipped control trajectories fed to the rollouts.
    knots: (B, N, K, m) perturbed knot values (before interpolation and clipping).
    noise: (B, N, K, m) the Gaussian perturbations, already scaled by sigma.
    """

    controls: torch.Tensor
    knots: torch.Tensor
    noise: torch.Tensor


class Sampler(nn.Module):
    """Base class: a fixed (H, K) basis, the knot steps, per-joint noise scale and actuator limits.

    Buffers (move with ``.to(device, dtype)``): ``basis`` (H, K), ``knot_index`` (K,) long,
    ``basis_pinv`` (K, H), ``sigma`` (m,), ``u_min`` (m,), ``u_max`` (m,), ``noise_factor`` (K, K):
    the knot noise is ``noise_factor @ eps`` (identity unless ``noise_correlation`` > 0 control
    steps, see `knot_noise_factor`).

    hold_first_knot: the first knot gets no noise (row 0 of ``noise_factor`` is zero), so every
    sample starts at the nominal's step 0 -- all four bases pass through their first knot. A
    delay-aware planner samples the steps after the actions already sent this way, from the last
    one sent on (`MPPIController`, delay_sampling 'after_sent').
    """

    name: str = "sampler"

    def __init__(
        self,
        basis: np.ndarray,
        knot_index: np.ndarray,
        sigma: Sequence[float],
        u_min: Sequence[float],
        u_max: Sequence[float],
        noise_correlation: float = 0.0,
        hold_first_knot: bool = False,
    ) -> None:
        super().__init__()
        sigma_t = torch.as_tensor(np.asarray(sigma, dtype=np.float64))
        u_min_t = torch.as_tensor(np.asarray(u_min, dtype=np.float64))
        u_max_t = torch.as_tensor(np.asarray(u_max, dtype=np.float64))
        if sigma_t.ndim != 1 or sigma_t.shape != u_min_t.shape or sigma_t.shape != u_max_t.shape:
            raise ValueError(
                f"sigma, u_min and u_max must be 1-D of one length m; got shapes "
                f"{tuple(sigma_t.shape)}, {tuple(u_min_t.shape)}, {tuple(u_max_t.shape)}"
            )
        if torch.any(sigma_t < 0) or not torch.all(torch.isfinite(sigma_t)):
            raise ValueError(f"noise sigma must be finite and >= 0, got {sigma_t.tolist()}")
        if torch.any(u_min_t > u_max_t):
            raise ValueError(f"u_min must be <= u_max elementwise, got u_min={u_min_t.tolist()} u_max={u_max_t.tolist()}")
        self.register_buffer("basis", torch.as_tensor(basis, dtype=torch.float64))
        self.register_buffer("knot_index", torch.as_tensor(knot_index, dtype=torch.long))
        # float64 pseudo-inverse: the bases are full column rank (K <= H distinct knot steps)
        self.register_buffer("basis_pinv", torch.linalg.pinv(self.basis))
        self.register_buffer("sigma", sigma_t)
        self.register_buffer("u_min", u_min_t)
        self.register_buffer("u_max", u_max_t)
        self.noise_correlation = float(noise_correlation)
        self.hold_first_knot = bool(hold_first_knot)
        factor = knot_noise_factor(knot_index, self.noise_correlation)
        if self.hold_first_knot:
            factor[0] = 0.0
        self.register_buffer("noise_factor", torch.as_tensor(factor))

    @property
    def horizon(self) -> int:
        return int(self.basis.shape[0])

    @property
    def num_knots(self) -> int:
        return int(self.basis.shape[1])

    @property
    def action_dim(self) -> int:
        return int(self.sigma.shape[0])

    @property
    def label(self) -> str:
        """Method name as the paper writes it, e.g. 'CubicSpline-k4'."""
        return self.name

    @property
    def noise_basis(self) -> torch.Tensor:
        """(H, K) map from iid unit knot noise to control noise, ``basis @ noise_factor``.

        What `per_step_variance_ratio`, `variance_matching_scale` and `polynomial_noise_spectrum`
        should be given for this sampler's noise; it is ``basis`` when knots are independent.
        """
        return self.basis @ self.noise_factor

    def noise_scale_for(self, mode: str) -> float:
        """Multiplier on the knot sigma for a noise mode in NOISE_SCALE_MODES.

        'paper': 1.0, the sigma as configured (the paper's comparison); 'matched': the
        variance_matching_scale of the basis, so the horizon-averaged per-step control variance
        equals that of the Normal sampler with the same sigma (exactly 1 for Normal).
        """
        if mode == "paper":
            return 1.0
        if mode == "matched":
            # a held first step has no noise to match: the average runs over the steps that have
            return variance_matching_scale(self.noise_basis[1:] if self.hold_first_knot else self.noise_basis)
        raise ValueError(f"unknown noise scale mode {mode!r}; choose one of {NOISE_SCALE_MODES}")

    def knots_of(self, trajectory: torch.Tensor) -> torch.Tensor:
        """Nominal knot values read off a trajectory: (..., H, m) -> (..., K, m)."""
        return trajectory.index_select(-2, self.knot_index)

    def fit_knots(self, trajectory: torch.Tensor) -> torch.Tensor:
        """Least-squares knots of a trajectory, argmin_P |basis @ P - u|: (..., H, m) -> (..., K, m).

        Exact for trajectories the basis can represent; unlike `knots_of` it also recovers Bezier
        control points (which the curve does not pass through).
        """
        fit = self.basis_pinv.to(trajectory.dtype)
        return torch.einsum("kh,...hm->...km", fit, trajectory)

    def interpolate(self, knots: torch.Tensor) -> torch.Tensor:
        """Knot values to the full (unclipped) trajectory: (..., K, m) -> (..., H, m)."""
        basis = self.basis.to(knots.dtype)
        return torch.einsum("hk,...km->...hm", basis, knots)

    def clip(self, controls: torch.Tensor) -> torch.Tensor:
        """Element-wise actuator limits on (..., m)."""
        return torch.clamp(controls, self.u_min.to(controls.dtype), self.u_max.to(controls.dtype))

    def sample(
        self,
        nominal_knots: torch.Tensor,
        num_samples: int,
        generator: torch.Generator | Sequence[torch.Generator] | None = None,
        sigma: torch.Tensor | None = None,
    ) -> SampleBatch:
        """Perturb nominal knots and map them to clipped trajectories.

        nominal_knots: (B, K, m) on the device/dtype the samples will have.
        sigma: optional (m,) or (B, m) per-joint noise scale replacing the module's ``sigma``
            (the tasks switch it with the gait). Its shape is checked, its values are not (that
            would wait for the GPU every call); a negative scale draws the same Gaussian noise.
        generator: a ``torch.Generator`` on the nominal's device, or one per controller (B of
            them); seeds the noise explicitly.
        Returns controls (B, N, H, m), knots and noise (B, N, K, m).
        """
        if nominal_knots.ndim != 3 or nominal_knots.shape[1:] != (self.num_knots, self.action_dim):
            raise ValueError(
                f"nominal knots must have shape (B, {self.num_knots}, {self.action_dim}), got {tuple(nominal_knots.shape)}"
            )
        noise = self.draw_noise(nominal_knots, num_samples, generator, sigma)
        knots = nominal_knots.unsqueeze(1) + noise
        controls = self.clip(self.interpolate(knots))
        return SampleBatch(controls=controls, knots=knots, noise=noise)

    def perturb(
        self,
        trajectory: torch.Tensor,
        num_samples: int,
        generator: torch.Generator | Sequence[torch.Generator] | None = None,
        sigma: torch.Tensor | None = None,
    ) -> SampleBatch:
        """Add the interpolated knot noise to a trajectory itself: (B, H, m) -> controls (B, N, H, m).

        controls = clip(trajectory + basis @ noise), with the same noise `sample` draws from the
        same generator. `sample(knots_of(trajectory))` is instead the curve through the knots read
        off the trajectory plus that noise: the same for Normal, and for the interpolating bases
        wherever the trajectory is their interpolant, but for Bezier (whose curve misses its inner
        control points) a smoothed, shrunk copy of the trajectory (MPPIConfig.sample_around).
        ``knots`` are knots_of(trajectory) + noise, ``noise`` is (B, N, K, m); sigma and generator
        as for `sample`.
        """
        if trajectory.ndim != 3 or trajectory.shape[1:] != (self.horizon, self.action_dim):
            raise ValueError(
                f"the trajectory must have shape (B, {self.horizon}, {self.action_dim}), got {tuple(trajectory.shape)}"
            )
        noise = self.draw_noise(trajectory, num_samples, generator, sigma)
        controls = self.clip(trajectory.unsqueeze(1) + self.interpolate(noise))
        return SampleBatch(controls=controls, knots=self.knots_of(trajectory).unsqueeze(1) + noise, noise=noise)

    def draw_noise(
        self,
        like_tensor: torch.Tensor,
        num_samples: int,
        generator: torch.Generator | Sequence[torch.Generator] | None,
        sigma: torch.Tensor | None,
    ) -> torch.Tensor:
        """The scaled (and, with noise_correlation, correlated) knot noise (B, N, K, m) for the B rows
        of like_tensor (B, ...), on its device and dtype."""
        batch = like_tensor.shape[0]
        if num_samples < 1:
            raise ValueError(f"num_samples must be >= 1, got {num_samples}")
        scale = self.sigma if sigma is None else torch.as_tensor(sigma)
        if scale.shape not in ((self.action_dim,), (batch, self.action_dim)):
            raise ValueError(f"sigma must be (m,) = ({self.action_dim},) or (B, m) = ({batch}, {self.action_dim}); "
                             f"got {tuple(scale.shape)}")
        scale = scale.to(device=like_tensor.device, dtype=like_tensor.dtype)
        scale = scale.reshape(-1, 1, 1, self.action_dim) if scale.ndim == 2 else scale
        shape = (num_samples, self.num_knots, self.action_dim)
        like = dict(device=like_tensor.device, dtype=like_tensor.dtype)
        if isinstance(generator, (list, tuple)):
            # one stream per controller, so a batched episode draws exactly what it would alone
            if len(generator) != batch:
                raise ValueError(f"got {len(generator)} generators for B={batch} controllers")
            eps = torch.stack([torch.randn(shape, generator=g, **like) for g in generator])
        else:
            eps = torch.randn((batch,) + shape, generator=generator, **like)
        if self.noise_correlation > 0:
            eps = torch.einsum("kj,...jm->...km", self.noise_factor.to(eps.dtype), eps)
        if self.hold_first_knot:  # what noise_factor's zero row 0 gives, without a (K, K) matmul
            eps[..., 0, :] = 0.0
        return eps * scale

    def forward(self, *args, **kwargs) -> SampleBatch:
        """Calling the module is ``sample`` (a subclass's too): ``sampler(nominal_knots, N)``."""
        return self.sample(*args, **kwargs)

    def with_horizon(self, horizon: int, hold_first_knot: bool = False) -> "Sampler":
        """The same strategy (K, boundary, noise correlation, sigma, limits) over another horizon,
        on this sampler's device and dtype; for the strategies of `make_sampler` (ValueError otherwise)."""
        if self.name not in SAMPLER_NAMES:
            raise ValueError(f"{type(self).__name__} (name {self.name!r}) cannot be rebuilt for another horizon; "
                             f"with_horizon knows the strategies {SAMPLER_NAMES}")
        rebuilt = make_sampler(
            self.name, horizon, self.sigma.tolist(), self.u_min.tolist(), self.u_max.tolist(),
            num_knots=None if self.name == "normal" else self.num_knots, boundary=getattr(self, "boundary", "not-a-knot"),
            noise_correlation=self.noise_correlation, hold_first_knot=hold_first_knot,
        )
        return rebuilt.to(device=self.sigma.device, dtype=self.sigma.dtype)

    def extra_repr(self) -> str:
        correlation = f", noise_correlation={self.noise_correlation:g}" if self.noise_correlation > 0 else ""
        held = ", hold_first_knot=True" if self.hold_first_knot else ""
        return f"H={self.horizon}, K={self.num_knots}, m={self.action_dim}{correlation}{held}"


class NormalSampler(Sampler):
    """Independent Gaussian noise at every step (K = H, identity basis)."""

    name = "normal"

    def __init__(
        self,
        horizon: int,
        sigma: Sequence[float],
        u_min: Sequence[float],
        u_max: Sequence[float],
        noise_correlation: float = 0.0,
        hold_first_knot: bool = False,
    ) -> None:
        _check_horizon(horizon)
        super().__init__(np.eye(horizon), np.arange(horizon), sigma, u_min, u_max, noise_correlation, hold_first_knot)

    @property
    def label(self) -> str:
        return "Normal"

    def interpolate(self, knots: torch.Tensor) -> torch.Tensor:
        return knots  # identity basis: skip the matmul

    def knots_of(self, trajectory: torch.Tensor) -> torch.Tensor:
        return trajectory

    def fit_knots(self, trajectory: torch.Tensor) -> torch.Tensor:
        return trajectory


class CubicSplineSampler(Sampler):
    """Gaussian noise at K knots, full trajectory by a cubic spline through them."""

    name = "cubic"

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
        _check_knots(horizon, num_knots, "num_knots")
        index = knot_indices(horizon, num_knots)
        basis = cubic_spline_basis(index, np.arange(horizon), boundary)
        super().__init__(basis, index, sigma, u_min, u_max, noise_correlation, hold_first_knot)
        self.boundary = boundary

    @property
    def label(self) -> str:
        return f"CubicSpline-k{self.num_knots}"


class BezierSampler(Sampler):
    """Gaussian noise at K control points read off the nominal, Bernstein-basis reconstruction.

    The curve only passes through its first and last control points, so in trajectory mode the
    nominal is not reproduced by its own control points: that is the paper's method, kept as is
    (`perturb`, MPPIConfig.sample_around='nominal', adds the noise to the nominal itself instead).
    """

    name = "bezier"

    def __init__(
        self,
        horizon: int,
        num_control_points: int,
        sigma: Sequence[float],
        u_min: Sequence[float],
        u_max: Sequence[float],
        noise_correlation: float = 0.0,
        hold_first_knot: bool = False,
    ) -> None:
        _check_knots(horizon, num_control_points, "num_control_points")
        index = knot_indices(horizon, num_control_points)
        super().__init__(bezier_basis(num_control_points, horizon), index, sigma, u_min, u_max, noise_correlation, hold_first_knot)

    @property
    def label(self) -> str:
        return f"Bezier-cp{self.num_knots}"


class LinearInterpSampler(Sampler):
    """Gaussian noise at K waypoints (rounded uniform steps), piecewise-linear reconstruction."""

    name = "linear"

    def __init__(
        self,
        horizon: int,
        num_waypoints: int,
        sigma: Sequence[float],
        u_min: Sequence[float],
        u_max: Sequence[float],
        noise_correlation: float = 0.0,
        hold_first_knot: bool = False,
    ) -> None:
        _check_knots(horizon, num_waypoints, "num_waypoints")
        index = knot_indices(horizon, num_waypoints)
        super().__init__(linear_interp_basis(index, np.arange(horizon)), index, sigma, u_min, u_max, noise_correlation, hold_first_knot)

    @property
    def label(self) -> str:
        return f"LinearInterp-w{self.num_knots}"


def make_sampler(
    name: str,
    horizon: int,
    sigma: Sequence[float],
    u_min: Sequence[float],
    u_max: Sequence[float],
    num_knots: int | None = None,
    boundary: str = "not-a-knot",
    noise_correlation: float = 0.0,
    hold_first_knot: bool = False,
) -> Sampler:
    """Build a sampler by its config name ('normal', 'cubic', 'bezier', 'linear')."""
    if name == "normal":
        return NormalSampler(horizon, sigma, u_min, u_max, noise_correlation, hold_first_knot)
    if num_knots is None and name in SAMPLER_NAMES:
        raise ValueError(f"sampler {name!r} needs num_knots")
    if name == "cubic":
        return CubicSplineSampler(horizon, num_knots, sigma, u_min, u_max, boundary, noise_correlation, hold_first_knot)
    if name == "bezier":
        return BezierSampler(horizon, num_knots, sigma, u_min, u_max, noise_correlation, hold_first_knot)
    if name == "linear":
        return LinearInterpSampler(horizon, num_knots, sigma, u_min, u_max, noise_correlation, hold_first_knot)
    raise ValueError(f"unknown sampler {name!r}; choose one of {SAMPLER_NAMES}")


def is_integer(value) -> bool:
    """An int (numpy's too), not a bool or a float: int(x) == x would pass 40.0, which fails later inside numpy or torch."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _check_horizon(horizon: int) -> None:
    if not is_integer(horizon) or horizon < 2:
        raise ValueError(f"horizon H must be an integer >= 2, got {horizon!r}")


def _check_knots(horizon: int, num_knots: int, what: str) -> None:
    _check_horizon(horizon)
    if not is_integer(num_knots) or not 2 <= num_knots <= horizon:
        raise ValueError(f"{what} K must be an integer with 2 <= K <= H={horizon}, got {num_knots}")
    if len(set(knot_indices(horizon, num_knots).tolist())) != num_knots:
        raise ValueError(f"{what} K={num_knots} gives repeated rounded knot steps for H={horizon}")
