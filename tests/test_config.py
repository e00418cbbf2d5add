"""Every config group composes; bad values and typos fail at start with the promised messages."""

import itertools
import re
import os
import subprocess
import sys

import pytest
import torch

from mppi_torch.compose import compose_config
from mppi_torch.config import ConfigError
from mppi_torch.samplers import sampler_class
from mppi_torch.episode import run_episodes

TASKS = ["walk_straight", "stairs", "big_box"]
SAMPLERS = ["normal", "cubic", "bezier", "linear"]
BACKENDS = ["cpu", "warp"]


@pytest.mark.parametrize("task,sampler,backend", list(itertools.product(TASKS, SAMPLERS, BACKENDS)))
def test_every_group_combination_composes(task, sampler, backend):
    cfg = compose_config([f"task={task}", f"sampler={sampler}", f"backend={backend}"])
    assert cfg.task.name == task and sampler_class(cfg.sampler._target_).name == sampler and cfg.backend.name == backend
    assert cfg.mppi.num_samples == 30 and cfg.mppi.horizon == 40 and cfg.optimizer.params["temperature"] == 0.1


def test_defaults_are_the_papers_settings():
    cfg = compose_config()
    assert (cfg.task.name, sampler_class(cfg.sampler._target_).name, cfg.sampler.num_knots, cfg.backend.name) == ("walk_straight", "cubic", 4, "cpu")
    assert cfg.task.planner_model.timestep == cfg.task.plant_model.timestep == 0.01
    assert cfg.task.planner_model.contact_override and not cfg.task.plant_model.contact_override
    assert (cfg.task.planner_model.cone, cfg.task.plant_model.cone) == ("pyramidal", "elliptic")


@pytest.mark.parametrize(
    "override,match",
    [
        ("sampler.num_knots=1", r"sampler.num_knots K=1 must satisfy 2 <= K <= H=40"),
        ("sampler.num_knots=41", r"K=41 must satisfy 2 <= K <= H=40"),
        ("mppi.num_samples=0", r"mppi.num_samples N=0 must be an integer >= 1"),
        ("mppi.temperature=0", r"mppi.temperature=0.0 must be a number > 0 \(MPPI's temperature lambda\)"),
        ("mppi.temperature=inf", r"mppi.temperature=inf must be a finite number"),
        ("task.noise_sigma.walk_fast=[-0.1,0.1,0.1]", r"sigma must be >= 0"),
        ("mppi.weighting=boltzmann", r"valid: \['softmax', 'minmax'\]"),
        ("task.plant_model.cone=round", r"valid: \['pyramidal', 'elliptic'\]"),
        ("task.planner_model.solver=pgs", r"solver='pgs'; valid: \['newton', 'cg'\]"),
        ("sampler.noise_correlation=-2", r"sampler.noise_correlation=-2.0 must be a finite length >= 0"),
        ("sampler.sigma_scale=0", r"sampler.sigma_scale=0.0 must be a finite factor > 0 on the knot sigma"),
        ("sampler.sigma_scale=-2", r"sampler.sigma_scale=-2.0 must be a finite factor > 0"),
        ("mppi.assumed_delay_steps=-1", r"mppi.assumed_delay_steps=-1 must be an integer >= 0"),
        ("mppi.assumed_delay_steps=40", r"mppi.assumed_delay_steps=40 must be >= 0 and below mppi.horizon H=40"),
        ("mppi.delay_sampling=later", r"mppi.delay_sampling='later'; valid: \['horizon', 'after_sent'\]"),
        ("mppi.sample_around=curve", r"mppi.sample_around='curve'; valid: \['knots', 'nominal'\]"),
        ("backend.torch_threads=-1", r"backend.torch_threads=-1 must be >= 0 \(0: the process's setting; null: the backend's policy\)"),
        # a batch's samplers get the same checks as the run's sampler, named by their index
        ("batch_samplers=[{_target_: mppi_torch.samplers.CubicSplineSampler, num_knots: 4, noise_mode: loud}]", r"batch_samplers\[0\].noise_mode='loud'; valid"),
        ("batch_samplers=[{_target_: mppi_torch.samplers.BezierSampler, num_knots: 50}]", r"batch_samplers\[0\].num_knots K=50 must satisfy"),
    ],
)
def test_bad_values_name_the_value_and_the_valid_range(override, match):
    with pytest.raises(ConfigError, match=match):
        compose_config([override])


