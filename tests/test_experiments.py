"""Every experiment in conf/experiment/ expands into valid, distinctly named jobs, so a typo in a
GPU-only sweep is caught here, on any machine, and not only once a GPU runs it."""

from pathlib import Path

import pytest

from mppi_torch.compose import compose_config
from mppi_torch.samplers import sampler_class
from mppi_torch.config import ConfigError
from mppi_torch.experiments import check_sweep_configs, experiment_jobs, experiment_names, sweep_run_configs


def test_the_study_experiments_are_all_there():
    assert {"paper", "paper_batched", "sample_efficiency", "robustness", "robustness_batched",
            "robustness_delay_batched", "robustness_friction_batched"} <= set(experiment_names())


def covering_jobs(jobs: list) -> list:
    """The jobs, in order, that first set some `key=value` no job before them set: every value of every
    swept setting (each task, method, preset, N, seed) composes in at least one job, in a few of the
    hundreds a grid has."""
    seen: set[str] = set()
    chosen = []
    for job, out in jobs:
        if not seen.issuperset(job):
            chosen.append((job, out))
            seen.update(job)
    return chosen


def assert_valid_jobs(checked: list, jobs: list) -> None:
    assert [(job, run_dir) for job, _, run_dir in checked] == jobs  # the directories Hydra's config names
    for job, run, out in checked:
        assert not isinstance(run, ConfigError), (job, run)
        assert out.parent.name == run.sweep_name


@pytest.mark.parametrize("experiment", experiment_names())
def test_every_value_an_experiment_sweeps_composes_and_validates_and_its_jobs_are_distinctly_named(experiment):
    jobs = experiment_jobs(experiment)
    dirs = [out for _, out in jobs]
    assert jobs and len(set(dirs)) == len(dirs)
    if len(jobs) <= 120:  # all of them, in one pass as `mppi-run -m` checks them: a second or two per 75 jobs
        assert_valid_jobs(list(sweep_run_configs([f"experiment={experiment}"])), jobs)
        return
    covering = covering_jobs(jobs)
    assert_valid_jobs([checked for job, _ in covering for checked in sweep_run_configs(job)], covering)


@pytest.mark.study
@pytest.mark.parametrize("experiment", experiment_names())
def test_every_job_of_an_experiment_composes_and_validates(experiment):
    jobs = experiment_jobs(experiment)
    assert_valid_jobs(list(sweep_run_configs([f"experiment={experiment}"])), jobs)


def test_the_shared_composition_of_a_sweep_gives_each_job_the_config_composing_it_whole_does():
    # group choices (task, method) composed once, the values (seed, disturbance) applied to a copy
    checked = list(sweep_run_configs(["experiment=robustness", "disturbance.payload_mass=2.0", "mppi.horizon=44"]))
    assert len(checked) == 75
    for job, run, _ in checked[::7]:
        assert run == compose_config(job), job
    # a `++` override adds a key, which each job then composes whole (one seed: 25 whole compositions)
    forced = list(sweep_run_configs(["experiment=robustness", "++disturbance.payload_mass=2.0", "mppi.horizon=44", "seed=0"]))
    assert len(forced) == 25
    for job, run, _ in forced[::7]:
        assert run == compose_config(job), job


def test_check_sweep_configs_names_the_first_invalid_job_and_how_many():
    assert check_sweep_configs(["-m", "sampler=cubic", "sampler.num_knots=4,8", "seed=0,1"]) == 4
    with pytest.raises(ConfigError, match=r"^2 of the sweep's 4 jobs are invalid, nothing was run; the first, "
                                          r"sampler=cubic sampler.num_knots=12 seed=0 mppi.horizon=10: "
                                          r"sampler.num_knots K=12 must satisfy 2 <= K <= H=10$"):
        check_sweep_configs(["-m", "sampler=cubic", "sampler.num_knots=4,12", "seed=0,1", "mppi.horizon=10"])
    with pytest.raises(ConfigError, match=r"method=cubic_k5: .*Could not find 'method/cubic_k5' "
                                          r"Available options in 'method': bezier_cp4 cubic_k4"):
        check_sweep_configs(["method=cubic_k4,cubic_k5"])
    with pytest.raises(ConfigError, match=r"seed=a: seed='a' must be an integer, e.g. seed=0$"):
        check_sweep_configs(["seed=0,a"])
    assert check_sweep_configs(["task=glob(w*)", "seed=0"]) == 0  # Hydra expands it; each job is checked as it starts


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
    assert [(sampler_class(s._target_).name, s.num_knots, s.noise_correlation) for s in runs[0].batch_samplers] == [
        ("normal", None, 3.25), ("normal", None, 6.5), ("normal", None, 13.0), ("cubic", 4, 13.0)]
    # only the noise differs from the paper grid it is compared with
    assert (runs[0].mppi, runs[0].seed, runs[0].num_episodes, runs[0].max_steps) == (
        paper.mppi, paper.seed, paper.num_episodes, paper.max_steps)


def test_an_unknown_experiment_names_the_choices():
    with pytest.raises(ConfigError, match=r"experiment='robustnes'.*robustness_batched"):
        experiment_jobs("robustnes")


def test_one_value_on_the_command_line_replaces_the_experiments_sweep_of_that_key():
    # as Hydra's BasicSweeper does: 5 methods x 1 impulse x 2 seeds, not x 5 impulses with a second one
    jobs = experiment_jobs("robustness", ["disturbance.push_impulse=24", "seed=4,5"])
    assert len(jobs) == 10
    assert {out.name for _, out in jobs} == {f"disturbance.push_impulse=24,method={m},seed={seed},task=walk_straight"
                                             for m in ("normal", "cubic_k4", "cubic_k8", "bezier_cp4", "linear_w10")
                                             for seed in (4, 5)}
    assert jobs[0][0] == ["experiment=robustness", "task=walk_straight", "method=normal", "disturbance.push_impulse=24", "seed=4"]


def test_run_dirs_follow_a_sweep_dir_and_subdir_given_on_the_command_line(tmp_path):
    checked = sweep_run_configs(["-m", "seed=0,1", "mppi.horizon=8", f"hydra.sweep.dir={tmp_path}",
                                 "hydra.sweep.subdir=k${sampler.num_knots}_h${mppi.horizon}_seed${seed}"])
    assert [run_dir for _, _, run_dir in checked] == [tmp_path / "k4_h8_seed0", tmp_path / "k4_h8_seed1"]
    checked = sweep_run_configs(["-m", "seed=0,1", "sweep_name=mine", "progress=false"])
    assert [run_dir for _, _, run_dir in checked] == [Path("runs/sweeps/mine/seed=0"), Path("runs/sweeps/mine/seed=1")]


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
