"""The MPPI update (paper eq. 3): importance weights, weighted average, warm-start shift.

Pure tensor functions plus a small controller object that keeps the nominal between iterations.
Shapes: B controllers, N samples, H horizon, K knots, m action dimensions.
"""

from __future__ import annotations

from typing import Sequence

import torch

# the setting names live with the settings (config); they are re-exported here beside the controller
from .config import DELAY_SAMPLINGS, NOMINAL_MODES, SAMPLE_AROUND, WEIGHTINGS, MPPIConfig, check_temperature  # noqa: F401
from .shapes import require_shape
from .samplers import SampleBatch, Sampler

def mppi_weights(costs: torch.Tensor, temperature: float, weighting: str = "softmax") -> torch.Tensor:
    """Importance weights over the sample axis: (B, N) -> (B, N), each row sums to 1.

    softmax: w = softmax(-S / lambda), the paper's eq. 3 (invariant to a constant shift of S).
    minmax:  S is first rescaled to [0, 1] per row, as the reference implementation does, so
             lambda is relative to the cost spread rather than in cost units.
    Non-finite costs (a diverged rollout) get weight 0. A row with no finite cost gets all-zero
    weights, which `MPPIController.update` treats as "keep the nominal".
    """
    if weighting not in WEIGHTINGS:
        raise ValueError(f"unknown weighting {weighting!r}; choose one of {WEIGHTINGS}")
    check_temperature(temperature)
    finite = torch.isfinite(costs)
    any_finite = finite.any(dim=-1, keepdim=True)
    inf = torch.tensor(float("inf"), dtype=costs.dtype, device=costs.device)
    masked = torch.where(finite, costs, inf)
    best = torch.where(finite, costs, inf).amin(dim=-1, keepdim=True)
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


def shift_trajectory(trajectory: torch.Tensor, steps: float = 1.0) -> torch.Tensor:
    """Warm start: the trajectory `steps` planning steps later, its last step held. (B, H, m) -> (B, H, m).

    One step (the planner steps at the control period) drops the executed step and repeats the
    last. A fraction (a planner coarser than the control period: steps = control period / planning
    timestep) reads the trajectory between its steps by linear interpolation.
    """
    if steps == 1.0:
        return torch.cat([trajectory[:, 1:], trajectory[:, -1:]], dim=1)
    H = trajectory.shape[1]
    times = torch.clamp(torch.arange(H, dtype=torch.float64, device=trajectory.device) + steps, max=H - 1)
    before = torch.floor(times).long()
    after = torch.clamp(before + 1, max=H - 1)
    weight = (times - before).to(trajectory.dtype)[:, None]
    return trajectory[:, before] * (1 - weight) + trajectory[:, after] * weight


