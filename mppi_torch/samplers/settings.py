"""A run's sampler schema (conf/sampler/*.yaml, typed `SamplerConfig`) and its value checks."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, Optional

from ..errors import ConfigError, check as _check


@dataclass
class SamplerConfig:
    """A sampling strategy and its noise settings (conf/sampler/*.yaml: one file per strategy)."""

    # the strategy class, a mppi_torch.samplers.Sampler subclass, by module path (Hydra's _target_)
    _target_: str = "mppi_torch.samplers.CubicSplineSampler"
    # knots / control points / waypoints; ignored by a strategy with a knot per step (Normal, K = H),
    # so that one task x sampler x K sweep can hold it: the report counts its repeated episodes once
    num_knots: Optional[int] = 4
    # the strategy's own constructor arguments (CubicSpline: boundary, its end condition)
    params: Dict[str, Any] = field(default_factory=dict)
    # "paper": sigma as configured; "matched": knot sigma scaled so the horizon-averaged per-step
    # control variance equals the Normal sampler's (tells a structure effect from a noise-level one)
    noise_mode: str = "paper"
    # knot noise correlated along the horizon, exp(-(dt / ell)^2 / 2) for knots dt control steps
    # apart; 0 = independent knots (the paper). Each knot keeps its sigma; the shape changes.
    noise_correlation: float = 0.0
    # the knot sigma multiplied by this, on top of noise_mode's factor: sweeps the noise level in one
    # override (`sampler.sigma_scale=0.5,1,2`) instead of each gait's task.noise_sigma list
    sigma_scale: float = 1.0


def check_sampler(key: str, s: Any, horizon: int) -> None:
    """The checks of one sampler config, `key` naming it in the messages ('sampler', 'batch_samplers[0]'):
    its class is built once over H steps, so a plug-in's own checks of its params apply too."""
    from . import NOISE_SCALE_MODES, make_sampler, sampler_class

    try:
        cls = sampler_class(s._target_)
    except ValueError as err:
        raise ConfigError(f"{key}.{err}" if str(err).startswith("_target_") else f"{key}: {err}") from None
    if not cls.one_knot_per_step:
        _check(s.num_knots is not None, f"{key} {cls.name!r} needs {key}.num_knots (2 <= K <= H={horizon})")
        _check(2 <= s.num_knots <= horizon, f"{key}.num_knots K={s.num_knots} must satisfy 2 <= K <= H={horizon}")
    _check(s.noise_mode in NOISE_SCALE_MODES, f"{key}.noise_mode={s.noise_mode!r}; valid: {list(NOISE_SCALE_MODES)}")
    _check(
        math.isfinite(s.noise_correlation) and s.noise_correlation >= 0,
        f"{key}.noise_correlation={s.noise_correlation} must be a finite length >= 0 in control steps (0: independent knots)",
    )
    _check(
        math.isfinite(s.sigma_scale) and s.sigma_scale > 0,
        f"{key}.sigma_scale={s.sigma_scale} must be a finite factor > 0 on the knot sigma (1: the task's sigma)",
    )
    try:
        make_sampler(s._target_, horizon, [0.0], [-1.0], [1.0], num_knots=s.num_knots,
                     noise_correlation=s.noise_correlation, **dict(s.params or {}))
    except TypeError as err:  # a parameter the class does not take
        raise ConfigError(f"{key}.params={dict(s.params or {})} do not fit {cls.__name__}: {err}") from None
    except ValueError as err:
        raise ConfigError(f"{key} ({cls.__name__}): {err}") from None

