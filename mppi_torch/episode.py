"""Closed-loop receding-horizon runner: B episodes in lockstep at the control rate.

Each control step: references from the task -> sample N trajectories per controller -> rollouts
and costs on the planning model -> MPPI update -> first action to the plant -> task progression.
Episodes that succeed, fall or diverge are masked out; the others go on unchanged, so each
episode's numbers are those it would have alone (per-episode generators, per-episode state).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import torch

from .config import RunConfig
from .metrics import EpisodeMetrics, episode_metrics
from .mppi import MPPIConfig, MPPIController
from .robots import CTRL_MAX, CTRL_MIN
from .samplers import Sampler, make_sampler
from .sim.base import Plant, RolloutBackend
from .tasks.cost import LocomotionCost
from .tasks.tracker import WaypointTracker

DTYPES = {"float32": torch.float32, "float64": torch.float64}


@dataclass
class EpisodeResult:
    seed: int
    metrics: EpisodeMetrics
    trace: dict[str, np.ndarray] = field(repr=False)


def build_sampler(cfg: RunConfig) -> Sampler:
    """The configured sampler with the first waypoint's gait noise and the Go1 actuator limits."""
    first_gait = cfg.task.waypoints[0].gait
    sigma = np.resize(np.asarray(cfg.task.noise_sigma[first_gait], dtype=np.float64), len(CTRL_MIN))
    sampler = make_sampler(
        cfg.sampler.name, cfg.mppi.horizon, sigma, CTRL_MIN, CTRL_MAX, num_knots=cfg.sampler.num_knots,
        boundary=cfg.sampler.boundary,
    )
    return sampler.to(device=cfg.backend.device, dtype=DTYPES[cfg.backend.dtype])


def build_backend(cfg: RunConfig, batch_size: int) -> tuple[RolloutBackend, Plant]:
    """Planning-model rollout backend and plant for the configured backend."""
    from .sim.models import build_model

    planner = build_model(cfg.task.scene, cfg.task.planner_model)
    plant_model = build_model(cfg.task.scene, cfg.task.plant_model)
    if cfg.backend.name == "cpu":
        from .sim.mujoco_cpu import CpuPlant, CpuRolloutBackend

        return CpuRolloutBackend(planner, cfg.backend.nthread), CpuPlant(plant_model, batch_size, cfg.task.start_keyframe)
    from .sim.mujoco_warp import WarpPlant, WarpRolloutBackend  # imported lazily: needs warp

    backend = WarpRolloutBackend(planner, batch_size=batch_size, num_samples=cfg.mppi.num_samples, horizon=cfg.mppi.horizon)
    return backend, WarpPlant(plant_model, batch_size, cfg.task.start_keyframe)


def run_episodes(
    cfg: RunConfig,
    seeds: Sequence[int],
    backend: RolloutBackend | None = None,
    plant: Plant | None = None,
    progress: Callable[[int, np.ndarray], None] | None = None,
) -> list[EpisodeResult]:
    """Run len(seeds) episodes in lockstep; one result (metrics + per-step trace) each.

    backend / plant may be passed in to reuse them across calls (they are not closed then).
    progress(step, active) is called after every control step.
    """
    B = len(seeds)
    device, dtype = torch.device(cfg.backend.device), DTYPES[cfg.backend.dtype]
    like = dict(device=device, dtype=dtype)
    owns = backend is None
    if owns:
        backend, plant = build_backend(cfg, B)
    sampler = build_sampler(cfg)
    H, m = cfg.mppi.horizon, sampler.action_dim
    controller = MPPIController(
        sampler,
        MPPIConfig(cfg.mppi.num_samples, cfg.mppi.temperature, cfg.mppi.weighting, cfg.mppi.nominal_mode),
    )
    initial = torch.tensor(np.resize(np.asarray(cfg.task.initial_nominal, dtype=np.float64), m), **like)
    controller.reset(initial, B)
    generators = [torch.Generator(device=device).manual_seed(int(s)) for s in seeds]
    tracker = WaypointTracker(cfg.task, B)
    cost = LocomotionCost(cfg.task.cost, B, H, **like)
    plant.reset()

    T = cfg.max_steps
    trace = {
        "qpos": np.zeros((B, T, plant.state()[0].shape[1])),
        "qvel": np.zeros((B, T, plant.state()[1].shape[1])),
        "ctrl": np.zeros((B, T, m)),
        "actuator_force": np.zeros((B, T, m)),
        "goal_index": np.zeros((B, T), dtype=np.int64),
        "iter_ms": np.zeros((B, T)),
    }
    steps_run = np.zeros(B, dtype=np.int64)
    failure = np.array([""] * B, dtype=object)
    active = np.ones(B, dtype=bool)
    sync = torch.cuda.synchronize if device.type == "cuda" else (lambda: None)

    try:
        for step in range(T):
            qpos, qvel = plant.state()
            refs = tracker.references(qpos.cpu().numpy(), H)
            active_t = torch.from_numpy(active).to(device)
            sync()
            start = time.perf_counter()
            cost.set_reference(*(torch.as_tensor(refs[k], **like) for k in ("joint_ref", "goal_pos", "quat_ref", "base_vel_ref")))
            batch = controller.sample(generators, torch.as_tensor(refs["sigma"], **like))
            costs = backend.rollout_costs(qpos.to(**like), qvel.to(**like), batch.controls, cost)
            action = controller.update(batch, costs, active_t)
            sync()
            elapsed_ms = (time.perf_counter() - start) * 1e3
            tracker.advance_phase(active)
            plant.step(action, active_t)

            qpos, qvel = plant.state()
            qpos_np = qpos.cpu().numpy()
            rows = np.nonzero(active)[0]
            trace["qpos"][rows, step] = qpos_np[rows]
            trace["qvel"][rows, step] = qvel.cpu().numpy()[rows]
            trace["ctrl"][rows, step] = action.detach().cpu().numpy()[rows]
            trace["actuator_force"][rows, step] = plant.actuator_force().cpu().numpy()[rows]
            trace["goal_index"][rows, step] = tracker.goal_index[rows]
            trace["iter_ms"][rows, step] = elapsed_ms
            steps_run[rows] = step + 1

            diverged = plant.diverged().cpu().numpy() | ~np.all(np.isfinite(qpos_np), axis=1)
            tracker.after_step(qpos_np, step, active)
            failure[active & diverged] = "diverged"
            failure[active & ~diverged & tracker.fallen] = "fell"
            active &= ~(tracker.success | tracker.fallen | diverged)
            if progress is not None:
                progress(step, active)
            if not active.any():
                break
    finally:
        if owns:
            backend.close()
            plant.close()

    failure[~tracker.success & (failure == "")] = "timeout"
    results = []
    for b, seed in enumerate(seeds):
        n = int(steps_run[b])
        ep_trace = {k: v[b, :n] for k, v in trace.items()}
        success = bool(tracker.success[b])
        metrics = episode_metrics(
            success, "none" if success else str(failure[b]), int(tracker.success_step[b]) if success else n,
            ep_trace["iter_ms"], ep_trace["ctrl"], ep_trace["actuator_force"], ep_trace["qpos"],
        )
        results.append(EpisodeResult(seed=int(seed), metrics=metrics, trace=ep_trace))
    return results

