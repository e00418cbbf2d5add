"""The cross-entropy method: refit the sampling distribution to the elite samples.

Each control step draws N samples around the nominal with a standard deviation per knot and joint,
keeps the ``elite_fraction`` of lowest cost, and refits both the mean (the new nominal: the elites'
mean) and the spread (the elites' standard deviation) from them. The spread is kept relative to
the task's noise sigma, so it survives the sigma changing with the gait, and across control steps
(the warm start of the distribution); it is smoothed toward its old value and floored so that it
cannot collapse. Shapes: B controllers, N samples, H horizon, K knots, m action dimensions.
"""

from __future__ import annotations

import math

import torch

from .base import Optimizer, masked


def elite_rows(costs: torch.Tensor, num_elites: int) -> tuple[torch.Tensor, torch.Tensor]:
    """The indices (B, E) of each row's E lowest costs, and the rows with at least E finite costs."""
    finite = torch.isfinite(costs)
    ranked = torch.where(finite, costs, torch.full_like(costs, float("inf")))
    return ranked.topk(num_elites, dim=1, largest=False).indices, finite.sum(dim=1) >= num_elites


def gather_samples(values: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """values (B, N, ...) at sample indices (B, E) -> (B, E, ...)."""
    return values[torch.arange(values.shape[0], device=values.device)[:, None], index]


class CEM(Optimizer):
    """CEM over the knots: elites' mean as the nominal, elites' spread (per knot and joint) as the
    next step's, smoothed and floored, relative to the task sigma.

    elite_fraction: the share of the N samples kept (at least 2 of them, for a spread).
    std_smoothing: weight of the old spread in the refit, s <- a s + (1 - a) s_elite (0: plain CEM).
    std_floor / std_ceiling: bounds on the relative spread (1 = the task's sigma), so it neither
    collapses onto the nominal nor grows without limit. The floor's default is 1, the task's sigma:
    at 0.2 the spread collapses and no walk succeeds (docs/results/optimizers/).
    """

    name = "cem"
    label = "CEM"
    # rows before the floor's default became 1 ran at 0.2 under the bare label "CEM / ...": labels
    # keep naming that setting so, and qualify today's default as "(std_floor=1)", as those rows did
    label_defaults = {"std_floor": 0.2}

    def __init__(self, num_samples: int, elite_fraction: float = 0.2, std_smoothing: float = 0.5,
                 std_floor: float = 1.0, std_ceiling: float = 2.0) -> None:
        super().__init__(num_samples)
        if not 0 < elite_fraction <= 1:
            raise ValueError(f"elite_fraction={elite_fraction} must be in (0, 1]")
        self.num_elites = max(1, round(elite_fraction * self.samples_per_iteration))
        if self.num_elites < 2:
            raise ValueError(f"elite_fraction={elite_fraction} of N={self.samples_per_iteration} keeps {self.num_elites} "
                             "elite; CEM needs at least 2 for a spread")
        if not 0 <= std_smoothing < 1:
            raise ValueError(f"std_smoothing={std_smoothing} must be in [0, 1) (the old spread's weight)")
        if not 0 < std_floor <= 1 <= std_ceiling < math.inf:
            raise ValueError(f"std_floor={std_floor} and std_ceiling={std_ceiling} must satisfy 0 < floor <= 1 <= ceiling "
                             "(relative to the task sigma)")
        self.elite_fraction, self.std_smoothing = float(elite_fraction), float(std_smoothing)
        self.std_floor, self.std_ceiling = float(std_floor), float(std_ceiling)
        self.relative_std: torch.Tensor | None = None  # (B, K, m)
        self._scale: torch.Tensor | None = None  # the sigma of the last draw, (m,) or (B, 1, 1, m)

    def reset(self, sampler, batch_size, like):
        self.relative_std = torch.ones(batch_size, sampler.num_knots, sampler.action_dim, device=like.device,
                                       dtype=like.dtype)

    def draw_noise(self, sampler, like, num_samples, generator, sigma, iteration):
        self._scale = sampler.noise_scale(like, sigma)
        return sampler.draw_noise(like, num_samples, generator, sigma) * self.relative_std.unsqueeze(1)

    def update(self, nominal, values, batch, costs, active):
        elites, valid = elite_rows(costs, self.num_elites)
        proposal = gather_samples(values, elites).mean(dim=1)
        # the spread refit in units of the task's sigma (a zero sigma, a joint held still, stays at 1)
        scale = self._scale.squeeze(1) if self._scale.ndim == 4 else self._scale
        spread = gather_samples(batch.noise, elites).std(dim=1, unbiased=False)
        relative = torch.where(scale > 0, spread / torch.where(scale > 0, scale, torch.ones_like(scale)),
                               torch.ones_like(spread))
        refit = self.std_smoothing * self.relative_std + (1 - self.std_smoothing) * relative
        refit = refit.clamp(self.std_floor, self.std_ceiling)
        change = masked(active, valid)[:, None, None]
        self.relative_std = torch.where(change, refit, self.relative_std)
        return proposal, valid

    def state_dict(self):
        return {"relative_std": self.relative_std.detach().clone()}
