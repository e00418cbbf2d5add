"""Swept-axis and smoothness summaries, tables and plots on hand-built episode rows."""

import numpy as np
import pandas as pd
import pytest

from mppi_torch.analysis.axes import (
    axis_plot, dodged, format_axis_table, format_smoothness_table, real_time_budget_ms, reference_methods,
    smoothness_plot, smoothness_summary, summarize_axis, swept_axes,
)


def frame():
    rows = []
    for N, successes in ((16, 1), (64, 3)):
        for seed in range(3):
            ok = seed < successes
            rows.append({
                "task": "stairs", "method": "CubicSpline-k4", "seed": seed, "N": N, "max_steps": 4000,
                "success": ok, "failure_reason": "none" if ok else "fell", "steps_to_goal": 800 if ok else 1000,
                "steps_run": 800 if ok else 1000, "ms_per_iter_mean": 2.0 * N / 16, "ms_per_iter_std": 0.5,
                "action_rate": 0.01 * (seed + 1), "jerk_rms": 100.0, "torque_rms": 5.0, "torque_peak": 20.0,
                "foot_slip": 0.1 * seed, "push_impulse": 0.0,
            })
    return pd.DataFrame(rows)


def test_only_varying_columns_are_swept_axes():
    assert swept_axes(frame()) == ["N"]
    # a setting that differs between tasks only is not a sweep
    other_task = frame().assign(task="walk_straight", plant_cone="elliptic", N=30)
    mixed = pd.concat([frame().assign(plant_cone="pyramidal", N=30), other_task])
    assert swept_axes(mixed) == []


def test_axis_summary_per_value():
    s = summarize_axis(frame(), "N", n_boot=200)
    assert list(s["N"]) == [16, 64]
    np.testing.assert_allclose(s["success_pct"], [100 / 3, 100.0])
    # failures counted at the 4000-step cap
    assert s["steps_capped_mean"].iloc[0] == pytest.approx((800 + 4000 + 4000) / 3)
    np.testing.assert_allclose(s["ms_mean"], [2.0, 8.0])
    table = format_axis_table(s, "N", "stairs")
    assert "| 16 |" in table and "100% [" in table and "nan" not in table
    with pytest.raises(ValueError, match="swept columns found"):
        summarize_axis(frame(), "temperature")


def test_smoothness_summary_means_and_cis():
    s = smoothness_summary(frame(), n_boot=500)
    row = s.iloc[0]
    assert row["action_rate_mean"] == pytest.approx(np.mean([0.01, 0.02, 0.03] * 2))
    assert row["foot_slip_ci_low"] <= row["foot_slip_mean"] <= row["foot_slip_ci_high"]
    assert "nan" not in format_smoothness_table(s, "stairs")


def test_axis_and_smoothness_plots_are_written(tmp_path):
    paths = axis_plot(summarize_axis(frame(), "N", n_boot=100), "N", tmp_path)
    paths += smoothness_plot(smoothness_summary(frame(), n_boot=100), tmp_path)
    assert sorted(p.name for p in paths) == ["stairs_N.png", "stairs_N.svg", "stairs_smoothness.png", "stairs_smoothness.svg"]
    assert all(p.stat().st_size > 5000 for p in paths if p.suffix == ".png")


def test_the_real_time_budget_is_the_episodes_control_period(tmp_path):
    assert real_time_budget_ms(frame()) == 10.0  # rows from before the column ran at 10 ms
    assert real_time_budget_ms(frame().assign(control_period=0.02)) == 20.0
    mixed = pd.concat([frame().assign(control_period=0.01), frame().assign(control_period=0.02)])
    assert real_time_budget_ms(mixed) is None
    # no line for mixed periods; the figure is still drawn
    paths = axis_plot(summarize_axis(frame(), "N", n_boot=100), "N", tmp_path, formats=("png",), budget_ms=None)
    assert paths[0].stat().st_size > 5000


