"""The optimizers inside the shell: each update rule's maths, its state, and that every one works
with every sampler in both nominal spaces, in mixed lockstep batches, and through checkpoints."""

import json
import math

import numpy as np
import pytest
import torch

from mppi_torch.compose import compose_config, sampler_config
from mppi_torch.config import ConfigError, MPPIConfig, OptimizerConfig
from mppi_torch.controller import SamplingController
from mppi_torch.episode import EpisodeSpec, run_episodes
from mppi_torch.optimizers import (CEM, DIAL, MPPI, AdaptiveCovariance, PredictiveSampling, make_optimizer,
                                   optimizer_class, registered_optimizers)
from mppi_torch.optimizers.dial import normalized_cost_weights
from mppi_torch.rows import result_row
from mppi_torch.samplers import make_sampler

from conftest import batched_and_alone, killed_then_resumed

BUILT_IN = ("mppi", "predictive", "cem", "dial", "adaptive_cov")
SAMPLERS = (("cubic", 4), ("cubic", 8), ("bezier", 4), ("linear", 10), ("normal", None), ("mppi_torch.samplers.zoh.ZOHSampler", 4))
SIGMA = 0.1
TARGET = torch.linspace(-0.5, 0.5, 12, dtype=torch.float64)


def _controller(name, sampler="cubic", knots=4, N=30, mode="trajectory", **params):
    cfg = MPPIConfig(num_samples=N, nominal_mode=mode)
    s = make_sampler(sampler, 20, [SIGMA] * 12, [-2.0] * 12, [2.0] * 12, num_knots=knots)
    return SamplingController(s, cfg, optimizer=make_optimizer(name, cfg, **params))


def _tracking_cost(controls):
    """(B, N, H, m) -> (B, N): squared distance of every step to a fixed target."""
    return (controls - TARGET).square().sum(dim=(2, 3))


def _control_steps(ctrl, steps, seed=0, B=2):
    """Run `steps` control steps on the tracking cost; per step the nominal's mean cost before its
    rounds and after them (before the warm-start shift, which is the shell's, not the optimizer's)."""
    gens = [torch.Generator().manual_seed(seed + b) for b in range(B)]
    costs = []
    for _ in range(steps):
        before = float(_tracking_cost(ctrl.nominal_trajectory()[:, None]).mean())
        for iteration in range(ctrl.iterations):
            batch = ctrl.sample(gens, iteration=iteration)
            ctrl.refine(batch, _tracking_cost(batch.controls))
        costs.append((before, float(_tracking_cost(ctrl.nominal_trajectory()[:, None]).mean())))
        ctrl.advance()
    return costs


def test_every_built_in_optimizer_is_known_by_name_and_class_path():
    assert set(BUILT_IN) <= set(registered_optimizers())
    for name in BUILT_IN:
        cls = optimizer_class(name)
        assert optimizer_class(f"{cls.__module__}.{cls.__name__}") is cls
    with pytest.raises(ValueError, match=r"unknown optimizer 'annealed'; choose one of .*class path"):
        optimizer_class("annealed")


@pytest.mark.parametrize("name", BUILT_IN)
@pytest.mark.parametrize("sampler,knots", SAMPLERS)
@pytest.mark.parametrize("mode", ["trajectory", "knots"])
def test_every_optimizer_improves_a_tracking_cost_with_every_sampler(name, sampler, knots, mode):
    ctrl = _controller(name, sampler, knots, mode=mode)
    ctrl.reset(torch.zeros(12, dtype=torch.float64), batch_size=2)
    costs = np.array(_control_steps(ctrl, 12))
    assert np.all(np.isfinite(costs))
    assert np.mean(costs[:, 1] / costs[:, 0]) < 0.995, costs  # the update improves on the nominal it was given
    if ctrl.optimizer.includes_nominal and name != "dial":  # the nominal is a candidate: never worse
        assert np.all(costs[:, 1] <= costs[:, 0]), costs


def test_predictive_sampling_keeps_the_nominal_as_sample_zero_and_never_gets_worse():
    ctrl = _controller("predictive", "bezier")  # Bezier: the curve through its knots is not the nominal
    ctrl.reset(torch.full((12,), 0.3, dtype=torch.float64), batch_size=2)
    gens = [torch.Generator().manual_seed(b) for b in range(2)]
    for _ in range(5):
        before = ctrl.nominal.clone()
        batch = ctrl.sample(gens)
        torch.testing.assert_close(batch.controls[:, 0], before, rtol=0, atol=0)
        assert torch.all(batch.noise[:, 0] == 0)
        costs = _tracking_cost(batch.controls)
        ctrl.refine(batch, costs)
        best = costs.argmin(dim=1)
        torch.testing.assert_close(ctrl.nominal, batch.controls[torch.arange(2), best], rtol=0, atol=0)
        assert torch.all(_tracking_cost(ctrl.nominal[:, None]) <= _tracking_cost(before[:, None]))


