"""Checkpoints of lockstep episodes: a killed job resumes and ends exactly as an uninterrupted one."""

import mujoco
import numpy as np
import pytest
import torch

from mppi_torch.compose import compose_config, sampler_config
from mppi_torch.checkpoint import job_fingerprint, load_checkpoint, save_checkpoint
from mppi_torch.config import ConfigError
from mppi_torch.episode import EpisodeSpec, run_episodes

# two methods in one batch, pushes and an action delay: every piece of state a checkpoint must carry
OVERRIDES = ["max_steps=14", "mppi.num_samples=6", "mppi.horizon=10", "sampler.num_knots=3", "backend.nthread=1",
             "disturbance.push_impulse=3.0", "disturbance.push_interval_steps=4", "disturbance.push_duration_steps=2",
             "disturbance.action_delay_steps=1"]


class Killed(Exception):
    pass


def _episodes(cfg):
    normal = sampler_config("normal")
    return [EpisodeSpec(0), EpisodeSpec(1), EpisodeSpec(0, normal)]


def _kill_at(kill_step):
    def progress(step, active):
        if step == kill_step:
            raise Killed(step)
    return progress


def _assert_same_episodes(resumed, uninterrupted):
    for r, u in zip(resumed, uninterrupted):
        assert r.metrics.steps_run == u.metrics.steps_run
        assert r.metrics.success == u.metrics.success
        assert r.metrics.failure_reason == u.metrics.failure_reason
        for name in ("qpos", "qvel", "ctrl", "actuator_force", "goal_index"):
            np.testing.assert_array_equal(r.trace[name], u.trace[name], err_msg=name)


def test_a_killed_batch_resumes_from_its_checkpoint_bit_for_bit(tmp_path):
    cfg = compose_config(OVERRIDES)
    episodes = _episodes(cfg)
    uninterrupted = run_episodes(cfg, episodes)

    checkpoint = tmp_path / "checkpoint.pt"
    with pytest.raises(Killed):
        run_episodes(cfg, episodes, progress=_kill_at(8), checkpoint=checkpoint, checkpoint_every_s=1e-9)
    saved = load_checkpoint(checkpoint, job_fingerprint(cfg, episodes))
    assert saved is not None and saved["step"] == 8  # saved after step 7, the last one that finished

    seen = []
    resumed = run_episodes(cfg, episodes, progress=lambda step, active: seen.append(step), checkpoint=checkpoint)
    assert seen[0] == 8  # it did not start over
    _assert_same_episodes(resumed, uninterrupted)
    # each process's first step (graph capture, kernel loads) is left out of the steady ms/iteration
    assert np.flatnonzero(uninterrupted[0].trace["timing_warmup"]).tolist() == [0]
    assert np.flatnonzero(resumed[0].trace["timing_warmup"]).tolist() == [0, 8]
    trace = resumed[0].trace
    assert resumed[0].metrics.ms_per_iter_mean == pytest.approx(trace["iter_ms"][~trace["timing_warmup"]].mean())


def test_a_stop_request_saves_the_batch_at_the_step_and_the_resume_is_bit_for_bit(tmp_path):
    import signal

    from mppi_torch.interrupts import Interrupted, StopSignals

    cfg = compose_config(OVERRIDES)
    episodes = _episodes(cfg)
    uninterrupted = run_episodes(cfg, episodes)
    stop, checkpoint = StopSignals(), tmp_path / "checkpoint.pt"

    def signal_at_step_5(step, active):
        if step == 5:
            stop.signum = signal.SIGTERM  # what the handler records when the signal arrives

    with pytest.raises(Interrupted) as stopped:
        run_episodes(cfg, episodes, progress=signal_at_step_5, checkpoint=checkpoint, checkpoint_every_s=1000.0, stop=stop)
    assert (stopped.value.step, stopped.value.checkpoint, stopped.value.exit_code) == (6, checkpoint, 143)
    assert load_checkpoint(checkpoint, job_fingerprint(cfg, episodes))["step"] == 6
    _assert_same_episodes(run_episodes(cfg, episodes, checkpoint=checkpoint), uninterrupted)


def test_a_finished_call_keeps_its_last_save_and_the_same_call_returns_the_same_episodes(tmp_path):
    cfg = compose_config(OVERRIDES)
    episodes, checkpoint = _episodes(cfg), tmp_path / "checkpoint.pt"
    first = run_episodes(cfg, episodes, checkpoint=checkpoint, checkpoint_every_s=1e-9)
    assert checkpoint.exists()  # the caller deletes it once the results are safe
    seen = []
    again = run_episodes(cfg, episodes, progress=lambda step, active: seen.append(step), checkpoint=checkpoint,
                         checkpoint_every_s=1e-9)
    assert len(seen) <= 1  # saved before the last step at the latest: at most that step is run again
    _assert_same_episodes(again, first)


