"""The sampler base class: knot noise through a fixed linear basis, ``controls = clip(B @ knots)``.

Shapes: B controllers, N samples, H horizon steps, K knots, m action dimensions.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import Any, ClassVar, Sequence

import numpy as np
import torch
from torch import nn

from ..registry import LeafRegistry
from .bases import check_knots, knot_indices
from .noise import knot_noise_factor, variance_matching_scale

NOISE_SCALE_MODES = ("paper", "matched")  # knot sigma as configured / variance-matched to Normal

# config name -> strategy class, filled by Sampler.__init_subclass__
REGISTRY = LeafRegistry("sampler", "mppi_torch.samplers.Sampler", "mppi_torch.samplers.CubicSplineSampler",
                        "their_pkg.module.StepSampler")


def registered_samplers() -> dict[str, type]:
    """The strategy classes defined so far by config name (the built-in ones once
    `mppi_torch.samplers` is imported; a plug-in's once its module is)."""
    return REGISTRY.known()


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


class Sampler(nn.Module, metaclass=abc.ABCMeta):
    """Base class of a sampling strategy: a fixed (H, K) basis, its knot steps, per-joint noise
    scale and actuator limits. A strategy is a small leaf class (see `mppi_torch.samplers.builtin`):

    - ``name``: its config name, recorded in the result rows' ``sampler`` column;
    - ``label_format``: its method name as the paper writes it, ``{K}`` standing for the knot count
      and ``{<param>}`` for any of its ``param_names`` (``"CubicSpline-k{K}"``);
    - ``build_basis(knot_index, horizon)``: the (H, K) basis, float64;
    - optionally ``knot_steps`` (default: K rounded uniform steps over [0, H-1]), ``param_names``
      (its own constructor arguments, e.g. a spline's boundary condition, which `with_horizon`
      passes on), and faster ``interpolate`` / ``knots_of`` where its basis allows.

    Every strategy is built with the same keywords, ``cls(horizon=H, num_knots=K, sigma=...,
    u_min=..., u_max=..., noise_correlation=..., hold_first_knot=..., **params)``: what a config's
    ``_target_`` names is built that way (`mppi_torch.samplers.build_from_config`). Defining a
    subclass with a ``name`` registers it under that name for `make_sampler`.

    Buffers (move with ``.to(device, dtype)``): ``basis`` (H, K), ``knot_index`` (K,) long,
    ``basis_pinv`` (K, H), ``sigma`` (m,), ``u_min`` (m,), ``u_max`` (m,), ``noise_factor`` (K, K):
    the knot noise is ``noise_factor @ eps`` (identity unless ``noise_correlation`` > 0 control
    steps, see `knot_noise_factor`).

    hold_first_knot: the first knot gets no noise (row 0 of ``noise_factor`` is zero), so every
    sample starts at the nominal's step 0 -- the built-in bases all pass through their first knot.
    A delay-aware planner samples the steps after the actions already sent this way, from the last
    one sent on (`MPPIController`, delay_sampling 'after_sent').
    """

    name: ClassVar[str] = ""
    label_format: ClassVar[str] = ""
    param_names: ClassVar[tuple[str, ...]] = ()
    # True for a strategy with a knot at every step (K = H whatever num_knots says): its knots are
    # the trajectory, so where the noise goes (MPPIConfig.sample_around) changes nothing
    one_knot_per_step: ClassVar[bool] = False

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        if cls.name:
            REGISTRY.register(cls)

    def __init__(
        self,
        horizon: int,
        num_knots: int,
        sigma: Sequence[float],
        u_min: Sequence[float],
        u_max: Sequence[float],
        noise_correlation: float = 0.0,
        hold_first_knot: bool = False,
    ) -> None:
        check_knots(horizon, num_knots)
        knot_index = np.asarray(self.knot_steps(horizon, num_knots), dtype=np.int64)
        basis = np.asarray(self.build_basis(knot_index, horizon), dtype=np.float64)
        if basis.shape != (horizon, knot_index.shape[0]):
            raise ValueError(f"{type(self).__name__}.build_basis gave shape {basis.shape}, expected (H, K) = "
                             f"({horizon}, {knot_index.shape[0]})")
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

    @abc.abstractmethod
    def build_basis(self, knot_index: np.ndarray, horizon: int) -> np.ndarray:
        """The (H, K) float64 matrix mapping the K knot values at steps ``knot_index`` to H controls."""

    def knot_steps(self, horizon: int, num_knots: int) -> np.ndarray:
        """(K,) int64 steps where the nominal is read; rounded uniform over [0, H-1] by default."""
        return knot_indices(horizon, num_knots)

    @classmethod
    def label_for(cls, num_knots: int | None, **params: Any) -> str:
        """The method name of this strategy with K knots (and its params), e.g. 'CubicSpline-k4'."""
        return (cls.label_format or cls.__name__).format(K=num_knots, **params)

    @property
    def params(self) -> dict[str, Any]:
        """The strategy's own constructor arguments (``param_names``) as this sampler has them."""
        return {name: getattr(self, name) for name in self.param_names}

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
        return self.label_for(self.num_knots, **self.params)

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
        noise: torch.Tensor | None = None,
    ) -> SampleBatch:
        """Perturb nominal knots and map them to clipped trajectories.

        nominal_knots: (B, K, m) on the device/dtype the samples will have.
        sigma: optional (m,) or (B, m) per-joint noise scale replacing the module's ``sigma``
            (the tasks switch it with the gait). Its shape is checked, its values are not (that
            would wait for the GPU every call); a negative scale draws the same Gaussian noise.
        generator: a ``torch.Generator`` on the nominal's device, or one per controller (B of
            them); seeds the noise explicitly.
        noise: optional (B, N, K, m) knot noise drawn elsewhere (an optimizer that shapes the
            sampling distribution, `mppi_torch.optimizers`); generator and sigma are then unused.
        Returns controls (B, N, H, m), knots and noise (B, N, K, m).
        """
        if nominal_knots.ndim != 3 or nominal_knots.shape[1:] != (self.num_knots, self.action_dim):
            raise ValueError(
                f"nominal knots must have shape (B, {self.num_knots}, {self.action_dim}), got {tuple(nominal_knots.shape)}"
            )
        if noise is None:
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
        noise: torch.Tensor | None = None,
    ) -> SampleBatch:
        """Add the interpolated knot noise to a trajectory itself: (B, H, m) -> controls (B, N, H, m).

        controls = clip(trajectory + basis @ noise), with the same noise `sample` draws from the
        same generator. `sample(knots_of(trajectory))` is instead the curve through the knots read
        off the trajectory plus that noise: the same for Normal, and for the interpolating bases
        wherever the trajectory is their interpolant, but for Bezier (whose curve misses its inner
        control points) a smoothed, shrunk copy of the trajectory (MPPIConfig.sample_around).
        ``knots`` are knots_of(trajectory) + noise, ``noise`` is (B, N, K, m); sigma, generator and
        noise as for `sample`.
        """
        if trajectory.ndim != 3 or trajectory.shape[1:] != (self.horizon, self.action_dim):
            raise ValueError(
                f"the trajectory must have shape (B, {self.horizon}, {self.action_dim}), got {tuple(trajectory.shape)}"
            )
        if noise is None:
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
        scale = self.noise_scale(like_tensor, sigma)
        eps = self.unit_noise(like_tensor, num_samples, generator)
        if self.noise_correlation > 0:
            eps = torch.einsum("kj,...jm->...km", self.noise_factor.to(eps.dtype), eps)
        if self.hold_first_knot:  # what noise_factor's zero row 0 gives, without a (K, K) matmul
            eps[..., 0, :] = 0.0
        return eps * scale

    def noise_scale(self, like_tensor: torch.Tensor, sigma: torch.Tensor | None) -> torch.Tensor:
        """The per-joint noise scale, (m,) or (B, 1, 1, m) for (B, m) sigma, on like_tensor's device
        and dtype: ``sigma`` if given (checked as `draw_noise` says), else the module's."""
        batch = like_tensor.shape[0]
        scale = self.sigma if sigma is None else torch.as_tensor(sigma)
        if scale.shape not in ((self.action_dim,), (batch, self.action_dim)):
            raise ValueError(f"sigma must be (m,) = ({self.action_dim},) or (B, m) = ({batch}, {self.action_dim}); "
                             f"got {tuple(scale.shape)}")
        scale = scale.to(device=like_tensor.device, dtype=like_tensor.dtype)
        return scale.reshape(-1, 1, 1, self.action_dim) if scale.ndim == 2 else scale

    def unit_noise(
        self,
        like_tensor: torch.Tensor,
        num_samples: int,
        generator: torch.Generator | Sequence[torch.Generator] | None,
    ) -> torch.Tensor:
        """Independent standard normal knot noise (B, N, K, m) for the B rows of like_tensor, on its
        device and dtype: what `draw_noise` correlates and scales, drawn from the same streams."""
        batch = like_tensor.shape[0]
        if num_samples < 1:
            raise ValueError(f"num_samples must be >= 1, got {num_samples}")
        shape = (num_samples, self.num_knots, self.action_dim)
        like = dict(device=like_tensor.device, dtype=like_tensor.dtype)
        if isinstance(generator, (list, tuple)):
            # one stream per controller, so a batched episode draws exactly what it would alone
            if len(generator) != batch:
                raise ValueError(f"got {len(generator)} generators for B={batch} controllers")
            return torch.stack([torch.randn(shape, generator=g, **like) for g in generator])
        return torch.randn((batch,) + shape, generator=generator, **like)

    def forward(self, *args, **kwargs) -> SampleBatch:
        """Calling the module is ``sample`` (a subclass's too): ``sampler(nominal_knots, N)``."""
        return self.sample(*args, **kwargs)

    def with_horizon(self, horizon: int, hold_first_knot: bool = False) -> "Sampler":
        """The same strategy (K, params, noise correlation, sigma, limits) over another horizon, on
        this sampler's device and dtype."""
        rebuilt = type(self)(
            horizon=horizon, num_knots=self.num_knots, sigma=self.sigma.tolist(), u_min=self.u_min.tolist(),
            u_max=self.u_max.tolist(), noise_correlation=self.noise_correlation, hold_first_knot=hold_first_knot,
            **self.params,
        )
        return rebuilt.to(device=self.sigma.device, dtype=self.sigma.dtype)

    def extra_repr(self) -> str:
        correlation = f", noise_correlation={self.noise_correlation:g}" if self.noise_correlation > 0 else ""
        held = ", hold_first_knot=True" if self.hold_first_knot else ""
        return f"H={self.horizon}, K={self.num_knots}, m={self.action_dim}{correlation}{held}"


