"""DIAL-MPC's annealed MPPI (Xue et al., 2024): several MPPI iterations per control step, with the
noise shrinking over the iterations and toward the start of the horizon.

Iteration i of a control step (i = 0 .. I-1) draws knot k's noise (k = 0 .. K-1) with the scale

    sigma_task * traj_diffuse_factor ** i * horizon_diffuse_factor ** (K - 1 - k),

so the first iteration explores widely and later ones refine, and the near future (already
refined by earlier control steps) moves less than the far end. The weights are a softmax of the
costs normalised by their spread, w = softmax(-(S - S_nominal) / (std(S) * temperature)), the
nominal is one of the samples, and, as in DIAL-MPC, the first knot (the control about to be sent)
is held. The first control step of an episode anneals over more iterations (``initial_iterations``),
DIAL-MPC's warm-up from the initial guess. The YAML's defaults are DIAL-MPC's published ones for the
Go2 (Ndiffuse 2, Ndiffuse_init 10, temp_sample 0.05, horizon_diffuse_factor 0.9,
traj_diffuse_factor 0.5). Shapes: B controllers, N samples, K knots, m action dimensions.
"""

from __future__ import annotations

import torch

from .base import Optimizer
from .mppi import weighted_update


def normalized_cost_weights(costs: torch.Tensor, temperature: float) -> torch.Tensor:
    """softmax(-(S - min S) / (std(S) * temperature)) over the finite costs of each row, (B, N) -> (B, N):
    the temperature is relative to the cost spread (DIAL-MPC's reward normalisation; a shift of S does
    not change a softmax). Non-finite costs get weight 0, a row with none finite all zeros, a row whose
    finite costs are all equal uniform weights over them."""
    finite = torch.isfinite(costs)
    count = finite.sum(dim=1, keepdim=True)
    zeroed = torch.where(finite, costs, torch.zeros_like(costs))
    mean = zeroed.sum(dim=1, keepdim=True) / count.clamp(min=1)
    std = torch.sqrt((torch.where(finite, costs - mean, torch.zeros_like(costs)) ** 2).sum(dim=1, keepdim=True)
                     / count.clamp(min=1))
    best = torch.where(finite, costs, torch.full_like(costs, float("inf"))).amin(dim=1, keepdim=True)
    scaled = (zeroed - torch.where(count > 0, best, torch.zeros_like(best))) / torch.where(std > 0, std, torch.ones_like(std))
    logits = torch.where(finite, -scaled / temperature, torch.full_like(costs, -float("inf")))
    weights = torch.softmax(torch.where(count > 0, logits, torch.zeros_like(logits)), dim=1)
    return torch.where(count > 0, weights, torch.zeros_like(weights))


class DIAL(Optimizer):
    """Annealed MPPI over ``iterations`` rounds per control step, N / iterations samples each.

    iterations: rounds per control step (DIAL-MPC's Ndiffuse); initial_iterations: rounds at an
    episode's first control step (Ndiffuse_init); temperature: on the normalised costs
    (temp_sample); traj_diffuse_factor: the noise's factor per iteration; horizon_diffuse_factor:
    its factor per knot toward the start of the horizon; hold_first_knot: the first knot gets no
    noise (DIAL-MPC keeps the control about to be sent).
    """

    name = "dial"
    label = "DIAL"
    includes_nominal = True

    def __init__(self, num_samples: int, iterations: int = 2, initial_iterations: int = 10, temperature: float = 0.05,
                 traj_diffuse_factor: float = 0.5, horizon_diffuse_factor: float = 0.9, hold_first_knot: bool = True) -> None:
        from ..samplers.bases import is_integer

        for key, value in (("iterations", iterations), ("initial_iterations", initial_iterations)):
            if not is_integer(value) or value < 1:
                raise ValueError(f"{key}={value} must be an integer >= 1")
        for key, value in (("traj_diffuse_factor", traj_diffuse_factor), ("horizon_diffuse_factor", horizon_diffuse_factor)):
            if not 0 < value <= 1:
                raise ValueError(f"{key}={value} must be in (0, 1] (a factor that shrinks the noise)")
        if not 0 < temperature < float("inf"):
            raise ValueError(f"temperature={temperature} must be a finite number > 0")
        self._iterations, self._initial_iterations = int(iterations), int(initial_iterations)
        super().__init__(num_samples)
        self.temperature = float(temperature)
        self.traj_diffuse_factor, self.horizon_diffuse_factor = float(traj_diffuse_factor), float(horizon_diffuse_factor)
        self.hold_first_knot = bool(hold_first_knot)

    def iterations(self, first):
        return self._initial_iterations if first else self._iterations

    def knot_scale(self, num_knots: int, iteration: int, like: torch.Tensor) -> torch.Tensor:
        """(K, 1) noise factor of each knot at an iteration: the annealing schedule."""
        to_end = torch.arange(num_knots - 1, -1, -1, device=like.device, dtype=like.dtype)
        scale = self.traj_diffuse_factor ** iteration * self.horizon_diffuse_factor ** to_end
        if self.hold_first_knot:
            scale[0] = 0.0
        return scale[:, None]

    def draw_noise(self, sampler, like, num_samples, generator, sigma, iteration):
        noise = sampler.draw_noise(like, num_samples, generator, sigma)
        return noise * self.knot_scale(sampler.num_knots, iteration, noise)

    def update(self, nominal, values, batch, costs, active):
        return weighted_update(nominal, values, normalized_cost_weights(costs, self.temperature))
