"""Variance matching of interpolated knot noise to the Normal sampler's per-step noise."""

import numpy as np
import pytest
import torch

from mppi_torch.samplers import (
    NOISE_SCALE_MODES,
    discrete_orthonormal_polynomials,
    make_sampler,
    per_step_variance_ratio,
    polynomial_noise_spectrum,
    variance_matching_scale,
)

H, M = 40, 12
SIGMA = [0.06, 0.1, 0.1] * 4
WIDE = ([-1e3] * M, [1e3] * M)  # no clipping: clipping would shrink the variance
METHODS = [("normal", None), ("cubic", 4), ("cubic", 8), ("bezier", 4), ("linear", 10)]
NUM_SAMPLES = 20000


def sampler_of(name, num_knots):
    return make_sampler(name, H, SIGMA, *WIDE, num_knots=num_knots)


def horizon_mean_variance_ratio(sampler, scale, seed=0):
    """Monte Carlo mean_t Var(u_t) / sigma^2, averaged over joints, with sigma scaled by `scale`."""
    generator = torch.Generator().manual_seed(seed)
    nominal = torch.zeros(1, sampler.num_knots, M, dtype=torch.float64)
    batch = sampler.sample(nominal, NUM_SAMPLES, generator=generator, sigma=sampler.sigma * scale)
    variance = batch.controls[0].var(dim=0)  # (H, m) over samples
    return float((variance.mean(dim=0) / sampler.sigma**2).mean())


@pytest.mark.parametrize("name,num_knots", METHODS)
def test_matched_scale_gives_normal_variance_on_average(name, num_knots):
    sampler = sampler_of(name, num_knots)
    ratio = horizon_mean_variance_ratio(sampler, sampler.noise_scale_for("matched"))
    assert ratio == pytest.approx(1.0, rel=0.02)


@pytest.mark.parametrize("name,num_knots", METHODS)
def test_paper_scale_is_one_and_keeps_interpolation_variance(name, num_knots):
    sampler = sampler_of(name, num_knots)
    assert sampler.noise_scale_for("paper") == 1.0
    # unscaled, the Monte Carlo variance is the basis' mean per-step ratio, 1 / scale^2
    expected = float(per_step_variance_ratio(sampler.basis).mean())
    assert expected == pytest.approx(variance_matching_scale(sampler.basis) ** -2, rel=1e-12)
    assert horizon_mean_variance_ratio(sampler, 1.0, seed=1) == pytest.approx(expected, rel=0.02)


def test_normal_factor_is_exactly_one():
    sampler = sampler_of("normal", None)
    assert sampler.noise_scale_for("matched") == 1.0
    np.testing.assert_array_equal(per_step_variance_ratio(sampler.basis), np.ones(H))


def test_linear_ratio_is_one_at_knots_and_below_between():
    sampler = sampler_of("linear", 10)
    ratio = per_step_variance_ratio(sampler.basis)
    knots = sampler.knot_index.numpy()
    np.testing.assert_allclose(ratio[knots], 1.0, atol=1e-12)
    between = np.setdiff1d(np.arange(H), knots)
    assert np.all(ratio[between] < 1.0)
    assert variance_matching_scale(sampler.basis) > 1.0


def test_per_step_ratio_matches_monte_carlo():
    sampler = sampler_of("cubic", 4)
    generator = torch.Generator().manual_seed(2)
    batch = sampler.sample(torch.zeros(1, 4, M, dtype=torch.float64), NUM_SAMPLES, generator=generator)
    measured = (batch.controls[0].var(dim=0) / sampler.sigma**2).mean(dim=1).numpy()  # (H,)
    np.testing.assert_allclose(measured, per_step_variance_ratio(sampler.basis), rtol=0.03)


def test_numpy_and_torch_bases_agree():
    basis = sampler_of("bezier", 4).basis
    assert variance_matching_scale(basis) == variance_matching_scale(basis.numpy())


def test_bad_mode_lists_choices():
    with pytest.raises(ValueError, match=r"'loud'.*paper.*matched"):
        sampler_of("cubic", 4).noise_scale_for("loud")
    assert NOISE_SCALE_MODES == ("paper", "matched")


@pytest.mark.parametrize("basis", [np.zeros((4, 2)), np.ones(5), np.zeros((0, 3))])
def test_degenerate_basis_is_rejected(basis):
    with pytest.raises(ValueError, match="basis"):
        variance_matching_scale(basis)


def test_discrete_polynomials_are_orthonormal_and_of_rising_degree():
    polynomials = discrete_orthonormal_polynomials(H)
    np.testing.assert_allclose(polynomials.T @ polynomials, np.eye(H), atol=1e-10)
    # the first d + 1 columns span the polynomials of degree <= d: a cubic has no part beyond them
    t = np.arange(H, dtype=np.float64)
    cubic = 0.5 - 0.2 * t + 0.03 * t**2 - 0.001 * t**3
    coefficients = polynomials.T @ cubic
    np.testing.assert_allclose(coefficients[4:], 0.0, atol=1e-9 * np.linalg.norm(cubic))
    assert abs(coefficients[3]) > 1e-3 * np.linalg.norm(cubic)


@pytest.mark.parametrize("name,num_knots", METHODS)
def test_spectrum_sums_to_the_total_per_step_variance(name, num_knots):
    basis = sampler_of(name, num_knots).basis
    spectrum = polynomial_noise_spectrum(basis)
    assert spectrum.shape == (H,)
    assert spectrum.sum() == pytest.approx(per_step_variance_ratio(basis).sum(), rel=1e-10)