def test_dodged_points_stay_nearer_their_own_value_than_any_other():
    # Normal swept over the lengths, the other methods only at 0: a dodge that scaled with each
    # method's own span would move Normal's ell = 1.5 to 0.9, nearer another value than its own
    values = np.array([0.0, 1.5, 3.25, 6.5, 13.0, 26.0])
    for index in range(5):
        moved = dodged(values, values, index, 5)
        assert np.abs(moved - values).max() <= 0.2 * 1.5 + 1e-12
    assert np.allclose(dodged(values, values, 2, 5), values)  # the middle method is not moved
    assert dodged(np.array([64.0]), np.array([16.0, 64.0]), 0, 2, log=True)[0] < 64.0


def test_a_setting_named_in_the_method_label_is_an_axis_of_the_unlabelled_method():
    rows = []
    for ell, label, successes in ((0.0, "Normal", 0), (6.5, "Normal (noise_correlation=6.5)", 2),
                                  (13.0, "Normal (matched, noise_correlation=13)", 3)):
        for seed in range(3):
            ok = seed < successes
            rows.append({"task": "stairs", "method": label, "seed": seed, "noise_correlation": ell, "N": 30,
                         "max_steps": 4000, "success": ok, "failure_reason": "none" if ok else "timeout",
                         "steps_to_goal": 1000 if ok else 4000, "steps_run": 1000 if ok else 4000,
                         "ms_per_iter_mean": 1.0, "ms_per_iter_std": 0.1})
    df = pd.DataFrame(rows)
    assert swept_axes(df) == ["noise_correlation"]
    s = summarize_axis(df, "noise_correlation", n_boot=100)
    assert list(zip(s["noise_correlation"], s["method"])) == [(0.0, "Normal"), (6.5, "Normal"), (13.0, "Normal (matched)")]
    np.testing.assert_allclose(s["success_pct"], [0.0, 200 / 3, 100.0])
    # one labelled value per method is no sweep
    assert swept_axes(df[df["noise_correlation"] > 0]) == []


def test_a_sweep_of_the_knot_sigma_scale_is_an_axis_of_the_unscaled_method():
    rows = [{"task": "stairs", "method": label, "seed": seed, "sigma_scale": scale, "N": 30, "max_steps": 4000,
             "success": seed < 2 * scale, "failure_reason": "none" if seed < 2 * scale else "timeout",
             "steps_to_goal": 1000 if seed < 2 * scale else 4000, "steps_run": 1000, "ms_per_iter_mean": 1.0,
             "ms_per_iter_std": 0.1}
            for scale, label in ((0.5, "Bezier-cp4 (sigma_scale=0.5)"), (1.0, "Bezier-cp4"), (2.0, "Bezier-cp4 (sigma_scale=2)"))
            for seed in range(4)]
    df = pd.DataFrame(rows)
    assert swept_axes(df) == ["sigma_scale"]
    s = summarize_axis(df, "sigma_scale", n_boot=50)
    assert list(zip(s["sigma_scale"], s["method"])) == [(0.5, "Bezier-cp4"), (1.0, "Bezier-cp4"), (2.0, "Bezier-cp4")]
    np.testing.assert_allclose(s["success_pct"], [25.0, 50.0, 100.0])


def test_methods_run_at_one_correlation_length_are_levels_of_the_figure(tmp_path):
    rows = []
    for ell, label in ((0.0, "Normal"), (6.5, "Normal (noise_correlation=6.5)"), (13.0, "Normal (noise_correlation=13)"),
                       (0.0, "CubicSpline-k4")):
        for seed in range(2):
            rows.append({"task": "stairs", "method": label, "seed": seed, "noise_correlation": ell, "N": 30,
                         "max_steps": 4000, "success": True, "failure_reason": "none", "steps_to_goal": 1000,
                         "steps_run": 1000, "ms_per_iter_mean": 1.0, "ms_per_iter_std": 0.1})
    s = summarize_axis(pd.DataFrame(rows), "noise_correlation", n_boot=50)
    assert reference_methods(s, "noise_correlation") == ["CubicSpline-k4"]
    assert reference_methods(s.assign(N=s["noise_correlation"]), "N") == []  # a sweep of N keeps its points only
    assert [p.name for p in axis_plot(s, "noise_correlation", tmp_path, formats=("png",))] == ["stairs_noise_correlation.png"]
