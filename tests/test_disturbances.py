"""Disturbances act on the plant only: model changes, pushes, action delay, finer plant timestep."""

import numpy as np
import pytest
import torch
from conftest import batched_and_alone

from mppi_torch.compose import compose_config
from mppi_torch.episode import build_backend, run_episodes
from mppi_torch.sim.disturbances import DisturbanceConfig, DisturbedPlant
from mppi_torch.sim.mujoco_cpu import CpuPlant
from mppi_torch.sim.models import build_model
from mppi_torch.config import ModelConfig


def test_model_disturbances_change_the_plant_and_not_the_planner():
    cfg = compose_config(["disturbance.friction_scale=0.5", "disturbance.payload_mass=2.0",
                          "disturbance.contact_solref=[0.04,1.0]", "backend.nthread=1"])
    clean = compose_config(["backend.nthread=1"])
    backend, plant = build_backend(cfg, 1)
    ref_backend, ref_plant = build_backend(clean, 1)
    try:
        np.testing.assert_array_equal(backend.model.geom_friction, ref_backend.model.geom_friction)
        np.testing.assert_array_equal(backend.model.body_mass, ref_backend.model.body_mass)
        trunk = plant.model.body("trunk").id
        np.testing.assert_allclose(plant.model.geom_friction[:, 0], 0.5 * ref_plant.model.geom_friction[:, 0])
        assert plant.model.body_mass[trunk] == pytest.approx(ref_plant.model.body_mass[trunk] + 2.0)
        np.testing.assert_array_equal(backend.model.geom_solref, ref_backend.model.geom_solref)
        np.testing.assert_allclose(plant.model.geom_solref, np.tile([0.04, 1.0], (plant.model.ngeom, 1)))
    finally:
        backend.close()
        ref_backend.close()


def test_the_result_row_names_the_plant_solref():
    from mppi_torch.rows import result_row

    for overrides, label in (([], "model"), (["disturbance.contact_solref=[0.04,1.0]"], "0.04/1")):
        cfg = compose_config(overrides)
        assert result_row(cfg, cfg.sampler, 0, 1)["contact_solref"] == label


def standing_plant(dist, seeds=(0,)):
    model = build_model("flat", ModelConfig(cone="elliptic"))
    return DisturbedPlant(CpuPlant(model, len(seeds), "home"), dist, seeds, dt=0.01), model


def test_push_applies_the_asked_impulse_on_the_trunk():
    dist = DisturbanceConfig(push_impulse=4.0, push_interval_steps=50, push_duration_steps=5)
    plant, model = standing_plant(dist)
    ctrl = torch.tensor(model.key("home").ctrl)[None]
    active = torch.tensor([True])
    trunk = model.body("trunk").id
    applied = []
    for _ in range(60):
        plant.step(ctrl, active)
        applied.append(plant.plant.datas[0].xfrc_applied[trunk, :2].copy())
    applied = np.array(applied)
    pushed = np.linalg.norm(applied, axis=1) > 0
    assert pushed.sum() == 5 and pushed[50:55].all()  # during control steps 50..54
    impulse = np.linalg.norm(applied[pushed].sum(axis=0)) * 0.01
    assert impulse == pytest.approx(4.0)
    assert plant.pushes[0][0] == 50


def test_pushes_move_the_robot_and_depend_on_the_seed_only():
    dist = DisturbanceConfig(push_impulse=6.0, push_interval_steps=20, push_duration_steps=5)
    plant, model = standing_plant(dist, seeds=(0, 1))
    still, _ = standing_plant(DisturbanceConfig(), seeds=(0, 1))
    ctrl = torch.tensor(model.key("home").ctrl).expand(2, -1)
    active = torch.tensor([True, True])
    for _ in range(40):
        plant.step(ctrl, active)
        still.step(ctrl, active)
    moved = np.linalg.norm(plant.state()[0][:, :2].numpy() - still.state()[0][:, :2].numpy(), axis=1)
    assert (moved > 0.01).all()
    directions = [p[2:] for p in plant.pushes[:2]]
    assert not np.allclose(directions[0], directions[1])  # each episode has its own stream
    again, _ = standing_plant(dist, seeds=(0, 1))
    for _ in range(21):
        again.step(ctrl, active)
    assert again.pushes[:2] == plant.pushes[:2]


def test_action_delay_executes_the_action_of_d_steps_before():
    plant, model = standing_plant(DisturbanceConfig(action_delay_steps=3))
    active = torch.tensor([True])
    base = torch.tensor(model.key("home").ctrl)
    for k in range(8):
        plant.step((base + 0.01 * k)[None], active)
        expected = base + 0.01 * max(k - 3, 0)
        np.testing.assert_allclose(plant.plant.datas[0].ctrl, expected.numpy())


def test_finer_plant_timestep_substeps_each_control_step():
    cfg = compose_config(["task.plant_model.timestep=0.005", "max_steps=4", "mppi.num_samples=4", "mppi.horizon=8",
                          "backend.nthread=1"])
    backend, plant = build_backend(cfg, 1)
    try:
        plant.step(torch.tensor(plant.model.key("sit").ctrl)[None], torch.tensor([True]))
        assert plant.datas[0].time == pytest.approx(0.01)
        assert plant.substeps == 2
    finally:
        backend.close()