def test_normal_spectrum_is_flat_and_four_knot_bases_stop_at_the_cubic():
    np.testing.assert_allclose(polynomial_noise_spectrum(sampler_of("normal", None).basis), 1.0, atol=1e-10)
    cubic = polynomial_noise_spectrum(sampler_of("cubic", 4).basis)
    bezier = polynomial_noise_spectrum(sampler_of("bezier", 4).basis)
    np.testing.assert_allclose(cubic[4:], 0.0, atol=1e-10)
    np.testing.assert_allclose(bezier[4:], 0.0, atol=1e-10)
    # same space, different shape: the spline's noise has ~20x Bezier's cubic term
    assert cubic[3] / bezier[3] > 10.0


def test_spectrum_matches_monte_carlo():
    sampler = sampler_of("bezier", 4)
    generator = torch.Generator().manual_seed(3)
    batch = sampler.sample(torch.zeros(1, 4, M, dtype=torch.float64), NUM_SAMPLES, generator=generator)
    coefficients = torch.einsum("hd,nhm->ndm", torch.from_numpy(discrete_orthonormal_polynomials(H)), batch.controls[0])
    measured = (coefficients.var(dim=0) / sampler.sigma**2).mean(dim=1).numpy()  # (H,)
    np.testing.assert_allclose(measured[:4], polynomial_noise_spectrum(sampler.basis)[:4], rtol=0.05)


@pytest.mark.parametrize("name,num_knots", METHODS)
def test_zero_correlation_draws_exactly_the_independent_noise(name, num_knots):
    independent = sampler_of(name, num_knots)
    zero = make_sampler(name, H, SIGMA, *WIDE, num_knots=num_knots, noise_correlation=0.0)
    nominal = torch.zeros(2, independent.num_knots, M, dtype=torch.float64)
    a = independent.sample(nominal, 5, generator=torch.Generator().manual_seed(4))
    b = zero.sample(nominal, 5, generator=torch.Generator().manual_seed(4))
    assert torch.equal(a.controls, b.controls)
    torch.testing.assert_close(zero.noise_basis, zero.basis, rtol=0, atol=0)


@pytest.mark.parametrize("ell", [6.5, 13.0, 200.0])
def test_correlated_knot_noise_keeps_each_knots_variance_and_has_the_asked_correlation(ell):
    sampler = make_sampler("cubic", H, SIGMA, *WIDE, num_knots=4, noise_correlation=ell)
    times = sampler.knot_index.double()
    expected = torch.exp(-0.5 * ((times[:, None] - times[None, :]) / ell) ** 2)  # (K, K)
    torch.testing.assert_close(sampler.noise_factor @ sampler.noise_factor.T, expected, atol=1e-9, rtol=0)
    batch = sampler.sample(torch.zeros(1, 4, M, dtype=torch.float64), NUM_SAMPLES, generator=torch.Generator().manual_seed(5))
    unit = batch.noise[0] / sampler.sigma  # (N, K, m)
    measured = torch.einsum("nkm,njm->kj", unit, unit) / (NUM_SAMPLES * M)
    torch.testing.assert_close(measured, expected, atol=0.03, rtol=0)


def test_correlation_moves_the_splines_noise_to_low_degrees():
    spectra = [
        polynomial_noise_spectrum(make_sampler("cubic", H, SIGMA, *WIDE, num_knots=4, noise_correlation=ell).noise_basis)
        for ell in (0.0, 13.0, 26.0)
    ]
    cubic_share = [s[3] / s.sum() for s in spectra]
    assert cubic_share[0] > 0.15 and cubic_share[1] < 0.05 and cubic_share[2] < 0.005
    # Normal with correlated steps is smooth (coloured) noise: its high degrees empty out
    normal = polynomial_noise_spectrum(make_sampler("normal", H, SIGMA, *WIDE, noise_correlation=13.0).noise_basis)
    assert normal[4:].sum() / normal.sum() < 0.05


def test_matched_scale_follows_the_correlated_noise():
    sampler = make_sampler("bezier", H, SIGMA, *WIDE, num_knots=4, noise_correlation=13.0)
    ratio = horizon_mean_variance_ratio(sampler, sampler.noise_scale_for("matched"), seed=6)
    assert ratio == pytest.approx(1.0, rel=0.02)


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf")])
def test_bad_correlation_length_is_rejected_with_its_value(bad):
    with pytest.raises(ValueError, match="correlation length"):
        make_sampler("cubic", H, SIGMA, *WIDE, num_knots=4, noise_correlation=bad)


@pytest.mark.parametrize("name,num_knots", METHODS)
def test_matched_scale_of_a_held_first_knot_matches_the_steps_that_have_noise(name, num_knots):
    held = make_sampler(name, H, SIGMA, *WIDE, num_knots=num_knots, hold_first_knot=True)
    scale = held.noise_scale_for("matched")
    generator = torch.Generator().manual_seed(0)
    batch = held.sample(torch.zeros(1, held.num_knots, M, dtype=torch.float64), NUM_SAMPLES, generator, held.sigma * scale)
    variance = batch.controls[0, :, 1:].var(dim=0)  # the held step 0 has none
    assert float((variance.mean(dim=0) / held.sigma**2).mean()) == pytest.approx(1.0, rel=0.03)
    if name == "normal":
        assert scale == 1.0
