"""Short real closed-loop episodes on the CPU backend, through the library and through mppi-run."""

import dataclasses
import json
import subprocess
import sys

import numpy as np
import torch
import pandas as pd
import pytest
from conftest import SIGMA_X2, batched_and_alone

from mppi_torch.compose import compose_config
from mppi_torch.episode import run_episodes

SHORT = ["max_steps=30", "mppi.num_samples=6", "mppi.horizon=12", "sampler.num_knots=3", "backend.nthread=2"]


def test_short_episode_runs_and_reports_finite_metrics():
    cfg = compose_config(SHORT)
    (result,) = run_episodes(cfg, [0])
    m = result.metrics
    assert m.steps_run == 30 and not m.success and m.failure_reason == "timeout" and m.steps_to_goal == 30
    for value in (m.ms_per_iter_mean, m.ms_per_iter_std, m.action_rate, m.torque_rms):
        assert np.isfinite(value) and value >= 0
    assert m.ms_per_iter_mean > 0 and m.torque_rms > 0
    assert result.trace["qpos"].shape == (30, 19) and result.trace["ctrl"].shape == (30, 12)
    # the robot starts sitting (trunk at 0.08 m) and the controller lifts it
    assert result.trace["qpos"][-1, 2] > result.trace["qpos"][0, 2] + 0.03


def test_no_episodes_is_a_clear_error():
    with pytest.raises(ValueError, match=r"run_episodes needs at least one episode .* got none"):
        run_episodes(compose_config(SHORT), [])


def test_batched_episodes_equal_single_episodes():
    cfg = compose_config(SHORT + ["max_steps=15"])
    batched = run_episodes(cfg, [3, 4])
    alone = run_episodes(cfg, [4])
    np.testing.assert_array_equal(batched[1].trace["qpos"], alone[0].trace["qpos"])
    np.testing.assert_array_equal(batched[1].trace["ctrl"], alone[0].trace["ctrl"])
    assert not np.array_equal(batched[0].trace["ctrl"], batched[1].trace["ctrl"])


@pytest.mark.parametrize("task", ["stairs", "big_box"])
def test_other_tasks_run_a_few_steps(task):
    cfg = compose_config(SHORT + [f"task={task}", "max_steps=5", "sampler=bezier", "sampler.num_knots=4"])
    (result,) = run_episodes(cfg, [0])
    assert result.metrics.steps_run == 5


def test_mppi_run_writes_results_config_and_trace(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "mppi_torch.app", *SHORT, "max_steps=10", f"output_dir={out}", "progress=false",
         f"hydra.run.dir={tmp_path / 'hydra'}"],
        capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    assert "walk_straight CubicSpline-k3 seed=0" in proc.stdout
    rows = json.loads((out / "results.json").read_text())
    table = pd.read_csv(out / "results.csv")
    assert len(rows) == 1 and len(table) == 1
    assert table.loc[0, "method"] == "CubicSpline-k3" and table.loc[0, "steps_run"] == 10
    assert rows[0]["control_period"] == 0.01 and rows[0]["plant_timestep"] == 0.01
    assert not table.isna().any().any(), "no NaN in a results table"
    assert "num_samples: 6" in (out / "config.yaml").read_text()
    trace = np.load(out / "trace_seed0.npz")
    assert trace["qpos"].shape == (10, 19)


def test_a_batch_of_different_samplers_equals_their_single_runs():
    from mppi_torch.compose import sampler_config
    from mppi_torch.episode import EpisodeSpec

    cfg = compose_config(SHORT + ["max_steps=12"])
    specs = [
        EpisodeSpec(0, sampler_config("normal", num_knots=None)),
        EpisodeSpec(1, sampler_config("cubic", num_knots=4)),
        EpisodeSpec(2, sampler_config("linear", num_knots=5)),
        EpisodeSpec(3, sampler_config("cubic", num_knots=4)),
    ]
    for spec, (result, alone) in zip(specs, batched_and_alone(cfg, specs)):
        np.testing.assert_array_equal(result.trace["ctrl"], alone.trace["ctrl"])
        assert result.sampler == spec.sampler