def test_a_checkpoint_of_another_job_is_ignored_with_a_warning(tmp_path):
    cfg = compose_config(OVERRIDES)
    other = compose_config(OVERRIDES + ["mppi.temperature=0.5"])
    episodes = _episodes(cfg)
    checkpoint = tmp_path / "checkpoint.pt"
    with pytest.raises(Killed):
        run_episodes(other, episodes, progress=_kill_at(5), checkpoint=checkpoint, checkpoint_every_s=1e-9)
    assert job_fingerprint(cfg, episodes) != job_fingerprint(other, episodes)

    seen = []
    with pytest.warns(UserWarning, match="belongs to another job"):
        results = run_episodes(cfg, episodes, progress=lambda step, active: seen.append(step), checkpoint=checkpoint)
    assert seen[0] == 0
    _assert_same_episodes(results, run_episodes(cfg, episodes))


def test_an_unreadable_checkpoint_means_a_fresh_start(tmp_path):
    checkpoint = tmp_path / "checkpoint.pt"
    checkpoint.write_bytes(b"not a checkpoint")
    with pytest.warns(UserWarning, match="unreadable checkpoint"):
        assert load_checkpoint(checkpoint, "fingerprint") is None
    save_checkpoint(checkpoint, "fingerprint", {"step": 3})
    assert load_checkpoint(checkpoint, "fingerprint")["step"] == 3


def test_bookkeeping_settings_do_not_change_the_fingerprint():
    cfg = compose_config(OVERRIDES)
    same = compose_config(OVERRIDES + ["progress=false", "save_trace=false", "checkpoint_every_s=5", "sweep_name=x"])
    assert job_fingerprint(cfg, _episodes(cfg)) == job_fingerprint(same, _episodes(same))


def test_negative_checkpoint_interval_is_a_config_error():
    with pytest.raises(ConfigError, match="checkpoint_every_s=-1.0 must be >= 0"):
        compose_config(["checkpoint_every_s=-1"])


def test_warp_plant_state_round_trip_on_warps_cpu_device():
    pytest.importorskip("warp")
    pytest.importorskip("mujoco_warp")
    from mppi_torch.sim.models import build_model
    from mppi_torch.sim.mujoco_warp import WarpPlant

    from mppi_torch.config import build_robot

    cfg = compose_config([])
    model = build_model(cfg.task.terrain, cfg.task.plant_model)
    keyframe = build_robot(cfg.robot).start_keyframe  # the task leaves it to the robot
    plant = WarpPlant(model, 2, keyframe, device="cpu")
    ctrl = torch.tensor(model.key(keyframe).ctrl, dtype=torch.float32).expand(2, -1) + 0.1
    active = torch.tensor([True, True])
    try:
        plant.step(ctrl, active)
        state = plant.state_dict()
        for _ in range(3):
            plant.step(ctrl, active)
        after = plant.state()
        plant.load_state_dict(state)
        for _ in range(3):
            plant.step(ctrl, active)
        for a, b in zip(plant.state(), after):
            torch.testing.assert_close(a, b)
    finally:
        plant.close()


def test_cpu_plant_state_holds_mujocos_integration_state():
    cfg = compose_config(["backend.nthread=1"])
    from mppi_torch.episode import build_backend

    backend, plant = build_backend(cfg, 1)
    backend.close()
    size = mujoco.mj_stateSize(plant.model, mujoco.mjtState.mjSTATE_INTEGRATION)
    assert plant.state_dict()["integration_state"].shape == (1, size)
    with pytest.raises(ValueError, match="checkpointed plant state has shape"):
        plant.load_state_dict({"integration_state": torch.zeros(2, size), "diverged": torch.zeros(2, dtype=torch.bool)})


def test_a_killed_batch_on_warps_cpu_device_resumes_to_the_same_outcome(tmp_path):
    pytest.importorskip("warp")
    pytest.importorskip("mujoco_warp")
    cfg = compose_config(["backend=warp", "backend.device=cpu", "max_steps=6", "mppi.num_samples=4", "mppi.horizon=5",
                          "sampler.num_knots=3", "disturbance.action_delay_steps=1"])
    episodes = [EpisodeSpec(0), EpisodeSpec(1)]
    uninterrupted = run_episodes(cfg, episodes)
    checkpoint = tmp_path / "checkpoint.pt"
    with pytest.raises(Killed):
        run_episodes(cfg, episodes, progress=_kill_at(3), checkpoint=checkpoint, checkpoint_every_s=1e-9)
    resumed = run_episodes(cfg, episodes, checkpoint=checkpoint)
    for r, u in zip(resumed, uninterrupted):
        assert r.metrics.steps_run == u.metrics.steps_run == 6
        # float32 physics; the same kernels in the same order on the CPU device
        np.testing.assert_allclose(r.trace["qpos"], u.trace["qpos"], atol=1e-5)
        np.testing.assert_allclose(r.trace["ctrl"], u.trace["ctrl"], atol=1e-5)
