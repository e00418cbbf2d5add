"""Planning-model presets (conf/planner/): the options they set, a coarser planning step read at the
control period, and the rows and labels that record them."""

import numpy as np
import pytest
import torch

from mppi_torch.compose import CONF_DIR, compose_config
from mppi_torch.config import ConfigError
from mppi_torch.episode import run_episodes
from mppi_torch.mppi import shift_trajectory
from mppi_torch.rows import result_row
from mppi_torch.sim.models import build_model

TINY = ["max_steps=4", "mppi.num_samples=4", "progress=false"]


def test_the_task_preset_is_the_default_and_leaves_the_task_planner_alone():
    default, task = compose_config(["task=stairs"]), compose_config(["task=stairs", "planner=task"])
    assert default == task and default.planner_preset == "task"
    assert (default.task.planner_model.cone, default.task.planner_model.impratio) == ("elliptic", 100.0)
    assert result_row(default, default.sampler, 0, 1)["method"] == "CubicSpline-k4"


def test_fast_dt20_sets_every_option_and_keeps_the_look_ahead_in_seconds():
    cfg = compose_config(["task=stairs", "planner=fast_dt20"])
    p = cfg.task.planner_model
    assert (p.cone, p.solver_iterations, p.ls_iterations, p.tolerance, p.terrain_condim, p.timestep) == (
        "pyramidal", 3, 5, 1e-6, 1, 0.02)
    assert cfg.mppi.horizon * p.timestep == pytest.approx(0.4) and cfg.task.control_period == 0.01
    assert cfg.task.plant_model.cone == "elliptic"  # the plant keeps the task's physics
    row = result_row(cfg, cfg.sampler, 0, 1)
    assert (row["planner"], row["method"], row["control_period"]) == ("fast_dt20", "CubicSpline-k4 (planner=fast_dt20)", 0.01)


def test_condims_reach_the_compiled_planning_model():
    cfg = compose_config(["task=stairs", "task.planner_model.terrain_condim=1", "task.planner_model.foot_condim=4"])
    model = build_model(cfg.task.terrain, cfg.task.planner_model)
    names = [model.geom(i).name for i in range(model.ngeom)]
    condim = dict(zip(names, model.geom_condim))
    assert condim["stair_0"] == condim["floor"] == 1 and condim["FL_foot"] == 4
    faithful = build_model(cfg.task.terrain, compose_config(["task=stairs"]).task.planner_model)
    assert faithful.geom_condim[names.index("stair_0")] == 3 and faithful.opt.tolerance == model.opt.tolerance


PRESETS = sorted(path.stem for path in (CONF_DIR / "planner").glob("*.yaml"))


@pytest.mark.parametrize("preset", PRESETS)
def test_every_preset_names_itself_and_changes_only_the_planning_model(preset):
    faithful, cfg = compose_config(["task=stairs"]), compose_config(["task=stairs", f"planner={preset}"])
    assert cfg.planner_preset == preset  # the rows' planner column and the labels read it
    assert cfg.task.plant_model == faithful.task.plant_model
    assert (cfg.task.planner_model == faithful.task.planner_model) == (preset == "task")


def test_a_newton_cap_alone_leaves_the_line_search_at_mujocos_default():
    for preset, cap in (("iter8", 8), ("iter5", 5)):
        task = compose_config([f"planner={preset}"]).task
        model = build_model(task.terrain, task.planner_model)
        assert (model.opt.iterations, model.opt.ls_iterations) == (cap, 50)


def test_a_half_step_shift_reads_the_trajectory_between_its_steps():
    trajectory = torch.tensor([[[0.0], [2.0], [4.0], [6.0]]], dtype=torch.float64)
    assert shift_trajectory(trajectory, 0.5).flatten().tolist() == [1.0, 3.0, 5.0, 6.0]
    assert shift_trajectory(trajectory, 1.0).flatten().tolist() == [2.0, 4.0, 6.0, 6.0]


def test_a_coarse_planner_runs_on_the_cpu_at_the_control_period():
    cfg = compose_config(["planner=dt20", *TINY])
    (result,) = run_episodes(cfg, [0])
    assert result.metrics.steps_run == 4 and np.all(np.isfinite(result.trace["ctrl"]))
    assert build_model(cfg.task.terrain, cfg.task.planner_model).opt.timestep == 0.02


@pytest.mark.parametrize(
    "overrides,match",
    [
        (["task.planner_model.timestep=0.015"], r"task.planner_model.timestep=0.015 must be a whole multiple of the control period"),
        (["planner=dt20", "mppi.assumed_delay_steps=2"], r"mppi.assumed_delay_steps=2 needs the planner to step at the control period"),
        (["task.planner_model.terrain_condim=2"], r"task.planner_model.terrain_condim=2; valid: \[1, 3, 4, 6\]"),
        (["planner=fastest"], r"Could not find 'planner/fastest'|Available options in 'planner'"),
    ],
)
def test_bad_planner_settings_are_refused_naming_the_value(overrides, match):
    with pytest.raises(Exception, match=match):
        compose_config(overrides)


def test_the_front_of_a_planner_comparison_has_a_point_per_method_and_preset(tmp_path):
    from pathlib import Path

    from mppi_torch.analysis import load_runs, summarize
    from mppi_torch.analysis.plots import pareto_plot

    sweep = Path(__file__).resolve().parent.parent / "docs/results/planner_fidelity/h100/paper_batched"
    summary = summarize(load_runs(sweep), n_boot=50)
    stairs = summary[summary["task"] == "stairs"]
    assert len(stairs) == 10 and "CubicSpline-k4 (planner=fast_dt20, H=20)" in set(stairs["method"])
    (path,) = pareto_plot(summary, tmp_path, task="stairs", formats=("png",))
    assert path.name == "stairs_pareto.png" and path.stat().st_size > 10_000