def test_matched_noise_mode_scales_the_knot_noise_and_labels_the_method():
    from mppi_torch.labels import sampler_label
    from mppi_torch.episode import EpisodeSpec, controller_groups
    from mppi_torch.samplers import variance_matching_scale

    cfg = compose_config(SHORT + ["sampler=bezier", "sampler.num_knots=4", "sampler.noise_mode=matched"])
    (group,) = controller_groups(cfg, [EpisodeSpec(0)])
    assert group.noise_scale == pytest.approx(variance_matching_scale(group.controller.sampler.basis))
    assert group.noise_scale > 1.2  # a 4-point Bezier curve averages its noise away strongly
    assert sampler_label(cfg.sampler) == "Bezier-cp4 (matched)"
    (result,) = run_episodes(cfg, [0])
    assert result.metrics.steps_run == 30 and result.metrics.jerk_rms > 0 and result.metrics.foot_slip >= 0


def test_sigma_scale_multiplies_the_knot_noise_of_every_gait_and_labels_the_method():
    from mppi_torch.labels import sampler_label
    from mppi_torch.episode import EpisodeSpec, controller_groups

    like = dict(device="cpu", dtype=torch.float64)
    cfg = compose_config(SHORT + ["sampler=bezier", "sampler.num_knots=4", "sampler.noise_mode=matched", "sampler.sigma_scale=2"])
    (group,) = controller_groups(cfg, [EpisodeSpec(0)])
    (matched,) = controller_groups(compose_config(SHORT + ["sampler=bezier", "sampler.num_knots=4", "sampler.noise_mode=matched"]),
                                   [EpisodeSpec(0)])
    assert group.noise_scale == pytest.approx(2 * matched.noise_scale)  # on top of noise_mode's factor
    assert sampler_label(cfg.sampler) == "Bezier-cp4 (matched, sigma_scale=2)"
    # the same seed draws the same knot noise, twice as large
    sigma = torch.full((1, group.controller.sampler.action_dim), 0.1, dtype=torch.float64)
    noise = [g.controller.sample(g.generators, sigma * g.noise_scale).noise for g in (group, matched)]
    torch.testing.assert_close(noise[0], 2 * noise[1])
    # a batch that mixes scales keeps them apart, one controller each
    plain = dataclasses.replace(cfg.sampler, sigma_scale=1.0)
    groups = controller_groups(cfg, [EpisodeSpec(0), EpisodeSpec(0, plain)])
    assert sorted(g.noise_scale / matched.noise_scale for g in groups) == pytest.approx([1.0, 2.0])


def test_sigma_scale_2_runs_the_episode_of_each_gaits_sigma_doubled():
    base = SHORT + ["sampler=bezier", "sampler.num_knots=4", "mppi.sample_around=nominal"]
    (scaled,) = run_episodes(compose_config(base + ["sampler.sigma_scale=2"]), [3])
    (by_gait,) = run_episodes(compose_config(base + SIGMA_X2), [3])
    np.testing.assert_array_equal(scaled.trace["ctrl"], by_gait.trace["ctrl"])
    (plain,) = run_episodes(compose_config(base), [3])
    assert not np.array_equal(plain.trace["ctrl"], scaled.trace["ctrl"])  # the noise level reaches the plant


def test_correlated_knot_noise_reaches_the_sampler_and_labels_the_method():
    from mppi_torch.labels import sampler_label
    from mppi_torch.episode import EpisodeSpec, controller_groups

    cfg = compose_config(SHORT + ["sampler=cubic", "sampler.num_knots=4", "sampler.noise_correlation=13"])
    (group,) = controller_groups(cfg, [EpisodeSpec(0)])
    sampler = group.controller.sampler
    assert sampler.noise_correlation == 13.0 and not torch.equal(sampler.noise_factor, torch.eye(4, dtype=torch.float64))
    assert sampler_label(cfg.sampler) == "CubicSpline-k4 (noise_correlation=13)"
    # a batch that mixes it with independent knots keeps them apart, one controller each
    plain = dataclasses.replace(cfg.sampler, noise_correlation=0.0)
    groups = controller_groups(cfg, [EpisodeSpec(0), EpisodeSpec(0, plain)])
    assert sorted(g.controller.sampler.noise_correlation for g in groups) == [0.0, 13.0]
