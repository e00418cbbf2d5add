"""Sampling strategies for MPPI as linear maps from knot values to control trajectories.

With the knot times fixed, every strategy is a linear map from K knot values to H controls,
``u = basis @ knots`` with ``basis`` an (H, K) matrix (`mppi_torch.samplers.bases`). A strategy is
a leaf class of `Sampler` (`builtin` holds the paper's four, `zoh` the zero-order hold; both are
imported here, so their names are always known); a config names its class by ``_target_``
(conf/sampler/*.yaml), which `build_from_config` builds.

Shapes: B controllers, N samples, H horizon steps, K knots, m action dimensions.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from .bases import (SPLINE_BOUNDARY_CONDITIONS, bezier_basis, check_horizon, check_knots, cubic_spline_basis, is_integer,
                    knot_indices, linear_interp_basis)
from .base import NOISE_SCALE_MODES, REGISTRY, SampleBatch, Sampler, registered_samplers
from .builtin import BezierSampler, CubicSplineSampler, LinearInterpSampler, NormalSampler
from .zoh import ZOHSampler
from .noise import (discrete_orthonormal_polynomials, knot_noise_factor, per_step_variance_ratio, polynomial_noise_spectrum,
                    variance_matching_scale)


def sampler_class(target: str) -> type[Sampler]:
    """The strategy class a config's ``_target_`` names ("mppi_torch.samplers.CubicSplineSampler",
    imported by Hydra's `get_class`), or a registered config name ("cubic"). ValueError otherwise."""
    return REGISTRY.resolve(target, Sampler)


def make_sampler(
    name: str,
    horizon: int,
    sigma: Sequence[float],
    u_min: Sequence[float],
    u_max: Sequence[float],
    num_knots: int | None = None,
    noise_correlation: float = 0.0,
    hold_first_knot: bool = False,
    **params: Any,
) -> Sampler:
    """Build a strategy by config name ('normal', 'cubic', ...) or class path; ``params`` are its
    own arguments (``boundary`` for 'cubic')."""
    cls = sampler_class(name)
    if num_knots is None and not cls.one_knot_per_step:
        raise ValueError(f"sampler {name!r} needs num_knots")
    return cls(horizon=horizon, num_knots=num_knots, sigma=sigma, u_min=u_min, u_max=u_max,
               noise_correlation=noise_correlation, hold_first_knot=hold_first_knot, **params)


def build_from_config(config: Any, horizon: int, sigma: Sequence[float], u_min: Sequence[float],
                      u_max: Sequence[float]) -> Sampler:
    """The sampler a `SamplerConfig` describes (its ``_target_``, ``num_knots``, ``params`` and
    ``noise_correlation``) over H steps with per-joint sigma and actuator limits."""
    params: Mapping[str, Any] = config.params or {}
    return make_sampler(config._target_, horizon, sigma, u_min, u_max, num_knots=config.num_knots,
                        noise_correlation=config.noise_correlation, **dict(params))


__all__ = [
    "BezierSampler", "CubicSplineSampler", "LinearInterpSampler", "NOISE_SCALE_MODES", "NormalSampler",
    "SPLINE_BOUNDARY_CONDITIONS", "SampleBatch", "Sampler", "ZOHSampler", "bezier_basis", "build_from_config", "check_horizon",
    "check_knots", "cubic_spline_basis", "discrete_orthonormal_polynomials", "is_integer", "knot_indices",
    "knot_noise_factor", "linear_interp_basis", "make_sampler", "per_step_variance_ratio", "polynomial_noise_spectrum",
    "registered_samplers", "sampler_class", "variance_matching_scale",
]
