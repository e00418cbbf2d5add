"""MPPI weights and update, in isolation, on a small linear toy system (no physics here)."""

import pytest
import torch

from mppi_torch.mppi import MPPIConfig, MPPIController, mppi_weights, shift_trajectory
from mppi_torch.samplers import make_sampler


@pytest.mark.parametrize("weighting", ["softmax", "minmax"])
def test_weights_sum_to_one_and_are_nonnegative(weighting):
    costs = torch.rand(4, 50, generator=torch.Generator().manual_seed(0), dtype=torch.float64) * 100
    w = mppi_weights(costs, 0.7, weighting)
    torch.testing.assert_close(w.sum(dim=1), torch.ones(4, dtype=torch.float64))
    assert (w >= 0).all()


@pytest.mark.parametrize("weighting", ["softmax", "minmax"])
def test_small_temperature_picks_the_argmin(weighting):
    costs = torch.tensor([[3.0, 1.0, 2.0, 1.5], [0.2, 0.1, 0.3, 0.4]], dtype=torch.float64)
    w = mppi_weights(costs, 1e-4, weighting)
    torch.testing.assert_close(w, torch.nn.functional.one_hot(costs.argmin(dim=1), 4).to(w.dtype))


def test_softmax_weights_invariant_to_constant_shift():
    costs = torch.randn(3, 20, generator=torch.Generator().manual_seed(1), dtype=torch.float64)
    torch.testing.assert_close(mppi_weights(costs, 0.5), mppi_weights(costs + 1234.5, 0.5))


def test_minmax_weights_invariant_to_shift_and_scale():
    costs = torch.randn(3, 20, generator=torch.Generator().manual_seed(2), dtype=torch.float64)
    torch.testing.assert_close(mppi_weights(costs, 0.1, "minmax"), mppi_weights(7.0 * costs + 3.0, 0.1, "minmax"))


def test_nonfinite_costs_get_zero_weight_and_all_bad_row_keeps_nominal():
    costs = torch.tensor([[1.0, float("nan"), 2.0], [float("inf"), float("nan"), float("inf")]])
    w = mppi_weights(costs, 1.0)
    assert w[0, 1] == 0 and torch.isclose(w[0].sum(), torch.tensor(1.0))
    assert (w[1] == 0).all()


def test_large_temperature_gives_uniform_weights():
    costs = torch.tensor([[1.0, 2.0, 3.0, 4.0]])
    torch.testing.assert_close(mppi_weights(costs, 1e9), torch.full((1, 4), 0.25))


def test_bad_weighting_and_temperature_rejected():
    with pytest.raises(ValueError, match="choose one of"):
        mppi_weights(torch.zeros(1, 2), 1.0, "boltzmann")
    with pytest.raises(ValueError, match="lambda"):
        mppi_weights(torch.zeros(1, 2), -1.0)


def test_shift_repeats_last_step():
    traj = torch.arange(5.0).reshape(1, 5, 1)
    assert shift_trajectory(traj).flatten().tolist() == [1.0, 2.0, 3.0, 4.0, 4.0]


def toy_cost(controls, x0=1.0, target=0.0):
    """Linear system x_{t+1} = 0.9 x_t + 0.1 u_t (one state per action dim), quadratic cost."""
    B, N, H, m = controls.shape
    x = torch.full((B, N, m), x0, dtype=controls.dtype)
    cost = torch.zeros(B, N, dtype=controls.dtype)
    for t in range(H):
        x = 0.9 * x + 0.1 * controls[:, :, t]
        cost = cost + ((x - target) ** 2).sum(-1) + 1e-3 * (controls[:, :, t] ** 2).sum(-1)
    return cost


@pytest.mark.parametrize("name,k", [("normal", None), ("cubic", 4), ("bezier", 4), ("linear", 5)])
@pytest.mark.parametrize("mode", ["trajectory", "knots"])
@pytest.mark.parametrize("weighting", ["softmax", "minmax"])
def test_update_lowers_the_cost_on_a_linear_toy_system(name, k, mode, weighting):
    H, m = 20, 2
    sampler = make_sampler(name, H, [0.5] * m, [-10.0] * m, [10.0] * m, num_knots=k)
    temperature = 1.0 if weighting == "softmax" else 0.1
    ctrl = MPPIController(sampler, MPPIConfig(num_samples=64, temperature=temperature, weighting=weighting, nominal_mode=mode))
    ctrl.reset(torch.zeros(m, dtype=torch.float64), batch_size=2)
    gen = torch.Generator().manual_seed(0)
    before = toy_cost(ctrl.nominal_trajectory().unsqueeze(1))
    for _ in range(15):
        batch = ctrl.sample(gen)
        ctrl.update(batch, toy_cost(batch.controls))
    after = toy_cost(ctrl.nominal_trajectory().unsqueeze(1))
    assert (after < 0.8 * before).all(), f"cost did not drop enough: before {before.tolist()} after {after.tolist()}"


def test_inactive_controllers_keep_their_nominal():
    sampler = make_sampler("normal", 5, [1.0], [-10.0], [10.0])
    ctrl = MPPIController(sampler, MPPIConfig(num_samples=8, temperature=1.0, weighting="softmax"))
    ctrl.reset(torch.zeros(1, dtype=torch.float64), batch_size=2)
    batch = ctrl.sample(torch.Generator().manual_seed(0))
    ctrl.update(batch, torch.rand(2, 8, dtype=torch.float64), active=torch.tensor([True, False]))
    assert (ctrl.nominal[1] == 0).all() and (ctrl.nominal[0] != 0).any()


def test_trajectory_mode_update_is_eq3_for_unclipped_normal():
    sampler = make_sampler("normal", 6, [0.3, 0.3], [-100.0] * 2, [100.0] * 2)
    ctrl = MPPIController(sampler, MPPIConfig(num_samples=10, temperature=0.5, weighting="softmax"))
    start = torch.randn(1, 6, 2, generator=torch.Generator().manual_seed(3), dtype=torch.float64)
    ctrl.reset(start, batch_size=1)
    batch = ctrl.sample(torch.Generator().manual_seed(4))
    costs = torch.rand(1, 10, generator=torch.Generator().manual_seed(5), dtype=torch.float64)
    first = ctrl.update(batch, costs)
    w = torch.softmax(-costs / 0.5, dim=1)
    expected = start + (w[:, :, None, None] * batch.noise).sum(1)
    torch.testing.assert_close(first, expected[:, 0])
    torch.testing.assert_close(ctrl.nominal, shift_trajectory(expected))


def test_config_validation_messages():
    with pytest.raises(ValueError, match="num_samples N"):
        MPPIConfig(num_samples=0).validate()
    with pytest.raises(ValueError, match="nominal_mode"):
        MPPIConfig(nominal_mode="spline").validate()
