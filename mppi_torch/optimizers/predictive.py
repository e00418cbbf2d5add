"""Predictive sampling: the best sample becomes the nominal, and the nominal is always a candidate.

The simplest sampling-based MPC (Howell et al., 2022, MuJoCo MPC's and hydrax's baseline): sample
0 is the nominal itself, so the plan never gets worse by the rollouts' own measure, and the update
is an argmin. Shapes: B controllers, N samples, K knots, m action dimensions.
"""

from __future__ import annotations

import torch

from .base import Optimizer


def best_sample(values: torch.Tensor, costs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The lowest-cost sample of each row, values (B, N, ...) and costs (B, N) -> (B, ...), and the
    rows that have a finite cost (non-finite costs never win)."""
    finite = torch.isfinite(costs)
    best = torch.where(finite, costs, torch.full_like(costs, float("inf"))).argmin(dim=1)
    rows = torch.arange(values.shape[0], device=values.device)
    return values[rows, best], finite.any(dim=1)


class PredictiveSampling(Optimizer):
    """Predictive sampling: N - 1 samples around the nominal plus the nominal; the best one wins."""

    name = "predictive"
    label = "PS"
    includes_nominal = True

    def update(self, nominal, values, batch, costs, active):
        return best_sample(values, costs)