def test_cem_refits_mean_and_spread_from_the_elites_smoothed_and_bounded():
    ctrl = _controller("cem", elite_fraction=0.2, std_smoothing=0.5, std_floor=0.2, std_ceiling=2.0)
    ctrl.reset(torch.zeros(12, dtype=torch.float64), batch_size=1)
    cem: CEM = ctrl.optimizer
    assert cem.num_elites == 6 and torch.all(cem.relative_std == 1)
    batch = ctrl.sample(torch.Generator().manual_seed(0))
    costs = _tracking_cost(batch.controls)
    ctrl.refine(batch, costs)
    elites = costs[0].argsort()[:6]
    torch.testing.assert_close(ctrl.nominal[0], batch.controls[0, elites].mean(dim=0))
    spread = batch.noise[0, elites].std(dim=0, unbiased=False) / SIGMA
    torch.testing.assert_close(cem.relative_std[0], (0.5 * 1 + 0.5 * spread).clamp(0.2, 2.0))
    # the next draw is the sampler's noise scaled by the learned spread, from the same stream
    gen, twin = torch.Generator().manual_seed(5), torch.Generator().manual_seed(5)
    drawn = ctrl.sample(gen).noise
    plain = ctrl.sampler.draw_noise(ctrl.nominal, 30, twin, None)
    torch.testing.assert_close(drawn, plain * cem.relative_std[:, None])


def test_cem_leaves_inactive_rows_and_their_spread_alone():
    ctrl = _controller("cem")
    ctrl.reset(torch.zeros(12, dtype=torch.float64), batch_size=2)
    batch = ctrl.sample([torch.Generator().manual_seed(b) for b in range(2)])
    before, spread = ctrl.nominal.clone(), ctrl.optimizer.relative_std.clone()
    ctrl.refine(batch, _tracking_cost(batch.controls), active=torch.tensor([True, False]))
    torch.testing.assert_close(ctrl.nominal[1], before[1], rtol=0, atol=0)
    torch.testing.assert_close(ctrl.optimizer.relative_std[1], spread[1], rtol=0, atol=0)
    assert not torch.equal(ctrl.optimizer.relative_std[0], spread[0])


def test_dial_anneals_over_iterations_and_toward_the_start_with_its_first_knot_held():
    dial = DIAL(num_samples=30)
    assert (dial.iterations(first=True), dial.iterations(first=False), dial.samples_per_iteration) == (10, 2, 15)
    like = torch.zeros(1, dtype=torch.float64)
    expected = [0.0, 0.9 ** 2, 0.9, 1.0]
    torch.testing.assert_close(dial.knot_scale(4, 0, like)[:, 0], torch.tensor(expected, dtype=torch.float64))
    torch.testing.assert_close(dial.knot_scale(4, 3, like)[:, 0], 0.5 ** 3 * torch.tensor(expected, dtype=torch.float64))
    ctrl = _controller("dial")
    ctrl.reset(torch.zeros(12, dtype=torch.float64), batch_size=1)
    assert ctrl.iterations == 10
    batch = ctrl.sample(torch.Generator().manual_seed(0), iteration=1)
    assert batch.controls.shape[1] == 15 and torch.all(batch.noise[:, :, 0] == 0) and torch.all(batch.noise[:, 0] == 0)
    ctrl.refine(batch, _tracking_cost(batch.controls))
    ctrl.advance()
    assert ctrl.iterations == 2


def test_dial_weights_are_a_softmax_of_costs_over_their_spread():
    costs = torch.tensor([[1.0, 2.0, 4.0, float("inf")], [3.0, 3.0, 3.0, 3.0]], dtype=torch.float64)
    w = normalized_cost_weights(costs, 0.5)
    finite = costs[0, :3]
    expected = torch.softmax(-(finite - finite.min()) / (finite.std(unbiased=False) * 0.5), dim=0)
    torch.testing.assert_close(w[0, :3], expected)
    assert w[0, 3] == 0 and torch.allclose(w[1], torch.full((4,), 0.25, dtype=torch.float64))
    assert torch.all(normalized_cost_weights(torch.full((1, 3), float("nan"), dtype=torch.float64), 0.5) == 0)


