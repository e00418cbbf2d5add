"""MPPI's update (the paper's eq. 3): importance weights over the samples and their weighted mean.

Shapes: B controllers, N samples, H horizon, K knots, m action dimensions.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import torch

from .base import Optimizer

WEIGHTINGS = ("softmax", "minmax")
# the paper's temperature lambda and the reference code's weighting: MPPI's defaults
DEFAULT_TEMPERATURE = 0.1
DEFAULT_WEIGHTING = "minmax"


def check_temperature(temperature: float, prefix: str = "") -> None:
    """ValueError unless the MPPI temperature lambda is a finite number > 0."""
    if not 0 < temperature < math.inf:
        raise ValueError(f"{prefix}temperature lambda={temperature} must be a finite number > 0")


def mppi_weights(costs: torch.Tensor, temperature: float, weighting: str = "softmax") -> torch.Tensor:
    """Importance weights over the sample axis: (B, N) -> (B, N), each row sums to 1.

    softmax: w = softmax(-S / lambda), the paper's eq. 3 (invariant to a constant shift of S).
    minmax:  S is first rescaled to [0, 1] per row, as the reference implementation does, so
             lambda is relative to the cost spread rather than in cost units.
    Non-finite costs (a diverged rollout) get weight 0. A row with no finite cost gets all-zero
    weights, which the update treats as "keep the nominal".
    """
    if weighting not in WEIGHTINGS:
        raise ValueError(f"unknown weighting {weighting!r}; choose one of {WEIGHTINGS}")
    check_temperature(temperature)
    finite = torch.isfinite(costs)
    any_finite = finite.any(dim=-1, keepdim=True)
    inf = torch.tensor(float("inf"), dtype=costs.dtype, device=costs.device)
    masked = torch.where(finite, costs, inf)
    best = masked.amin(dim=-1, keepdim=True)
    best = torch.where(any_finite, best, torch.zeros_like(best))
    shifted = masked - best
    if weighting == "minmax":
        worst = torch.where(finite, costs, -inf).amax(dim=-1, keepdim=True)
        spread = torch.where(any_finite, worst - best, torch.ones_like(best))
        shifted = shifted / torch.where(spread > 0, spread, torch.ones_like(spread))
    logits = -shifted / temperature
    weights = torch.softmax(logits, dim=-1)
    return torch.where(any_finite, weights, torch.zeros_like(weights))


def weighted_mean(weights: torch.Tensor, values: torch.Tensor) -> torch.Tensor:
    """Sum over samples of w * x: weights (B, N), values (B, N, ...) -> (B, ...)."""
    w = weights.reshape(weights.shape + (1,) * (values.ndim - 2)).to(values.dtype)
    return (w * values).sum(dim=1)


def weighted_update(nominal: torch.Tensor, values: torch.Tensor, weights: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """u_bar + sum_k w_k (u_k - u_bar) and the rows that had any weight: what every weighted-mean
    rule (MPPI, DIAL's annealed MPPI, the adaptive covariance's mean) proposes."""
    return nominal + weighted_mean(weights, values - nominal.unsqueeze(1)), weights.sum(dim=1) > 0


class MPPI(Optimizer):
    """The paper's MPPI: the nominal moves by the importance-weighted mean of the samples' offsets,
    u_bar <- u_bar + sum_k w_k (u_k - u_bar), with w = `mppi_weights` (temperature lambda and the
    weighting: a run's ``optimizer.params.temperature`` / ``.weighting``, which the result columns
    ``lambda`` and ``weighting`` record). One iteration per control step, no state beyond the
    nominal: the sampler's noise as it is."""

    name = "mppi"
    recorded_params = ("temperature", "weighting")

    def __init__(self, num_samples: int, temperature: float = DEFAULT_TEMPERATURE,
                 weighting: str = DEFAULT_WEIGHTING) -> None:
        super().__init__(num_samples)
        if weighting not in WEIGHTINGS:
            raise ValueError(f"weighting={weighting!r}; valid: {list(WEIGHTINGS)}")
        check_temperature(temperature)
        self.temperature = float(temperature)
        self.weighting = weighting

    @classmethod
    def from_settings(cls, settings: Any, params: Mapping[str, Any] | None = None) -> "MPPI":
        """MPPI for the budget of ``settings``; an MPPIConfig's temperature and weighting (the
        controller's default rule in Python, `SamplingController` without an optimizer) are the
        values that ``params`` (a run's ``optimizer.params``) override."""
        given = {k: getattr(settings, k, None) for k in ("temperature", "weighting")}
        merged = {**{k: v for k, v in given.items() if v is not None}, **dict(params or {})}
        return cls(num_samples=settings.num_samples, **merged)

    def update(self, nominal, values, batch, costs, active):
        return weighted_update(nominal, values, mppi_weights(costs, self.temperature, self.weighting))