def test_sampling_around_the_nominal_trajectory_needs_the_trajectory_nominal():
    with pytest.raises(ConfigError, match=r"mppi.sample_around='nominal' needs mppi.nominal_mode='trajectory', got 'knots'"):
        compose_config(["mppi.sample_around=nominal", "mppi.nominal_mode=knots"])


def test_a_delay_aware_planner_needs_the_trajectory_nominal():
    with pytest.raises(ConfigError, match=r"mppi.assumed_delay_steps=4 needs mppi.nominal_mode='trajectory', got 'knots'"):
        compose_config(["mppi.assumed_delay_steps=4", "mppi.nominal_mode=knots"])


@pytest.mark.parametrize("device", ["tpu", "cuda:x"])
def test_an_unknown_device_names_the_valid_ones(device):
    with pytest.raises(ConfigError, match=rf"backend.device='{device}'.*valid: 'cpu', 'cuda', 'cuda:<index>'"):
        compose_config([f"backend.device={device}"])


def test_warp_without_cuda_composes_but_does_not_run(tmp_path):
    if torch.cuda.is_available():
        pytest.skip("this machine has a CUDA device: backend=warp runs here")
    cfg = compose_config(["backend=warp", "max_steps=2"])  # a GPU sweep can be planned here
    expected = r"backend.device='cuda' but this machine has no CUDA device; use backend=cpu"
    with pytest.raises(ConfigError, match=expected):
        run_episodes(cfg, [0])
    proc = run_cli("backend=warp", cwd=tmp_path)
    assert proc.returncode == 2 and re.search(expected, proc.stderr) and "Traceback" not in proc.stderr
    assert not list(tmp_path.rglob("results.json"))  # stopped before the run: no crash row to retry


