"""An adaptive-covariance optimizer: the knot noise's covariance is learned online, CMA-ES style.

The samples are drawn as sigma_task * (L eps), L the Cholesky factor of a covariance C over the
knots (per joint: one K x K matrix for each of the m joints; full: one Km x Km matrix), relative to
the task's sigma. After each control step the best half of the samples, ranked by cost, moves
the mean (the nominal) by CMA-ES's recombination weights and C by the rank-mu update

    C <- (1 - c_mu - c_0) C + c_mu sum_i w_i y_i y_i^T + c_0 C_0,   y_i = noise_i / sigma_task,

which learns which knot combinations pay (the correlation of neighbouring knots, a joint that
needs more or less noise) and carries it over to the next control step. The pull c_0 toward the
initial C_0 (the sampler's own knot correlation; identity for independent knots) keeps C from
collapsing in directions the costs stop probing. There is no step-size adaptation: the task's
sigma sets the scale. This is the "adaptive sampling mechanism" the paper's future work asks for.
Shapes: B controllers, N samples, K knots, m action dimensions.
"""

from __future__ import annotations

import math

import torch

from .base import Optimizer, masked
from .cem import elite_rows, gather_samples
from .mppi import weighted_update

COVARIANCES = ("per_joint", "full")


def recombination_weights(mu: int, like: torch.Tensor) -> torch.Tensor:
    """CMA-ES's positive weights for the mu best samples, ln(mu + 1/2) - ln(i), normalised to sum 1: (mu,)."""
    ranks = torch.arange(1, mu + 1, device=like.device, dtype=like.dtype)
    weights = math.log(mu + 0.5) - torch.log(ranks)
    return weights / weights.sum()


def rank_mu_rate(dimension: int, mu_eff: float) -> float:
    """CMA-ES's default learning rate of the rank-mu update (Hansen 2016, with c_1 = 0)."""
    return min(1.0, 2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((dimension + 2.0) ** 2 + mu_eff))


