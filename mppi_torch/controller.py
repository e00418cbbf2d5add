"""The receding-horizon shell around an optimizer: nominal, samples, warm start.

`SamplingController` keeps B controllers' nominal between control steps and does everything that
is the same for every update rule (`mppi_torch.optimizers`): where the nominal lives (knots or a
trajectory), what the knot noise perturbs, the actions already sent under an assumed delay, the
warm-start shift, clipping. An optimizer decides only the distribution of the noise and how the
costs move the nominal. Shapes: B controllers, N samples, H horizon, K knots, m action dimensions.
"""

from __future__ import annotations

from typing import Sequence

import torch

from .config import MPPIConfig
from .optimizers import MPPI, Optimizer
from .samplers import SampleBatch, Sampler
from .shapes import require_shape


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


class SamplingController:
    """B sampling-based controllers sharing one sampler and one update rule (an `Optimizer`, MPPI by
    default); keeps the nominal between control steps.

    A control step is `iterations` rounds of `sample` (N / iterations samples each, ``ask``), the
    rollouts' costs, and `refine` (``tell``); then `advance` returns the action and warm-starts
    the nominal. `update` is `refine` then `advance`, the whole step of a one-round optimizer.

    nominal_mode 'trajectory' (the paper): the nominal is a full (B, H, m) trajectory, knots are
    read off it every iteration and the update works on the sampled (clipped) trajectories; for MPPI
    u_bar <- u_bar + sum_k w_k (u_k - u_bar), which for the Normal sampler without clipping is exactly
    eq. 3's u_bar + sum_k w_k eps_k.
    nominal_mode 'knots': the nominal lives in knot space (B, K, m); the update works on the
    perturbed knots, and the warm start is the least-squares fit of the knots to the shifted
    (clipped) trajectory. Re-reading the knot steps instead would make this mode the trajectory
    mode again (the bases are linear), and for Bezier it would replace the control points by
    points of the curve, which shrinks the nominal each iteration.

    assumed_delay_steps d > 0 (trajectory mode): the plant applies each action d control steps after
    it is chosen, so the actions for the next d steps were sent already. Those are the nominal's
    first d steps (each control step returns step d and then shifts by one), so every sample keeps
    them unperturbed, the rollouts see what the plant will do before the new action lands, and the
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

    An optimizer with ``includes_nominal`` gets the nominal itself as sample 0 of every round (its
    controls are the nominal trajectory, its knots the nominal's, its noise zero).
    """

    def __init__(self, sampler: Sampler, config: MPPIConfig, shift_steps: float = 1.0,
                 optimizer: Optimizer | None = None) -> None:
        """shift_steps: how far the warm start moves the nominal after each control step, in
        planning steps: 1 when the planner steps at the control period, control period / planning
        timestep for a coarser planner (`shift_trajectory`; no delay may be assumed then).
        optimizer: the update rule (default: MPPI with the config's temperature and weighting); its
        budget is config.num_samples rollouts per control step."""
        config.validate()
        if not 0 < shift_steps <= 1:
            raise ValueError(f"shift_steps={shift_steps} must be in (0, 1]: a control period is at most one planning step")
        if shift_steps != 1 and config.assumed_delay_steps:
            raise ValueError(f"assumed_delay_steps={config.assumed_delay_steps} needs a planner stepping at the control "
                             f"period (shift_steps=1, got {shift_steps})")
        self.sampler = sampler
        self.config = config
        self.optimizer = optimizer if optimizer is not None else MPPI.from_settings(config)
        if self.optimizer.num_samples != config.num_samples:
            raise ValueError(f"the optimizer's budget N={self.optimizer.num_samples} differs from the controller's "
                             f"num_samples={config.num_samples}")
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
        # (B,) control steps each controller advanced since it was started (an optimizer may plan an
        # episode's first step longer); per controller, since an episode pool starts them at different steps
        self.steps_planned = torch.zeros(0, dtype=torch.long)
        # the nominal's first steps that are already sent and so kept in every sample: the assumed
        # delay, or (mppi_torch.realtime) the steps the plant executes while a plan is computed
        self.sent_steps = config.assumed_delay_steps

    def reset(self, initial: torch.Tensor, batch_size: int) -> None:
        """Start from a constant or full initial trajectory: initial (m,) or (H, m) or (B, H, m)."""
        H, m = self.sampler.horizon, self.sampler.action_dim
        trajectory = torch.as_tensor(initial).expand(batch_size, H, m).clone()
        trajectory = self.sampler.clip(trajectory)
        self.nominal = self.sampler.fit_knots(trajectory) if self.config.nominal_mode == "knots" else trajectory
        self.optimizer.reset(self.noise_sampler, batch_size, trajectory)
        self.steps_planned = torch.zeros(batch_size, dtype=torch.long)

    @property
    def batch_size(self) -> int:
        """B, the controllers this shell holds (0 before `reset`)."""
        return 0 if self.nominal is None else int(self.nominal.shape[0])

    def row_iterations(self) -> list[int]:
        """(B,) sample-and-refine rounds the coming control step takes for each controller."""
        first, later = self.optimizer.iterations(first=True), self.optimizer.iterations(first=False)
        return [first if planned == 0 else later for planned in self.steps_planned.tolist()]

    @property
    def iterations(self) -> int:
        """Sample-and-refine rounds the coming control step takes (the most any controller needs)."""
        return max(self.row_iterations(), default=self.optimizer.iterations(first=False))

    def keep_and_start(self, keep: Sequence[int], started: int, initial: torch.Tensor) -> None:
        """Keep the controllers at positions ``keep`` (in that order, state untouched) and append
        ``started`` fresh ones started from ``initial`` ((m,) or (H, m)), as `reset` would start them:
        B becomes len(keep) + started.

        An episode pool calls this when episodes end and others take their slots. It goes through
        `state_dict`, so it needs every optimizer state tensor to lead with B (the `Optimizer`
        contract); a fresh controller's state is exactly what `reset` gives it.
        """
        keep = torch.as_tensor(list(keep), dtype=torch.long)
        old = self.state_dict() if self.nominal is not None else None
        fresh = None
        if started:
            self.reset(initial, started)
            fresh = self.state_dict()
        self.reset(initial, len(keep) + started)
        parts = [p for p in ({k: v[keep] for k, v in old.items()} if old is not None and len(keep) else None, fresh)
                 if p is not None]
        if parts:
            self.load_state_dict({k: torch.cat([p[k] for p in parts]) for k in parts[0]})

    @property
    def samples_per_iteration(self) -> int:
        """N / iterations: the samples of one round."""
        return self.optimizer.samples_per_iteration

    def nominal_trajectory(self) -> torch.Tensor:
        """The nominal as a clipped (B, H, m) trajectory."""
        self._require_reset()
        if self.config.nominal_mode == "knots":
            return self.sampler.clip(self.sampler.interpolate(self.nominal))
        return self.nominal

    def sample(self, generator: torch.Generator | Sequence[torch.Generator] | None = None, sigma: torch.Tensor | None = None,
               iteration: int = 0) -> SampleBatch:
        """Draw one round's samples per controller around the nominal: controls (B, N', H, m), N' =
        `samples_per_iteration` (N for a one-round optimizer); iteration counts this control step's rounds.

        With assumed_delay_steps d the first d steps of every sample are the actions already sent;
        ``knots`` and ``noise`` stay the sampler's -- with delay_sampling 'after_sent' the window
        sampler's (B, N', K, m) -- as the trajectory-mode update reads only ``controls``.
        """
        self._require_reset()
        d, N = self.sent_steps, self.samples_per_iteration
        if d and self.config.nominal_mode == "knots":
            raise ValueError(f"{d} steps already sent need nominal_mode='trajectory': a knot nominal cannot keep them")
        if self.config.nominal_mode == "knots":  # validate() keeps delays out of this mode
            noise = self._noise(self.sampler, self.nominal, N, generator, sigma, iteration)
            return self.sampler.sample(self.nominal, N, noise=noise)
        # after_sent: the window sampler draws steps d-1..H-1, from the last action sent on
        sampler, first = self.noise_sampler, (d - 1 if self.window_sampler is not None else 0)
        free = self.nominal[:, first:]
        noise = self._noise(sampler, free, N, generator, sigma, iteration)
        if self.config.sample_around == "nominal":
            batch = sampler.perturb(free, N, noise=noise)
        else:
            batch = sampler.sample(sampler.knots_of(free), N, noise=noise)
        if first:
            B = batch.controls.shape[0]
            sent = self.nominal[:, None, :first].expand(B, N, first, self.sampler.action_dim)
            batch = SampleBatch(torch.cat([sent, batch.controls], dim=2), batch.knots, batch.noise)
        elif d:  # in place: the sampler's controls are a fresh tensor, and this runs every iteration
            batch.controls[:, :, :d] = self.nominal[:, None, :d]
        if self.optimizer.includes_nominal:
            batch.controls[:, 0] = self.nominal
        return batch

    def _noise(self, sampler: Sampler, like: torch.Tensor, num_samples: int, generator, sigma, iteration: int) -> torch.Tensor:
        """The optimizer's knot noise (B, N', K, m), zero for sample 0 where the nominal is a candidate."""
        noise = self.optimizer.draw_noise(sampler, like, num_samples, generator, sigma, iteration)
        if self.optimizer.includes_nominal:
            noise[:, 0] = 0.0
        return noise

    @property
    def noise_sampler(self) -> Sampler:
        """The sampler whose noise the samples carry (its noise_scale_for is the one that applies)."""
        return self.window_sampler if self.window_sampler is not None else self.sampler

    def refine(self, batch: SampleBatch, costs: torch.Tensor, active: torch.Tensor | None = None) -> None:
        """Move the nominal by one round's costs (B, N') through the optimizer (``tell``); no shift.

        active: optional (B,) bool; inactive controllers (finished episodes), and rows with no
        finite cost, keep their nominal (and the optimizer its state).
        """
        self._require_reset()
        samples = tuple(batch.controls.shape[:2])  # (B, N')
        if tuple(costs.shape) != samples:
            raise ValueError(f"costs must be (B, N) = {samples}, one per sample of the batch; got {tuple(costs.shape)}")
        if active is not None and tuple(active.shape) != samples[:1]:
            raise ValueError(f"active must be (B,) = {samples[:1]}, one flag per controller; got {tuple(active.shape)}")
        knots = self.config.nominal_mode == "knots"
        proposal, valid = self.optimizer.update(self.nominal, batch.knots if knots else batch.controls, batch, costs, active)
        keep = ~valid if active is None else (~valid | ~active)
        updated = torch.where(keep[:, None, None], self.nominal, proposal)
        if not knots and self.sent_steps:
            # the actions already sent stay as sent, bit for bit, whatever the update's rounding (a
            # plain mean of equal values, CEM's refit, need not return them exactly)
            updated[:, :self.sent_steps] = self.nominal[:, :self.sent_steps]
        self.nominal = updated if knots else self.sampler.clip(updated)

    def advance(self) -> torch.Tensor:
        """End the control step: the nominal's first action (B, m) to apply to the plant (with
        ``sent_steps`` d, its step d: the first action not sent yet), and the warm start."""
        return self.advance_plan(1)[:, self.sent_steps]

    def advance_plan(self, control_steps: int) -> torch.Tensor:
        """End a plan that the plant follows for ``control_steps`` steps before the next one starts:
        its (B, H, m) clipped trajectory, and the nominal warm-started by that many control steps."""
        self._require_reset()
        shift = self.shift_steps * control_steps
        if self.config.nominal_mode == "knots":
            trajectory = self.sampler.clip(self.sampler.interpolate(self.nominal))
            self.nominal = self.sampler.fit_knots(shift_trajectory(trajectory, shift))
        else:
            trajectory = self.nominal
            self.nominal = shift_trajectory(trajectory, shift)
        self.steps_planned += 1
        return trajectory

    def update(self, batch: SampleBatch, costs: torch.Tensor, active: torch.Tensor | None = None) -> torch.Tensor:
        """`refine` then `advance`: a one-round control step's update, returning the (B, m) action."""
        self.refine(batch, costs, active)
        return self.advance()

    def state_dict(self) -> dict[str, torch.Tensor]:
        """What the controller carries between control steps: the nominal (B, H, m) or (B, K, m), the
        steps planned, and the optimizer's state (under ``optimizer.<name>``)."""
        self._require_reset()
        state = {"nominal": self.nominal.detach().clone(), "steps_planned": self.steps_planned.clone()}
        state.update({f"optimizer.{k}": v for k, v in self.optimizer.state_dict().items()})
        return state

    def load_state_dict(self, state: dict[str, torch.Tensor]) -> None:
        """Continue from `state_dict()`'s output (after `reset` with the same batch size)."""
        self._require_reset()
        nominal = state["nominal"]
        require_shape("nominal", nominal.shape, self.nominal.shape)
        self.nominal = nominal.to(device=self.nominal.device, dtype=self.nominal.dtype)
        planned = state.get("steps_planned", torch.tensor(1))
        # a checkpoint written before the count was per controller holds one number for all
        self.steps_planned = torch.as_tensor(planned, dtype=torch.long).expand(self.nominal.shape[0]).clone()
        self.optimizer.load_state_dict({k.partition(".")[2]: v for k, v in state.items() if k.startswith("optimizer.")})

    def _require_reset(self) -> None:
        if self.nominal is None:
            raise RuntimeError(f"call {type(self).__name__}.reset(initial, batch_size) before sampling")