def run_cli(*args, cwd):
    env = {**os.environ, "HYDRA_FULL_ERROR": "0"}
    return subprocess.run(
        [sys.executable, "-m", "mppi_torch.app", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600
    )


@pytest.mark.parametrize(
    "args,match",
    [
        (["task=stairz"], "Available options in 'task'"),
        (["sampler=spline"], "Available options in 'sampler'"),
        (["backend=tpu"], "Available options in 'backend'"),
        # the named methods and experiments are groups with no default: a typo must not run the default
        (["method=cubic_k44"], "Available options in 'method'"),
        (["experiment=papr"], "experiment='papr' is not in conf/experiment/; choose from ['correlation_batched', "),
        (["task=task_schema"], "Could not find 'task/task_schema'"),  # the typed schema is not a task
        (["sampler.num_knot=4"], "sampler has no 'num_knot'; its keys are ['_target_', 'noise_correlation', 'noise_mode', 'num_knots', 'params', 'sigma_scale']; did you mean 'sampler.num_knots'?"),
        (["-m", "mppi.horizn=40,44"], "mppi has no 'horizn'"),
        (["sampler.sigma=-1"], "sigma is set by task.noise_sigma.<gait>"),
        (["sampler=bezier", "method=cubic_k8"], "method=cubic_k8 sets the sampler and would override sampler=bezier"),
        (["sampler.num_knots=50"], "K=50 must satisfy 2 <= K <= H=40"),
        (["mppi.num_samples=-3"], "N=-3 must be an integer >= 1"),
    ],
)
def test_cli_rejects_bad_input_without_a_traceback(args, match, tmp_path):
    proc = run_cli(*args, cwd=tmp_path)
    assert proc.returncode != 0
    assert match in proc.stderr + proc.stdout
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize(
    "args,needle",
    [
        # Hydra's own errors, in the one-line form of ours
        (["task=nope"], "In 'config': Could not find 'task/nope' Available options in 'task': big_box stairs walk_straight"),
        (["seed=abc"], "seed='abc' must be an integer, e.g. seed=0"),
        (["mppi.num_samples=0"], "mppi.num_samples N=0 must be an integer >= 1"),
        (["seed=0,1"], "seed=0,1 sweeps several values: run a sweep with -m"),
        # a non-finite value, a type error, a run the machine's memory cannot hold
        (["disturbance.push_impulse=inf"], "disturbance.push_impulse=inf must be a finite number"),
        (["task.fall_tilt_deg=nan"], "task.fall_tilt_deg=nan must be a finite number in (0, 90]"),
        (["task.noise_sigma=0.1"], "task.noise_sigma=0.1 must be a mapping of names to lists of numbers or null, e.g. "),
        (["mppi.num_samples=100000000"], "mppi.num_samples=100000000 x mppi.horizon=40, max_steps=4000 needs at least "),
    ],
)
def test_an_invalid_single_run_is_one_line_with_exit_2_and_leaves_no_run_folder(args, needle, tmp_path):
    from conftest import assert_one_line_cli_error

    assert_one_line_cli_error(run_cli(*args, cwd=tmp_path), "mppi-run: invalid configuration: ", needle)
    assert not list(tmp_path.iterdir())  # no runs/single/<day>/<run>/.hydra stub


def test_hydras_own_flags_still_reach_hydra(tmp_path):
    proc = run_cli("--cfg", "job", "seed=3", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "\nseed: 3\n" in proc.stdout


@pytest.mark.parametrize(
    "override",
    ["task=stairs", "method=cubic_k8", "experiment=paper", "task.noise_sigma.walk_fast=[0.1,0.2,0.2]", "hydra.launcher.n_jobs=2",
     "+extra=1", "task.planner_model.cone=elliptic", "batch_samplers=[{_target_: mppi_torch.samplers.CubicSplineSampler, num_knots: 4}]", "seed=0,1,2"],
)
def test_known_keys_groups_and_hydra_syntax_pass_the_key_check(override):
    from mppi_torch.compose import config_groups
    from mppi_torch.config import check_overrides

    check_overrides([override], config_groups())  # raises for an unknown key


def test_config_error_is_a_value_error():
    assert issubclass(ConfigError, ValueError)


def test_the_controller_settings_come_from_the_run_config_by_name():
    from mppi_torch.mppi import MPPIConfig

    cfg = compose_config(["mppi.num_samples=12", "optimizer.params.weighting=softmax", "mppi.sample_around=nominal",
                          "mppi.assumed_delay_steps=3", "mppi.delay_sampling=after_sent", "optimizer.params.temperature=0.5"])
    shell = MPPIConfig.from_settings(cfg.mppi)
    assert (shell.num_samples, shell.nominal_mode, shell.assumed_delay_steps, shell.delay_sampling, shell.sample_around) == (
        12, "trajectory", 3, "after_sent", "nominal")
    assert cfg.optimizer.params == {"temperature": 0.5, "weighting": "softmax"}


def test_the_old_mppi_names_move_into_the_optimizer_params_with_one_notice(capsys):
    from mppi_torch import controller_settings
    from mppi_torch.rows import result_row

    controller_settings._noticed.clear()
    old = compose_config(["mppi.temperature=0.5", "mppi.weighting=softmax"])
    again = compose_config(["mppi.temperature=0.5"])
    notices = [line for line in capsys.readouterr().err.splitlines() if "deprecated" in line]
    assert len(notices) == 2 and "optimizer.params.temperature" in notices[0]  # one per name, once per process
    new = compose_config(["optimizer.params.temperature=0.5", "optimizer.params.weighting=softmax"])
    assert old.optimizer.params == new.optimizer.params == {"temperature": 0.5, "weighting": "softmax"}
    assert old.mppi.temperature is None and again.optimizer.params["temperature"] == 0.5
    assert result_row(old, old.sampler, 0, 1) == result_row(new, new.sampler, 0, 1)
    row = result_row(old, old.sampler, 0, 1)
    assert (row["lambda"], row["weighting"], row["method"]) == (0.5, "softmax", "CubicSpline-k4")
    with pytest.raises(ConfigError, match=r"mppi.temperature=0.5 and optimizer.params.temperature=0.3 disagree"):
        compose_config(["mppi.temperature=0.5", "optimizer.params.temperature=0.3"])


def test_an_unknown_optimizer_parameter_names_the_valid_ones():
    with pytest.raises(ConfigError, match=r"optimizer.params.rounds: DIAL \(dial\) has no parameter 'rounds'; "
                                          r"its parameters are \[.*'iterations'.*\]"):
        compose_config(["optimizer=dial", "optimizer.params.rounds=0"])
    with pytest.raises(ConfigError, match=r"did you mean optimizer.params.temperature\?"):
        compose_config(["optimizer.params.temperatur=0.2"])  # the default optimizer, MPPI
    with pytest.raises(ConfigError, match=r"CEM \(cem\) has no parameter 'std_flor'.*did you mean optimizer.params.std_floor"):
        compose_config(["optimizer=cem", "+optimizer.params.std_flor=1"])  # added past Hydra: the run's own check