def test_adaptive_covariance_is_cma_rank_mu_and_learns_which_knot_directions_pay():
    ctrl = _controller("adaptive_cov", N=30, learning_rate=0.3, prior_weight=0.05)
    ctrl.reset(torch.zeros(12, dtype=torch.float64), batch_size=1)
    opt: AdaptiveCovariance = ctrl.optimizer
    batch = ctrl.sample(torch.Generator().manual_seed(0))
    costs = _tracking_cost(batch.controls)
    old = opt.cov.clone()
    ctrl.refine(batch, costs)
    best = costs[0].argsort()[:15]
    w = math.log(15.5) - torch.log(torch.arange(1, 16, dtype=torch.float64))
    w = w / w.sum()
    y = batch.noise[0, best] / SIGMA  # (mu, K, m)
    for joint in (0, 7):
        direct = (w[:, None, None] * y[:, :, joint, None] * y[:, None, :, joint]).sum(dim=0)
        # the prior is the initial covariance, the sampler's own: here the old one
        torch.testing.assert_close(opt.cov[0, joint], 0.65 * old[0, joint] + 0.3 * direct + 0.05 * old[0, joint])
    # a cost on one knot combination (knots 1 and 2 of every joint moving apart) shrinks its variance
    ctrl = _controller("adaptive_cov", N=30)
    ctrl.reset(torch.zeros(12, dtype=torch.float64), batch_size=1)
    gen = torch.Generator().manual_seed(1)
    for _ in range(40):
        batch = ctrl.sample(gen)
        ctrl.refine(batch, (batch.knots[:, :, 1] - batch.knots[:, :, 2]).square().sum(dim=-1))
    cov = ctrl.optimizer.cov[0]
    apart = cov[:, 1, 1] + cov[:, 2, 2] - 2 * cov[:, 1, 2]
    together = cov[:, 1, 1] + cov[:, 2, 2] + 2 * cov[:, 1, 2]
    assert torch.all(apart < 0.5 * together), (apart, together)
    assert torch.all(torch.linalg.eigvalsh(cov) > 0)


def test_a_full_adaptive_covariance_couples_joints():
    ctrl = _controller("adaptive_cov", covariance="full")
    ctrl.reset(torch.zeros(12, dtype=torch.float64), batch_size=2)
    assert tuple(ctrl.optimizer.cov.shape) == (2, 1, 48, 48)
    _control_steps(ctrl, 3)
    assert ctrl.optimizer.cov[0, 0, 0, 1].abs() > 0  # knot 0 of joints 0 and 1


@pytest.mark.parametrize("name", ["cem", "adaptive_cov", "dial"])
def test_optimizer_state_round_trips_through_the_controller_state(name):
    ctrl = _controller(name)
    ctrl.reset(torch.zeros(12, dtype=torch.float64), batch_size=2)
    _control_steps(ctrl, 2)
    state = ctrl.state_dict()
    fresh = _controller(name)
    fresh.reset(torch.zeros(12, dtype=torch.float64), batch_size=2)
    fresh.load_state_dict(state)
    assert fresh.iterations == ctrl.iterations and fresh.steps_planned.tolist() == [2, 2]
    for key, value in state.items():
        if key.startswith("optimizer."):
            torch.testing.assert_close(getattr(fresh.optimizer, key.partition(".")[2]), value, rtol=0, atol=0)
    assert _control_steps(fresh, 2, seed=7) == _control_steps(ctrl, 2, seed=7)


def test_optimizer_settings_that_do_not_fit_are_one_line_config_errors():
    with pytest.raises(ConfigError, match=r"mppi.temperature=0.3 does not apply to optimizer 'cem'"):
        compose_config(["optimizer=cem", "mppi.temperature=0.3"])
    with pytest.raises(ConfigError, match=r"must be a multiple of DIAL's 2 iterations"):
        compose_config(["optimizer=dial", "mppi.num_samples=31"])
    with pytest.raises(ConfigError, match=r"optimizer \(CEM\): elite_fraction=0.01 of N=30 keeps 1 elite"):
        compose_config(["optimizer=cem", "optimizer.params.elite_fraction=0.01"])
    with pytest.raises(ConfigError, match=r"optimizer.params.temperature: PredictiveSampling \(predictive\) has no "
                                          r"parameter 'temperature'; it takes none"):
        compose_config(["optimizer=predictive", "+optimizer.params.temperature=2"])
    with pytest.raises(ConfigError, match=r"optimizer._target_='their_pkg.Missing' cannot be imported"):
        compose_config(["optimizer._target_=their_pkg.Missing"])
    with pytest.raises(ConfigError, match=r"covariance='diag'; valid: \['per_joint', 'full'\]"):
        compose_config(["optimizer=adaptive_cov", "optimizer.params.covariance=diag"])
    with pytest.raises(ConfigError, match=r"prior_weight=0.0 must be in \(0, 1\)"):
        compose_config(["optimizer=adaptive_cov", "optimizer.params.prior_weight=0.0"])