class MPPIController:
    """B MPPI controllers sharing one sampler; keeps the nominal between iterations.

    nominal_mode 'trajectory' (the paper): the nominal is a full (B, H, m) trajectory, knots are
    read off it every iteration and the update is the weighted mean of the sampled (clipped)
    trajectories, u_bar <- u_bar + sum_k w_k (u_k - u_bar). For the Normal sampler without
    clipping this is exactly eq. 3's u_bar + sum_k w_k eps_k.
    nominal_mode 'knots': the nominal lives in knot space (B, K, m); the update averages the
    perturbed knots, and the warm start is the least-squares fit of the knots to the shifted
    (clipped) trajectory. Re-reading the knot steps instead would make this mode the trajectory
    mode again (the bases are linear), and for Bezier it would replace the control points by
    points of the curve, which shrinks the nominal each iteration.

    assumed_delay_steps d > 0 (trajectory mode): the plant applies each action d control steps after
    it is chosen, so the actions for the next d steps were sent already. Those are the nominal's
    first d steps (each iteration returns step d and then shifts by one), so every sample keeps them
    unperturbed, the rollouts see what the plant will do before the new action lands, and the
    action returned is step d of the update. Nothing else is kept: the checkpointed nominal carries
    the pending actions. At the start the planner assumes the initial trajectory is pending, where a
    delayed plant (mppi_torch.sim.disturbances) repeats the first action it gets.
    The plan then reaches only H - d steps past the actions sent; a horizon lengthened by d keeps
    the undelayed look-ahead (the delay-aware study in docs/results/ measures both).
    delay_sampling says where the sampler's knots lie then: 'horizon' spreads them over all H steps
    and overwrites the first d, so a sample's free part need not start where the sent actions end
    (a jump at step d, for splines a knot's worth of noise); 'after_sent' spreads them over steps
    d-1..H-1 (``window_sampler``, the same strategy over H-d+1 steps) with the knot at step d-1,
    the last action sent, held, so every sample continues from it. The price is a limit on how far
    the action sent can move per iteration: step d carries only the window basis' weight at its
    step 1 of the knot noise (std 0.26 sigma for CubicSpline-k4, 0.08 for Bezier-cp4 at H = 40,
    d = 4), so the action sent changes more slowly from one iteration to the next. For Normal the
    two differ only in which draws go where.

    sample_around (trajectory mode) says what the knot noise perturbs: 'knots', the paper's
    sampler, reads the knots off the nominal and samples the curve through them, so a basis that
    does not reproduce the nominal from its knots replaces it by its own curve every iteration
    (for Bezier a smoothed, shrunk copy, exact only at the end points: at step 0, the action the
    paper's planner sends, but not at the step d a delay-aware planner sends); 'nominal' adds the
    interpolated noise to the nominal itself (`Sampler.perturb`), so the update moves the nominal
    only by the weighted noise, and the step a delay-aware planner sends is the nominal's own.
    """

    def __init__(self, sampler: Sampler, config: MPPIConfig, shift_steps: float = 1.0) -> None:
        """shift_steps: how far the warm start moves the nominal after each control step, in
        planning steps: 1 when the planner steps at the control period, control period / planning
        timestep for a coarser planner (`shift_trajectory`; no delay may be assumed then)."""
        config.validate()
        if not 0 < shift_steps <= 1:
            raise ValueError(f"shift_steps={shift_steps} must be in (0, 1]: a control period is at most one planning step")
        if shift_steps != 1 and config.assumed_delay_steps:
            raise ValueError(f"assumed_delay_steps={config.assumed_delay_steps} needs a planner stepping at the control "
                             f"period (shift_steps=1, got {shift_steps})")
        self.sampler = sampler
        self.config = config
        self.shift_steps = float(shift_steps)
        if config.assumed_delay_steps >= sampler.horizon:
            raise ValueError(
                f"assumed_delay_steps={config.assumed_delay_steps} must be below the horizon H={sampler.horizon}: "
                "the plan needs a step after the actions already sent"
            )
        self.window_sampler: Sampler | None = None  # delay_sampling 'after_sent': horizon H - d + 1
        if config.assumed_delay_steps and config.delay_sampling == "after_sent":
            window = sampler.horizon - config.assumed_delay_steps + 1
            try:
                self.window_sampler = sampler.with_horizon(window, hold_first_knot=True)
            except ValueError as error:
                raise ValueError(
                    f"delay_sampling='after_sent' with assumed_delay_steps={config.assumed_delay_steps} leaves the "
                    f"{window} steps from the last action sent on for {sampler.label}'s knots: {error}"
                ) from None
        self.nominal: torch.Tensor | None = None  # (B, H, m) or (B, K, m)

    def reset(self, initial: torch.Tensor, batch_size: int) -> None:
        """Start from a constant or full initial trajectory: initial (m,) or (H, m) or (B, H, m)."""
        H, m = self.sampler.horizon, self.sampler.action_dim
        trajectory = torch.as_tensor(initial).expand(batch_size, H, m).clone()
        trajectory = self.sampler.clip(trajectory)
        self.nominal = self.sampler.fit_knots(trajectory) if self.config.nominal_mode == "knots" else trajectory

    def nominal_trajectory(self) -> torch.Tensor:
        """The nominal as a clipped (B, H, m) trajectory."""
        self._require_reset()
        if self.config.nominal_mode == "knots":
            return self.sampler.clip(self.sampler.interpolate(self.nominal))
        return self.nominal

    def sample(self, generator: torch.Generator | Sequence[torch.Generator] | None = None, sigma: torch.Tensor | None = None) -> SampleBatch:
        """Draw N samples per controller around the nominal: controls (B, N, H, m).

        With assumed_delay_steps d the first d steps of every sample are the actions already sent;
        ``knots`` and ``noise`` stay the sampler's -- with delay_sampling 'after_sent' the window
        sampler's (B, N, K, m) -- as the trajectory-mode update reads only ``controls``.
        """
        self._require_reset()
        d, N = self.config.assumed_delay_steps, self.config.num_samples
        if self.config.nominal_mode == "knots":  # validate() keeps delays out of this mode
            return self.sampler.sample(self.nominal, N, generator, sigma)
        # after_sent: the window sampler draws steps d-1..H-1, from the last action sent on
        sampler, first = self.noise_sampler, (d - 1 if self.window_sampler is not None else 0)
        free = self.nominal[:, first:]
        if self.config.sample_around == "nominal":
            batch = sampler.perturb(free, N, generator, sigma)
        else:
            batch = sampler.sample(sampler.knots_of(free), N, generator, sigma)
        if first:
            B = batch.controls.shape[0]
            sent = self.nominal[:, None, :first].expand(B, N, first, self.sampler.action_dim)
            return SampleBatch(torch.cat([sent, batch.controls], dim=2), batch.knots, batch.noise)
        if d:  # in place: the sampler's controls are a fresh tensor, and this runs every iteration
            batch.controls[:, :, :d] = self.nominal[:, None, :d]
        return batch

    @property
    def noise_sampler(self) -> Sampler:
        """The sampler whose noise the samples carry (its noise_scale_for is the one that applies)."""
        return self.window_sampler if self.window_sampler is not None else self.sampler

    def update(self, batch: SampleBatch, costs: torch.Tensor, active: torch.Tensor | None = None) -> torch.Tensor:
        """Weight the samples by their costs (B, N), update and shift the nominal.

        active: optional (B,) bool; inactive controllers (finished episodes), and rows with no
        finite cost, skip the weighted update; their nominal is still shifted by one step.
        Returns the updated trajectory's first action (B, m), to be applied to the plant (with
        assumed_delay_steps d, its step d: the first action not sent yet).
        """
        self._require_reset()
        samples = tuple(batch.controls.shape[:2])  # (B, N)
        if tuple(costs.shape) != samples:
            raise ValueError(f"costs must be (B, N) = {samples}, one per sample of the batch; got {tuple(costs.shape)}")
        if active is not None and tuple(active.shape) != samples[:1]:
            raise ValueError(f"active must be (B,) = {samples[:1]}, one flag per controller; got {tuple(active.shape)}")
        weights = mppi_weights(costs, self.config.temperature, self.config.weighting)
        has_weight = weights.sum(dim=1) > 0
        keep = ~has_weight if active is None else (~has_weight | ~active)
        if self.config.nominal_mode == "knots":
            updated = self.nominal + weighted_mean(weights, batch.knots - self.nominal.unsqueeze(1))
            updated = torch.where(keep[:, None, None], self.nominal, updated)
            trajectory = self.sampler.clip(self.sampler.interpolate(updated))
            self.nominal = self.sampler.fit_knots(shift_trajectory(trajectory, self.shift_steps))
        else:
            trajectory = self.nominal + weighted_mean(weights, batch.controls - self.nominal.unsqueeze(1))
            trajectory = self.sampler.clip(torch.where(keep[:, None, None], self.nominal, trajectory))
            self.nominal = shift_trajectory(trajectory, self.shift_steps)
        return trajectory[:, self.config.assumed_delay_steps]

    def state_dict(self) -> dict[str, torch.Tensor]:
        """What the controller carries between iterations: the nominal (B, H, m) or (B, K, m)."""
        self._require_reset()
        return {"nominal": self.nominal.detach().clone()}

    def load_state_dict(self, state: dict[str, torch.Tensor]) -> None:
        """Continue from `state_dict()`'s output (after `reset` with the same batch size)."""
        self._require_reset()
        nominal = state["nominal"]
        require_shape("nominal", nominal.shape, self.nominal.shape)
        self.nominal = nominal.to(device=self.nominal.device, dtype=self.nominal.dtype)

    def _require_reset(self) -> None:
        if self.nominal is None:
            raise RuntimeError("call MPPIController.reset(initial, batch_size) before sampling")
