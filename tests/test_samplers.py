"""Sampler maths against scipy / numpy references, plus shapes, devices, clipping and seeding."""

import re

import numpy as np
import pytest
import torch
from scipy.interpolate import CubicSpline

from mppi_torch.samplers import (
    BezierSampler,
    CubicSplineSampler,
    LinearInterpSampler,
    NormalSampler,
    cubic_spline_basis,
    knot_indices,
    make_sampler,
)

H, M = 40, 12
SIGMA = [0.06, 0.1, 0.1] * 4
WIDE = ([-100.0] * M, [100.0] * M)


def random_knots(num_knots, seed=0):
    gen = torch.Generator().manual_seed(seed)
    return torch.randn(3, num_knots, M, generator=gen, dtype=torch.float64)


@pytest.mark.parametrize("num_knots", [2, 3, 4, 5, 8, 13, 40])
@pytest.mark.parametrize("boundary", ["not-a-knot", "natural", "clamped"])
def test_cubic_spline_matches_scipy(num_knots, boundary):
    sampler = CubicSplineSampler(H, num_knots, SIGMA, *WIDE, boundary=boundary)
    knots = random_knots(num_knots)
    ours = sampler.interpolate(knots).numpy()
    index = knot_indices(H, num_knots)
    theirs = CubicSpline(index, knots.numpy(), axis=1, bc_type=boundary)(np.arange(H))
    np.testing.assert_allclose(ours, theirs, atol=1e-6, rtol=0)


@pytest.mark.parametrize("num_knots", [2, 4, 8])
def test_cubic_spline_passes_through_knots(num_knots):
    sampler = CubicSplineSampler(H, num_knots, SIGMA, *WIDE)
    knots = random_knots(num_knots, seed=1)
    trajectory = sampler.interpolate(knots)
    torch.testing.assert_close(trajectory[:, sampler.knot_index], knots, atol=1e-10, rtol=0)


def test_cubic_basis_reproduces_cubics():
    """A cubic polynomial is reproduced exactly by a not-a-knot spline with >= 4 knots."""
    x = np.array([0.0, 3.0, 7.0, 12.0, 20.0])
    t = np.linspace(0, 20, 57)
    poly = lambda s: 0.5 - 2.0 * s + 0.3 * s**2 - 0.01 * s**3
    np.testing.assert_allclose(cubic_spline_basis(x, t) @ poly(x), poly(t), atol=1e-9)


@pytest.mark.parametrize("num_waypoints", [2, 3, 7, 10, 40])
def test_linear_interp_matches_numpy(num_waypoints):
    sampler = LinearInterpSampler(H, num_waypoints, SIGMA, *WIDE)
    knots = random_knots(num_waypoints, seed=2)
    ours = sampler.interpolate(knots).numpy()
    index = np.rint(np.linspace(0, H - 1, num_waypoints))
    for b in range(knots.shape[0]):
        for j in range(M):
            np.testing.assert_allclose(ours[b, :, j], np.interp(np.arange(H), index, knots[b, :, j].numpy()), atol=1e-12)


@pytest.mark.parametrize("num_points", [2, 4, 6])
def test_bezier_matches_bernstein_sum_and_hits_end_points(num_points):
    from math import comb

    sampler = BezierSampler(H, num_points, SIGMA, *WIDE)
    knots = random_knots(num_points, seed=3)
    ours = sampler.interpolate(knots).numpy()
    n = num_points - 1
    direct = np.zeros_like(ours)
    for t in range(H):
        tau = t / (H - 1)
        for i in range(num_points):
            direct[:, t] += comb(n, i) * tau**i * (1 - tau) ** (n - i) * knots[:, i].numpy()
    np.testing.assert_allclose(ours, direct, atol=1e-12)
    np.testing.assert_allclose(ours[:, 0], knots[:, 0].numpy(), atol=1e-12)
    np.testing.assert_allclose(ours[:, -1], knots[:, -1].numpy(), atol=1e-12)
    # convex hull: per joint, inside [min, max] of the control points
    assert np.all(ours <= knots.numpy().max(axis=1, keepdims=True) + 1e-12)
    assert np.all(ours >= knots.numpy().min(axis=1, keepdims=True) - 1e-12)
    np.testing.assert_allclose(sampler.basis.sum(dim=1).numpy(), 1.0, atol=1e-12)


