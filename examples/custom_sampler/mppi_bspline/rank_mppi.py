"""An update rule for mppi_torch that lives outside it: MPPI weighted by rank instead of cost.

The samples are ranked by cost and weighted w_r proportional to exp(-r / (temperature N)), so the
update depends only on the samples' order, not on how far apart their costs are (an outlier rollout
cannot take all the weight). One leaf class of `mppi_torch.optimizers.Optimizer` and one YAML.
"""

from __future__ import annotations

import torch

from mppi_torch.optimizers import Optimizer, weighted_update


class RankMPPI(Optimizer):
    """MPPI with weights by rank: w = softmax(-rank / (temperature * N)) over the finite costs."""

    name = "rank_mppi"  # the rows' optimizer column
    label = "RankMPPI"  # its method labels: "RankMPPI / CubicSpline-k4"

    def __init__(self, num_samples: int, temperature: float = 0.1) -> None:
        super().__init__(num_samples)
        if not temperature > 0:
            raise ValueError(f"temperature={temperature} must be > 0")
        self.temperature = float(temperature)

    def update(self, nominal, values, batch, costs, active):
        finite = torch.isfinite(costs)
        ranks = torch.where(finite, costs, torch.full_like(costs, float("inf"))).argsort(dim=1).argsort(dim=1)
        logits = -ranks.to(costs.dtype) / (self.temperature * costs.shape[1])
        weights = torch.softmax(torch.where(finite, logits, torch.full_like(logits, -float("inf"))), dim=1)
        weights = torch.where(finite.any(dim=1, keepdim=True), weights, torch.zeros_like(weights))
        return weighted_update(nominal, values, weights)
