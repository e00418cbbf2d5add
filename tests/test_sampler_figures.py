"""Figures and the noise table of mppi_torch.analysis.sampler_figures: what a sampler draws."""

import numpy as np
import pytest
import torch

from mppi_torch.analysis.sampler_figures import (
    draw_samples,
    noise_level_table,
    noise_std_figure,
    per_step_noise_std,
    samples_figure,
    save_figure,
)
from mppi_torch.mppi import MPPIConfig, MPPIController
from mppi_torch.samplers import make_sampler

H, M = 40, 12
SIGMA = [0.06, 0.1, 0.1] * 4
WIDE = ([-1e3] * M, [1e3] * M)
METHODS = [("normal", None), ("cubic", 4), ("bezier", 4), ("linear", 10)]


def samplers():
    return [make_sampler(name, H, SIGMA, *WIDE, num_knots=k) for name, k in METHODS]


def curved_nominal():
    steps = torch.arange(H, dtype=torch.float64)
    return torch.sin(steps / 6.0)[:, None].expand(H, M).clone()


def test_per_step_noise_std_is_one_for_normal_and_at_the_linear_waypoints():
    normal, _, _, linear = samplers()
    np.testing.assert_allclose(per_step_noise_std(normal), 1.0)
    std = per_step_noise_std(linear)
    np.testing.assert_allclose(std[linear.knot_index.numpy()], 1.0)
    # midway between two waypoints the hat functions average two independent knots: 1/sqrt(2)
    assert std.min() == pytest.approx(np.sqrt(0.5))


@pytest.mark.parametrize("name,k", METHODS)
def test_matched_noise_brings_the_horizon_mean_variance_to_normals(name, k):
    sampler = make_sampler(name, H, SIGMA, *WIDE, num_knots=k)
    assert np.mean(per_step_noise_std(sampler, "matched") ** 2) == pytest.approx(1.0)


def test_noise_level_table_has_a_row_per_sampler_in_order():
    table = noise_level_table(samplers())
    assert list(table["method"]) == ["Normal", "CubicSpline-k4", "Bezier-cp4", "LinearInterp-w10"]
    bezier = table.set_index("method").loc["Bezier-cp4"]
    assert bezier["K"] == 4 and bezier["std_max"] == pytest.approx(1.0) and bezier["std_min"] < 0.6
    # the factor that brings mean_t std_t^2 to 1
    assert bezier["matched_scale"] == pytest.approx(1.0 / np.sqrt(np.mean(per_step_noise_std(samplers()[2]) ** 2)))


def test_draw_samples_are_the_controllers_samples_around_the_chosen_centre():
    bezier = samplers()[2]
    nominal = curved_nominal()
    controls, centre = draw_samples(bezier, nominal, 5, torch.Generator().manual_seed(3))
    controller = MPPIController(bezier, MPPIConfig(num_samples=5))
    controller.reset(nominal, 1)
    expected = controller.sample(torch.Generator().manual_seed(3)).controls[0]
    torch.testing.assert_close(controls, expected)
    # around the knots: the Bezier curve through control points read off the nominal, not the nominal
    torch.testing.assert_close(centre, bezier.interpolate(bezier.knots_of(nominal)))
    assert (centre - nominal).abs().max() > 0.1
    _, centre = draw_samples(bezier, nominal, 5, torch.Generator().manual_seed(3), sample_around="nominal")
    torch.testing.assert_close(centre, nominal)


def test_matched_noise_draws_wider_samples():
    bezier, nominal = samplers()[2], curved_nominal()
    paper, _ = draw_samples(bezier, nominal, 64, torch.Generator().manual_seed(0), sample_around="nominal")
    matched, _ = draw_samples(bezier, nominal, 64, torch.Generator().manual_seed(0), sample_around="nominal",
                              noise_mode="matched")
    # the same draws scaled: the spread grows by the matching factor exactly (no clipping here)
    ratio = (matched - nominal).std() / (paper - nominal).std()
    assert float(ratio) == pytest.approx(bezier.noise_scale_for("matched"))


def test_figures_are_written(tmp_path):
    paths = save_figure(samples_figure(samplers(), curved_nominal(), joint=2, num_samples=4), tmp_path, "samples")
    paths += save_figure(noise_std_figure(samplers()), tmp_path, "std", ("png",))
    assert [p.name for p in paths] == ["samples.png", "samples.svg", "std.png"]
    assert all(p.stat().st_size > 5_000 for p in paths)


@pytest.mark.parametrize("call,message", [
    (lambda: per_step_noise_std(samplers()[0], "fair"), r"noise_mode='fair'; valid: \['paper', 'matched'\]"),
    (lambda: draw_samples(samplers()[0], curved_nominal(), 2, torch.Generator(), sample_around="curve"),
     r"sample_around='curve'; valid: \['knots', 'nominal'\]"),
    (lambda: samples_figure(samplers(), curved_nominal(), joint=12), r"joint=12 is not an action index; valid: 0..11"),
    (lambda: samples_figure([], curved_nominal()), "at least one sampler"),
    (lambda: noise_std_figure(samplers(), ["paper", "loud"]), r"noise_mode='loud'"),
])
def test_bad_input_names_the_value_and_the_choices(call, message):
    with pytest.raises(ValueError, match=message):
        call()