def test_knot_indices_cover_the_horizon():
    assert knot_indices(40, 4).tolist() == [0, 13, 26, 39]
    idx = knot_indices(40, 10)
    assert idx[0] == 0 and idx[-1] == 39 and np.all(np.diff(idx) > 0)


@pytest.mark.parametrize("name,k", [("normal", None), ("cubic", 4), ("bezier", 4), ("linear", 10)])
def test_shapes_dtype_and_clipping(name, k):
    u_min, u_max = [-0.5] * M, [0.5] * M
    sampler = make_sampler(name, H, [1.0] * M, u_min, u_max, num_knots=k).to(torch.float32)
    nominal = torch.zeros(2, H, M, dtype=torch.float32)
    batch = sampler.sample(sampler.knots_of(nominal), 7, torch.Generator().manual_seed(0))
    K = H if k is None else k
    assert batch.controls.shape == (2, 7, H, M)
    assert batch.knots.shape == batch.noise.shape == (2, 7, K, M)
    assert batch.controls.dtype == torch.float32
    assert batch.controls.max() <= 0.5 and batch.controls.min() >= -0.5
    assert (batch.controls.abs() == 0.5).any(), "sigma=1 against limits 0.5 should hit the clip"


def test_same_seed_same_samples_and_different_seed_differs():
    sampler = make_sampler("cubic", H, SIGMA, *WIDE, num_knots=4)
    knots = torch.zeros(1, 4, M, dtype=torch.float64)
    a = sampler.sample(knots, 5, torch.Generator().manual_seed(42)).controls
    b = sampler.sample(knots, 5, torch.Generator().manual_seed(42)).controls
    c = sampler.sample(knots, 5, torch.Generator().manual_seed(43)).controls
    torch.testing.assert_close(a, b, rtol=0, atol=0)
    assert not torch.allclose(a, c)


def test_normal_noise_has_the_asked_std_per_joint():
    sampler = NormalSampler(H, SIGMA, *WIDE)
    knots = torch.zeros(1, H, M, dtype=torch.float64)
    noise = sampler.sample(knots, 4000, torch.Generator().manual_seed(7)).noise
    std = noise.reshape(-1, M).std(dim=0)
    # 160k draws per joint: relative standard error of the std is ~0.18%
    torch.testing.assert_close(std, torch.tensor(SIGMA, dtype=torch.float64), rtol=0.01, atol=0)
    assert noise.reshape(-1, M).mean(dim=0).abs().max() < 0.005


def test_per_controller_sigma_override():
    sampler = NormalSampler(H, SIGMA, *WIDE)
    knots = torch.zeros(2, H, M, dtype=torch.float64)
    sigma = torch.tensor([[0.0] * M, [1.0] * M], dtype=torch.float64)
    noise = sampler.sample(knots, 3, torch.Generator().manual_seed(0), sigma=sigma).noise
    assert noise[0].abs().max() == 0 and noise[1].abs().max() > 0


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
@pytest.mark.gpu
def test_samples_on_the_nominal_device():
    sampler = make_sampler("cubic", H, SIGMA, *WIDE, num_knots=4).to("cuda", torch.float32)
    knots = torch.zeros(2, 4, M, device="cuda")
    batch = sampler.sample(knots, 8, torch.Generator(device="cuda").manual_seed(0))
    assert batch.controls.device.type == "cuda"


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(name="cubic", num_knots=1), "2 <= K <= H"),
        (dict(name="cubic", num_knots=41), "2 <= K <= H"),
        (dict(name="bezier", num_knots=0), "2 <= K <= H"),
        (dict(name="spline", num_knots=4), "choose one of"),
    ],
)
def test_bad_sampler_arguments_give_clear_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_sampler(kwargs.pop("name"), H, SIGMA, *WIDE, **kwargs)


