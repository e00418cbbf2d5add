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
    with pytest.raises(ValueError, match="lambda=inf must be a finite number > 0"):
        mppi_weights(torch.zeros(1, 2), float("inf"))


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


def test_inactive_controllers_skip_the_update_but_shift():
    sampler = make_sampler("normal", 5, [1.0], [-10.0], [10.0])
    ctrl = MPPIController(sampler, MPPIConfig(num_samples=8, temperature=1.0, weighting="softmax"))
    start = torch.arange(5.0, dtype=torch.float64).reshape(1, 5, 1).expand(2, 5, 1)
    ctrl.reset(start, batch_size=2)
    batch = ctrl.sample(torch.Generator().manual_seed(0))
    first = ctrl.update(batch, torch.rand(2, 8, dtype=torch.float64), active=torch.tensor([True, False]))
    assert ctrl.nominal[1].flatten().tolist() == [1.0, 2.0, 3.0, 4.0, 4.0] and first[1].item() == 0.0
    assert not torch.equal(ctrl.nominal[0], ctrl.nominal[1])


@pytest.mark.parametrize(
    "costs,active,match",
    [
        ((1, 8), None, r"costs must be \(B, N\) = \(2, 8\), one per sample of the batch; got \(1, 8\)"),  # would broadcast
        ((8,), None, r"costs must be \(B, N\) = \(2, 8\)"),
        ((2, 8), (3,), r"active must be \(B,\) = \(2,\), one flag per controller; got \(3,\)"),
    ],
)
def test_update_names_costs_or_flags_of_the_wrong_shape(costs, active, match):
    ctrl = MPPIController(make_sampler("normal", 5, [1.0], [-10.0], [10.0]), MPPIConfig(num_samples=8))
    ctrl.reset(torch.zeros(1), batch_size=2)
    batch = ctrl.sample(torch.Generator().manual_seed(0))
    flags = None if active is None else torch.ones(active, dtype=torch.bool)
    with pytest.raises(ValueError, match=match):
        ctrl.update(batch, torch.rand(costs, dtype=torch.float64), active=flags)


@pytest.mark.parametrize("name,k", [("normal", None), ("cubic", 4), ("cubic", 8), ("bezier", 4), ("linear", 10)])
def test_fit_knots_recovers_the_knots_of_a_trajectory_in_the_span(name, k):
    sampler = make_sampler(name, 40, [0.1] * 3, [-10.0] * 3, [10.0] * 3, num_knots=k)
    knots = torch.randn(2, sampler.num_knots, 3, generator=torch.Generator().manual_seed(6), dtype=torch.float64)
    torch.testing.assert_close(sampler.fit_knots(sampler.interpolate(knots)), knots)


def knots_mode_after_one_noiseless_update(name, mode):
    """(nominal trajectory before, after) one update with sigma = 0 from Bezier/spline knots (1, 4, 1)."""
    sampler = make_sampler(name, 40, [0.0], [-10.0], [10.0], num_knots=4)
    ctrl = MPPIController(sampler, MPPIConfig(num_samples=4, nominal_mode=mode))
    start = sampler.interpolate(torch.tensor([[[0.0], [1.0], [-1.0], [0.0]]], dtype=torch.float64))
    ctrl.reset(start, batch_size=1)
    before = ctrl.nominal_trajectory()
    ctrl.update(ctrl.sample(torch.Generator().manual_seed(0)), torch.zeros(1, 4, dtype=torch.float64))
    return sampler, before, ctrl.nominal_trajectory()


@pytest.mark.parametrize("name", ["cubic", "bezier", "linear"])
def test_knots_mode_warm_start_is_the_least_squares_fit_of_the_shifted_nominal(name):
    sampler, before, after = knots_mode_after_one_noiseless_update(name, "knots")
    shifted = shift_trajectory(before)
    expected = sampler.interpolate(torch.linalg.lstsq(sampler.basis, shifted[0]).solution).unsqueeze(0)
    torch.testing.assert_close(after, expected)


