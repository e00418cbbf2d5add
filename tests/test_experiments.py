"""Every experiment in conf/experiment/ expands into valid, distinctly named jobs, so a typo in a
GPU-only sweep is caught here and not on the device machine."""

import pytest

from mppi_torch.app import compose_config
from mppi_torch.config import ConfigError
from mppi_torch.experiments import experiment_jobs, experiment_names


def test_the_study_experiments_are_all_there():
    assert {"paper", "paper_batched", "sample_efficiency", "robustness", "robustness_batched",
            "robustness_delay_batched", "robustness_friction_batched"} <= set(experiment_names())


def covering_jobs(jobs):
    """Jobs that between them use every swept value once (Hydra composes ~0.5 s a job)."""
    seen, chosen = set(), []
    for overrides, out in jobs:
        if not set(overrides) <= seen:
            seen |= set(overrides)
            chosen.append((overrides, out))
    return chosen


@pytest.mark.parametrize("experiment", experiment_names())
def test_every_swept_value_of_an_experiment_composes_and_validates(experiment):
    jobs = experiment_jobs(experiment)
    dirs = [out for _, out in jobs]
    assert jobs and len(set(dirs)) == len(dirs)
    for overrides, out in covering_jobs(jobs):
        run = compose_config(overrides)
        assert out.parent.name == run.sweep_name


def test_robustness_jobs_vary_only_their_disturbance():
    runs = [compose_config(overrides) for overrides, _ in experiment_jobs("robustness_delay_batched")]
    assert [run.disturbance.action_delay_steps for run in runs] == [0, 8, 12, 16]
    assert {(run.task.name, run.num_episodes, run.seed, run.disturbance.push_impulse) for run in runs} == {
        ("walk_straight", 5, 10, 0.0)}
    assert len(runs[0].batch_samplers) == 5


def test_correlation_jobs_pack_the_correlated_samplers_on_the_paper_grid():
    runs = [compose_config(overrides) for overrides, _ in experiment_jobs("correlation_batched")]
    paper = compose_config(experiment_jobs("paper_batched")[0][0])
    assert [run.task.name for run in runs] == ["walk_straight", "stairs", "big_box"]
    assert [(s.name, s.num_knots, s.noise_correlation) for s in runs[0].batch_samplers] == [
        ("normal", None, 3.25), ("normal", None, 6.5), ("normal", None, 13.0), ("cubic", 4, 13.0)]
    # only the noise differs from the paper grid it is compared with
    assert (runs[0].mppi, runs[0].seed, runs[0].num_episodes, runs[0].max_steps) == (
        paper.mppi, paper.seed, paper.num_episodes, paper.max_steps)


def test_an_unknown_experiment_names_the_choices():
    with pytest.raises(ConfigError, match=r"experiment='robustnes'.*robustness_batched"):
        experiment_jobs("robustnes")


def test_a_sweep_on_the_command_line_replaces_or_adds_one():
    jobs = experiment_jobs("robustness_friction_batched", ["disturbance.friction_scale=0.05,0.1", "seed=10,15"])
    names = sorted(out.name for _, out in jobs)
    assert names == [f"disturbance.friction_scale={s},seed={seed},task=walk_straight"
                     for s in ("0.05", "0.1") for seed in (10, 15)]
    runs = [compose_config(overrides) for overrides, _ in jobs]
    assert sorted((run.disturbance.friction_scale, run.seed) for run in runs) == [
        (0.05, 10), (0.05, 15), (0.1, 10), (0.1, 15)]


@pytest.mark.parametrize("override, needle", [("task=glob(w*)", "only comma lists and range()"),
                                              ("seed=[1,", "bad override")])
def test_an_unusable_override_is_a_config_error(override, needle):
    with pytest.raises(ConfigError, match=needle):
        experiment_jobs("robustness_batched", [override])
