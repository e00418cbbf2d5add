"""Every config group composes; bad values and typos fail at start with the promised messages."""

import itertools
import os
import subprocess
import sys

import pytest

from mppi_torch.app import compose_config
from mppi_torch.config import ConfigError

TASKS = ["walk_straight", "stairs", "big_box"]
SAMPLERS = ["normal", "cubic", "bezier", "linear"]
BACKENDS = ["cpu", "warp"]


@pytest.mark.parametrize("task,sampler,backend", list(itertools.product(TASKS, SAMPLERS, BACKENDS)))
def test_every_group_combination_composes(task, sampler, backend):
    cfg = compose_config([f"task={task}", f"sampler={sampler}", f"backend={backend}"])
    assert cfg.task.name == task and cfg.sampler.name == sampler and cfg.backend.name == backend
    assert cfg.mppi.num_samples == 30 and cfg.mppi.horizon == 40 and cfg.mppi.temperature == 0.1


def test_defaults_are_the_papers_settings():
    cfg = compose_config()
    assert (cfg.task.name, cfg.sampler.name, cfg.sampler.num_knots, cfg.backend.name) == ("walk_straight", "cubic", 4, "cpu")
    assert cfg.task.planner_model.timestep == cfg.task.plant_model.timestep == 0.01
    assert cfg.task.planner_model.contact_override and not cfg.task.plant_model.contact_override
    assert (cfg.task.planner_model.cone, cfg.task.plant_model.cone) == ("pyramidal", "elliptic")


@pytest.mark.parametrize(
    "override,match",
    [
        ("sampler.num_knots=1", r"sampler.num_knots K=1 must satisfy 2 <= K <= H=40"),
        ("sampler.num_knots=41", r"K=41 must satisfy 2 <= K <= H=40"),
        ("mppi.num_samples=0", r"mppi.num_samples N=0 must be >= 1"),
        ("mppi.temperature=0", r"temperature lambda=0.0 must be > 0"),
        ("task.noise_sigma.walk_fast=[-0.1,0.1,0.1]", r"sigma must be >= 0"),
        ("mppi.weighting=boltzmann", r"valid: \['softmax', 'minmax'\]"),
        ("task.plant_model.cone=round", r"valid: \['pyramidal', 'elliptic'\]"),
        ("task.planner_model.solver=pgs", r"solver='pgs'; valid: \['newton', 'cg'\]"),
    ],
)
def test_bad_values_name_the_value_and_the_valid_range(override, match):
    with pytest.raises(ConfigError, match=match):
        compose_config([override])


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
        (["sampler.num_knot=4"], "num_knot"),
        (["sampler.num_knots=50"], "K=50 must satisfy 2 <= K <= H=40"),
        (["mppi.num_samples=-3"], "N=-3 must be >= 1"),
    ],
)
def test_cli_rejects_bad_input_without_a_traceback(args, match, tmp_path):
    proc = run_cli(*args, cwd=tmp_path)
    assert proc.returncode != 0
    assert match in proc.stderr + proc.stdout
    assert "Traceback" not in proc.stderr


def test_config_error_is_a_value_error():
    assert issubclass(ConfigError, ValueError)