class AdaptiveCovariance(Optimizer):
    """Rank-mu adaptation of the knot covariance, per joint or full, relative to the task sigma.

    covariance: 'per_joint' (m matrices of K x K: how a joint's knots co-vary) or 'full' (one Km x Km).
    learning_rate: c_mu (null: CMA-ES's default for the dimension and mu_eff).
    prior_weight: c_0, the pull toward the initial covariance each update.
    """

    name = "adaptive_cov"
    label = "AdaCov"

    def __init__(self, num_samples: int, covariance: str = "per_joint", learning_rate: float | None = None,
                 prior_weight: float = 0.02) -> None:
        super().__init__(num_samples)
        if covariance not in COVARIANCES:
            raise ValueError(f"covariance={covariance!r}; valid: {list(COVARIANCES)}")
        if learning_rate is not None and not 0 < learning_rate <= 1:
            raise ValueError(f"learning_rate={learning_rate} must be in (0, 1] (or null: CMA-ES's default)")
        # > 0: a knot or joint that gets no noise (a zero sigma, the held first knot of a window
        # sampler) would otherwise lose its variance geometrically until the Cholesky factor fails
        if not 0 < prior_weight < 1:
            raise ValueError(f"prior_weight={prior_weight} must be in (0, 1)")
        if learning_rate is not None and learning_rate + prior_weight > 1:
            raise ValueError(f"learning_rate={learning_rate} + prior_weight={prior_weight} must be <= 1 (the old "
                             "covariance's weight is 1 minus both)")
        if self.samples_per_iteration < 2:
            raise ValueError(f"num_samples N={num_samples}: the rank-mu update needs at least 2 samples")
        self.mu = max(2, self.samples_per_iteration // 2)
        self.covariance, self.learning_rate, self.prior_weight = covariance, learning_rate, float(prior_weight)
        self.chol: torch.Tensor | None = None  # (B, m, K, K) or (B, 1, Km, Km)
        self.cov: torch.Tensor | None = None
        self._prior: torch.Tensor | None = None
        self._scale: torch.Tensor | None = None
        self._rate = 0.0

    def reset(self, sampler, batch_size, like):
        K, m = sampler.num_knots, sampler.action_dim
        factor = sampler.noise_factor.to(device=like.device, dtype=like.dtype)  # (K, K): the sampler's knot correlation
        knot_cov = factor @ factor.T + 1e-12 * torch.eye(K, device=like.device, dtype=like.dtype)
        if sampler.hold_first_knot:  # a held knot has no variance to learn: keep it out of the factorisation
            knot_cov[0, :] = 0.0
            knot_cov[:, 0] = 0.0
            knot_cov[0, 0] = 1.0
        if self.covariance == "per_joint":
            prior = knot_cov.expand(batch_size, m, K, K)
        else:
            prior = torch.kron(knot_cov, torch.eye(m, device=like.device, dtype=like.dtype)).expand(batch_size, 1, K * m, K * m)
        self._prior = prior.clone()
        self.cov = prior.clone()
        self.chol = torch.linalg.cholesky(self.cov)
        weights = recombination_weights(self.mu, like)
        mu_eff = float(1.0 / (weights ** 2).sum())
        dimension = K if self.covariance == "per_joint" else K * m
        default = min(rank_mu_rate(dimension, mu_eff), 1.0 - self.prior_weight)
        self._rate = self.learning_rate if self.learning_rate is not None else default
        self._hold_first = sampler.hold_first_knot

    def _correlate(self, eps: torch.Tensor) -> torch.Tensor:
        """L eps for unit noise (B, N, K, m) -> (B, N, K, m)."""
        B, N, K, m = eps.shape
        if self.covariance == "per_joint":
            return torch.einsum("bjkl,bnlj->bnkj", self.chol, eps)
        return (self.chol[:, :, None] @ eps.reshape(B, 1, N, K * m, 1)).reshape(B, N, K, m)

    def draw_noise(self, sampler, like, num_samples, generator, sigma, iteration):
        self._scale = sampler.noise_scale(like, sigma)
        noise = self._correlate(sampler.unit_noise(like, num_samples, generator)) * self._scale
        if self._hold_first:
            noise[..., 0, :] = 0.0
        return noise

    def update(self, nominal, values, batch, costs, active):
        best, valid = elite_rows(costs, self.mu)
        weights = recombination_weights(self.mu, costs)
        proposal, _ = weighted_update(nominal, gather_samples(values, best), weights.expand(len(costs), -1))
        # the steps in units of the task's sigma ((m,) or (B, 1, 1, m), broadcast over (B, mu, K, m))
        scale = torch.where(self._scale > 0, self._scale, torch.ones_like(self._scale))
        steps = gather_samples(batch.noise, best) / scale
        B, E, K, m = steps.shape
        if self.covariance == "per_joint":
            y = steps.permute(0, 3, 2, 1)  # (B, m, K, E)
        else:
            y = steps.reshape(B, E, K * m).transpose(1, 2).unsqueeze(1)  # (B, 1, Km, E)
        sample_cov = (y * weights) @ y.transpose(-1, -2)
        # a held knot's steps are zero: its variance decays toward prior_weight / (rate + prior_weight) > 0
        # and its covariances stay 0, so C stays positive definite and the knot is zeroed after drawing anyway
        refit = (1 - self._rate - self.prior_weight) * self.cov + self._rate * sample_cov + self.prior_weight * self._prior
        change = masked(active, valid)[:, None, None, None]
        self.cov = torch.where(change, refit, self.cov)
        self.chol = torch.linalg.cholesky(self.cov)
        return proposal, valid

    def state_dict(self):
        return {"cov": self.cov.detach().clone()}

    def load_state_dict(self, state):
        super().load_state_dict(state)
        self.chol = torch.linalg.cholesky(self.cov)