def test_negative_sigma_and_bad_num_samples_rejected():
    with pytest.raises(ValueError, match="sigma"):
        make_sampler("normal", H, [-0.1] * M, *WIDE)
    sampler = make_sampler("normal", H, SIGMA, *WIDE)
    with pytest.raises(ValueError, match="num_samples"):
        sampler.sample(torch.zeros(1, H, M, dtype=torch.float64), 0)


def test_one_generator_per_controller_matches_single_controller_draws():
    sampler = make_sampler("linear", H, SIGMA, *WIDE, num_knots=10)
    knots = torch.zeros(3, 10, M, dtype=torch.float64)
    batched = sampler.sample(knots, 4, [torch.Generator().manual_seed(s) for s in (5, 6, 7)]).controls
    alone = sampler.sample(knots[1:2], 4, torch.Generator().manual_seed(6)).controls
    torch.testing.assert_close(batched[1:2], alone, rtol=0, atol=0)


@pytest.mark.parametrize("name,k", [("normal", None), ("cubic", 4), ("bezier", 4), ("linear", 10)])
@pytest.mark.parametrize("noise_correlation", [0.0, 6.5])
def test_a_held_first_knot_starts_every_sample_at_the_nominal_and_leaves_the_rest_sampled(name, k, noise_correlation):
    sampler = make_sampler(name, H, SIGMA, *WIDE, num_knots=k, noise_correlation=noise_correlation, hold_first_knot=True)
    nominal = random_knots(sampler.num_knots)
    batch = sampler.sample(nominal, 64, torch.Generator().manual_seed(3))
    assert torch.all(batch.noise[:, :, 0] == 0)
    # every basis passes through its first knot (Bezier through its first control point)
    torch.testing.assert_close(batch.controls[:, :, 0], nominal[:, None, 0].expand(-1, 64, -1), rtol=0, atol=1e-12)
    assert batch.noise[:, :, 1:].std(dim=1).min() > 0


@pytest.mark.parametrize("name,k", [("normal", None), ("cubic", 4), ("bezier", 4), ("linear", 10)])
def test_with_horizon_rebuilds_the_same_strategy_on_the_same_device_and_dtype(name, k):
    sampler = make_sampler(name, H, SIGMA, *WIDE, num_knots=k, noise_correlation=6.5).to(dtype=torch.float32)
    window = sampler.with_horizon(25, hold_first_knot=True)
    assert (type(window), window.horizon, window.num_knots if k else None) == (type(sampler), 25, k)
    assert (window.noise_correlation, window.hold_first_knot, window.sigma.dtype) == (6.5, True, torch.float32)
    torch.testing.assert_close(window.sigma, sampler.sigma)
    fresh = make_sampler(name, 25, SIGMA, *WIDE, num_knots=k, noise_correlation=6.5, hold_first_knot=True)
    torch.testing.assert_close(window.basis, fresh.basis.float())
    with pytest.raises(ValueError, match=r"num_knots K must be an integer with 2 <= K <= H=3, got 4"):
        make_sampler("cubic", H, SIGMA, *WIDE, num_knots=4).with_horizon(3)


def test_with_horizon_rebuilds_a_strategy_defined_elsewhere_with_its_own_params():
    from mppi_torch.samplers import Sampler, linear_interp_basis

    class ScaledHats(Sampler):
        """Hat functions times a gain: a strategy with a parameter of its own."""

        name = "test_scaled_hats"
        label_format = "ScaledHats-k{K}-g{gain}"
        param_names = ("gain",)

        def __init__(self, horizon, num_knots, sigma, u_min, u_max, gain=1.0, **common):
            self.gain = gain
            super().__init__(horizon, num_knots, sigma, u_min, u_max, **common)

        def build_basis(self, knot_index, horizon):
            return self.gain * linear_interp_basis(knot_index, np.arange(horizon))

    sampler = make_sampler("test_scaled_hats", H, SIGMA, *WIDE, num_knots=5, gain=2.0)
    short = sampler.with_horizon(20, hold_first_knot=True)
    assert (type(short), short.horizon, short.num_knots, short.gain, short.hold_first_knot) == (ScaledHats, 20, 5, 2.0, True)
    assert short.label == "ScaledHats-k5-g2.0"
    np.testing.assert_allclose(short.basis.numpy(), 2.0 * linear_interp_basis(knot_indices(20, 5), np.arange(20)))