@pytest.mark.parametrize("name", BUILT_IN)
def test_the_actions_already_sent_stay_exactly_as_sent(name):
    """Every sample keeps the sent steps, so every update must too: CEM's plain mean of equal float
    values need not return them bit for bit, and the shell restores them."""
    ctrl = _controller(name, N=30)
    ctrl.reset(torch.linspace(-0.3, 0.3, 12, dtype=torch.float64) / 7, batch_size=2)
    ctrl.sent_steps = 3
    gen = torch.Generator().manual_seed(0)
    for _ in range(3):
        sent = ctrl.nominal[:, :3].clone()
        for iteration in range(ctrl.iterations):
            batch = ctrl.sample(gen, iteration=iteration)
            ctrl.refine(batch, _tracking_cost(batch.controls))
        assert torch.equal(ctrl.nominal[:, :3], sent)
        ctrl.advance_plan(1)


def test_rows_and_labels_name_the_optimizer_and_mppi_rows_keep_the_papers_label():
    default = compose_config([])
    row = result_row(default, default.sampler, 0, 1)
    assert (row["method"], row["optimizer"], row["iterations"]) == ("CubicSpline-k4", "mppi", 1)
    dial = compose_config(["optimizer=dial", "sampler=zoh"])
    row = result_row(dial, dial.sampler, 0, 1)
    assert (row["method"], row["optimizer"], row["iterations"], row["N"]) == ("DIAL / ZOH-k4", "dial", 2, 30)
    old_floor = compose_config(["optimizer=cem", "planner=impratio10", "optimizer.params.std_floor=0.2"])
    assert result_row(old_floor, old_floor.sampler, 0, 1)["method"] == "CEM / CubicSpline-k4 (planner=impratio10)"
    # the default floor is 1 now; its label is still the one rows at floor 1 carried before, so they pool
    cem = compose_config(["optimizer=cem"])
    row = result_row(cem, cem.sampler, 0, 1)
    assert row["method"] == "CEM / CubicSpline-k4 (std_floor=1)"
    assert json.loads(row["optimizer_params"]) == {"elite_fraction": 0.2, "std_ceiling": 2.0, "std_floor": 1.0,
                                                   "std_smoothing": 0.5}


def test_mixed_optimizers_in_one_batch_equal_each_episode_alone():
    cfg = compose_config(["max_steps=6", "mppi.num_samples=8", "mppi.horizon=12", "backend.nthread=1"])
    dial = OptimizerConfig("mppi_torch.optimizers.DIAL", {"iterations": 2, "initial_iterations": 3})
    specs = [EpisodeSpec(0), EpisodeSpec(1, sampler_config("normal"), dial),
             EpisodeSpec(0, sampler_config("bezier"), OptimizerConfig("mppi_torch.optimizers.CEM")),
             EpisodeSpec(2, None, OptimizerConfig("mppi_torch.optimizers.AdaptiveCovariance")),
             EpisodeSpec(0, None, OptimizerConfig("mppi_torch.optimizers.PredictiveSampling"))]
    for batched, alone in batched_and_alone(cfg, specs):
        assert batched.optimizer == alone.optimizer
        for name in ("qpos", "ctrl"):
            np.testing.assert_array_equal(batched.trace[name], alone.trace[name], err_msg=name)


def test_a_killed_cem_and_dial_batch_resumes_bit_for_bit(tmp_path):
    cfg = compose_config(["max_steps=8", "mppi.num_samples=10", "mppi.horizon=10", "sampler.num_knots=3",
                          "backend.nthread=1", "optimizer=cem"])
    dial = OptimizerConfig("mppi_torch.optimizers.DIAL", {"iterations": 2, "initial_iterations": 3})
    episodes = [EpisodeSpec(0), EpisodeSpec(1, None, dial)]
    uninterrupted = run_episodes(cfg, episodes)
    resumed, saved = killed_then_resumed(cfg, episodes, 4, tmp_path / "checkpoint.pt")
    assert saved["step"] == 4 and any(key.startswith("optimizer.") for key in saved["groups"][0]["controller"])
    for r, u in zip(resumed, uninterrupted):
        np.testing.assert_array_equal(r.trace["qpos"], u.trace["qpos"])


@pytest.mark.gpu
def test_mixed_optimizers_run_on_the_warp_backend():
    if not torch.cuda.is_available():
        pytest.skip("needs CUDA")
    cfg = compose_config(["backend=warp", "max_steps=5", "mppi.num_samples=8", "mppi.horizon=10"])
    specs = [EpisodeSpec(0), EpisodeSpec(0, None, OptimizerConfig("mppi_torch.optimizers.CEM")),
             EpisodeSpec(0, sampler_config("normal"), OptimizerConfig("mppi_torch.optimizers.DIAL",
                                                                      {"iterations": 2, "initial_iterations": 2}))]
    for result in run_episodes(cfg, specs):
        assert result.metrics.steps_run == 5 and np.all(np.isfinite(result.trace["qpos"]))