def test_a_finer_plant_timestep_keeps_the_control_period_in_jerk_and_time():
    """Trace rows are control steps (10 ms) however many physics steps the plant takes in each: jerk
    is the third difference over the control period cubed, and an episode's curve runs in it."""
    from mppi_torch.metrics import jerk_rms
    from mppi_torch.render import EpisodeCurve

    cfg = compose_config(["task.plant_model.timestep=0.0025", "max_steps=8", "mppi.num_samples=4", "mppi.horizon=8",
                          "sampler.num_knots=3", "backend.nthread=1"])
    assert cfg.task.control_period == 0.01
    (result,) = run_episodes(cfg, [0])
    ctrl = result.trace["ctrl"]
    assert result.metrics.jerk_rms > 0
    assert result.metrics.jerk_rms == pytest.approx(jerk_rms(ctrl, 0.01))
    curve = EpisodeCurve.from_trace("k3", result.trace, cfg.task.control_period)
    assert curve.time_s[-1] == pytest.approx(0.08) and curve.x.shape == (8,)


def test_timestep_that_does_not_divide_the_control_period_is_rejected():
    from mppi_torch.config import ConfigError

    with pytest.raises(ConfigError, match="whole number of times"):
        compose_config(["task.plant_model.timestep=0.003"])


def test_disturbed_episode_runs():
    cfg = compose_config(["max_steps=25", "mppi.num_samples=4", "mppi.horizon=10", "sampler.num_knots=3",
                          "disturbance.push_impulse=3.0", "disturbance.push_interval_steps=10",
                          "disturbance.action_delay_steps=2", "backend.nthread=1"])
    (result,) = run_episodes(cfg, [0])
    assert result.metrics.steps_run == 25


@pytest.mark.parametrize("delay_sampling,sample_around", [("horizon", "knots"), ("after_sent", "nominal")])
def test_a_delay_aware_planner_runs_on_the_engine_and_its_row_says_so(delay_sampling, sample_around):
    from mppi_torch.rows import result_row
    from mppi_torch.compose import sampler_config

    cfg = compose_config(["max_steps=12", "mppi.num_samples=4", "mppi.horizon=10", "sampler.num_knots=3",
                          "disturbance.action_delay_steps=2", "mppi.assumed_delay_steps=2", "backend.nthread=1",
                          f"mppi.delay_sampling={delay_sampling}", f"mppi.sample_around={sample_around}"])
    (result,) = run_episodes(cfg, [0])
    assert result.metrics.steps_run == 12 and np.isfinite(result.trace["ctrl"]).all()
    row = result_row(cfg, cfg.sampler, 0, 1)
    assert (row["assumed_delay_steps"], row["action_delay_steps"], row["delay_sampling"], row["sample_around"]) == \
        (2, 2, delay_sampling, sample_around)
    # Normal's identity basis samples the same either way, so its rows pool
    assert result_row(cfg, sampler_config("normal"), 0, 1)["sample_around"] == "knots"
    # without a delay assumed the setting changes nothing: the knots lie over the horizon either way
    undelayed = compose_config(["mppi.assumed_delay_steps=0", f"mppi.delay_sampling={delay_sampling}"])
    assert result_row(undelayed, undelayed.sampler, 0, 1)["delay_sampling"] == "horizon"


DELAY_AWARE = ["max_steps=10", "mppi.num_samples=4", "mppi.horizon=10", "backend.nthread=1",
               "disturbance.action_delay_steps=2", "mppi.assumed_delay_steps=2"]
MIXED_SAMPLERS = [("normal", None), ("cubic", 4), ("bezier", 4)]


@pytest.mark.parametrize("delay_sampling", ["horizon", "after_sent"])
def test_a_delay_aware_batch_of_different_samplers_equals_their_single_runs(delay_sampling):
    """Each sampler's group keeps its own pending actions and (after_sent) its own window sampler."""
    from mppi_torch.compose import sampler_config
    from mppi_torch.episode import EpisodeSpec

    cfg = compose_config(DELAY_AWARE + [f"mppi.delay_sampling={delay_sampling}"])
    specs = [EpisodeSpec(seed, sampler_config(name, num_knots=knots)) for seed, (name, knots) in enumerate(MIXED_SAMPLERS)]
    for result, alone in batched_and_alone(cfg, specs):
        np.testing.assert_array_equal(result.trace["ctrl"], alone.trace["ctrl"])


@pytest.mark.parametrize("delay_sampling", ["horizon", "after_sent"])
def test_a_delay_aware_batch_on_the_warp_backend_follows_its_single_runs(delay_sampling):
    """The GPU code path (Warp rollouts and plant, lockstep batch) with a delay-aware planner, on Warp's
    CPU device: float32 worlds of one Data step independently, so a batch replays its single runs."""
    pytest.importorskip("mujoco_warp")
    from mppi_torch.compose import sampler_config
    from mppi_torch.episode import EpisodeSpec

    cfg = compose_config(DELAY_AWARE + ["backend=warp", "backend.device=cpu", "max_steps=6",
                                        f"mppi.delay_sampling={delay_sampling}"])
    specs = [EpisodeSpec(seed, sampler_config(name, num_knots=knots)) for seed, (name, knots) in enumerate(MIXED_SAMPLERS[1:])]
    for result, alone in batched_and_alone(cfg, specs):
        assert np.isfinite(result.trace["ctrl"]).all() and result.metrics.steps_run == 6
        np.testing.assert_allclose(result.trace["ctrl"], alone.trace["ctrl"], atol=1e-4)