def test_a_second_class_cannot_take_a_sampler_name():
    from mppi_torch.samplers import Sampler

    with pytest.raises(ValueError, match=r"sampler name 'cubic' of .* is taken by mppi_torch.samplers.builtin.CubicSplineSampler"):
        class Impostor(Sampler):
            name = "cubic"

            def build_basis(self, knot_index, horizon):
                return np.eye(horizon)[:, knot_index]


def test_calling_a_sampler_is_sample():
    sampler = make_sampler("cubic", H, SIGMA, *WIDE, num_knots=4)
    knots = random_knots(4)
    called = sampler(knots, 5, torch.Generator().manual_seed(3))
    sampled = sampler.sample(knots, 5, torch.Generator().manual_seed(3))
    assert called.controls.shape == (3, 5, H, M)
    torch.testing.assert_close(called.controls, sampled.controls)


@pytest.mark.parametrize(
    "horizon,k,match",
    [
        (H, 4.0, r"num_knots K must be an integer with 2 <= K <= H=40, got 4.0"),  # numpy would fail on it later
        (40.0, 4, r"horizon H must be an integer >= 2, got 40.0"),
        (H, True, r"num_knots K must be an integer .* got True"),
    ],
)
def test_knot_counts_and_horizons_must_be_integers(horizon, k, match):
    with pytest.raises(ValueError, match=match):
        make_sampler("cubic", horizon, SIGMA, *WIDE, num_knots=k)


@pytest.mark.parametrize("shape", [(M + 1,), (2, M), (3, M, 1)])
def test_a_sigma_override_of_the_wrong_shape_is_named(shape):
    sampler = make_sampler("linear", H, SIGMA, *WIDE, num_knots=10)
    with pytest.raises(ValueError, match=rf"sigma must be \(m,\) = \(12,\) or \(B, m\) = \(3, 12\); got {re.escape(str(shape))}"):
        sampler.sample(random_knots(10), 4, sigma=torch.full(shape, 0.1, dtype=torch.float64))


@pytest.mark.parametrize("name,num_knots", [("normal", None), ("cubic", 4), ("bezier", 4), ("linear", 10)])
def test_perturb_adds_the_same_interpolated_noise_to_the_trajectory_itself(name, num_knots):
    sampler = make_sampler(name, H, SIGMA, *WIDE, num_knots=num_knots)
    trajectory = torch.randn(2, H, M, generator=torch.Generator().manual_seed(1), dtype=torch.float64)
    around = sampler.perturb(trajectory, 6, torch.Generator().manual_seed(2))
    through_knots = sampler.sample(sampler.knots_of(trajectory), 6, torch.Generator().manual_seed(2))
    torch.testing.assert_close(around.noise, through_knots.noise)  # one draw, two ways to use it
    torch.testing.assert_close(around.controls, trajectory[:, None] + sampler.interpolate(around.noise))
    # the two differ by how far the curve through the trajectory's knots is from the trajectory:
    # nothing for Normal, everywhere off the knots for the others (a random trajectory is no curve)
    gap = (through_knots.controls - around.controls).abs().amax()
    reread_gap = (sampler.interpolate(sampler.knots_of(trajectory)) - trajectory).abs().amax()
    torch.testing.assert_close(gap, reread_gap)
    assert (float(gap) == 0.0) == (name == "normal")


def test_perturb_clips_and_checks_the_trajectory_shape():
    sampler = make_sampler("bezier", H, SIGMA, [-0.5] * M, [0.5] * M, num_knots=4)
    controls = sampler.perturb(torch.zeros(1, H, M, dtype=torch.float64), 50, torch.Generator().manual_seed(0)).controls
    assert controls.abs().max() <= 0.5
    with pytest.raises(ValueError, match=r"the trajectory must have shape \(B, 40, 12\), got \(1, 4, 12\)"):
        sampler.perturb(torch.zeros(1, 4, M, dtype=torch.float64), 5)