def test_bezier_nominal_shrinks_in_trajectory_mode_and_not_in_knots_mode():
    # trajectory mode reads control points off the curve (the paper's method), so a noiseless
    # update pulls the nominal towards its mean; knots mode keeps the curve's shape
    _, before, traj_mode = knots_mode_after_one_noiseless_update("bezier", "trajectory")
    _, _, knots_mode = knots_mode_after_one_noiseless_update("bezier", "knots")
    peak = before.abs().max()
    assert traj_mode.abs().max() < 0.5 * peak
    assert knots_mode.abs().max() > 0.95 * peak
    shifted = shift_trajectory(before)
    rms = lambda x: x.pow(2).mean().sqrt()  # noqa: E731
    assert rms(knots_mode - shifted) < 0.1 * rms(traj_mode - shifted)


def test_bezier_nominal_keeps_its_shape_when_the_noise_perturbs_the_nominal_itself():
    # sample_around 'nominal': a noiseless update leaves the nominal as it was, then shifts it
    sampler = make_sampler("bezier", 40, [0.0], [-10.0], [10.0], num_knots=4)
    ctrl = MPPIController(sampler, MPPIConfig(num_samples=4, sample_around="nominal"))
    start = sampler.interpolate(torch.tensor([[[0.0], [1.0], [-1.0], [0.0]]], dtype=torch.float64))
    ctrl.reset(start, batch_size=1)
    ctrl.update(ctrl.sample(torch.Generator().manual_seed(0)), torch.zeros(1, 4, dtype=torch.float64))
    torch.testing.assert_close(ctrl.nominal_trajectory(), shift_trajectory(start))


def test_sample_around_is_checked():
    with pytest.raises(ValueError, match=r"sample_around='curve'; valid: \['knots', 'nominal'\]"):
        MPPIConfig(sample_around="curve").validate()
    with pytest.raises(ValueError, match=r"sample_around='nominal' needs nominal_mode='trajectory', got 'knots'"):
        MPPIConfig(sample_around="nominal", nominal_mode="knots").validate()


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


def test_four_knot_spline_and_bezier_share_the_knots_mode_warm_start():
    # both span the cubics on the horizon, so the fit of a shifted trajectory is the same projection;
    # only their noise differs (tests/test_fair_noise.py: polynomial_noise_spectrum)
    cubic, bezier = (make_sampler(name, 40, [0.1], [-10.0], [10.0], num_knots=4) for name in ("cubic", "bezier"))
    trajectory = torch.randn(3, 40, 1, generator=torch.Generator().manual_seed(7), dtype=torch.float64)
    for _ in range(5):
        via_cubic = cubic.interpolate(cubic.fit_knots(shift_trajectory(trajectory)))
        via_bezier = bezier.interpolate(bezier.fit_knots(shift_trajectory(trajectory)))
        torch.testing.assert_close(via_cubic, via_bezier)
        trajectory = via_cubic


def test_repeated_shift_and_fit_amplifies_the_cubic_term_into_an_offset():
    # 40 noiseless warm starts in knots mode: the largest gain is for a mostly cubic input, and it comes
    # out as a near constant (the cubic's extrapolated end, held and refitted)
    from mppi_torch.samplers import discrete_orthonormal_polynomials

    sampler = make_sampler("cubic", 40, [0.1], [-10.0], [10.0], num_knots=4)
    polynomials = torch.from_numpy(discrete_orthonormal_polynomials(40)[:, :4])  # (H, 4)
    trajectory = polynomials.T.unsqueeze(-1).clone()  # (4, H, 1): each degree 0..3 as an input
    for _ in range(40):
        trajectory = sampler.interpolate(sampler.fit_knots(shift_trajectory(trajectory)))
    gain = polynomials.T @ trajectory[..., 0].T  # (4 out, 4 in) in polynomial coordinates
    left, singular_values, right = torch.linalg.svd(gain)
    assert 15.0 < singular_values[0] < 16.5 and singular_values[1] < 2.0
    assert right[0, 3].abs() > 0.95 and left[0, 0].abs() > 0.9
