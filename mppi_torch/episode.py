"""Closed-loop receding-horizon runner: B episodes in lockstep at the control rate.

Each control step: references from the task -> sample N trajectories per controller -> rollouts
and costs on the planning model -> MPPI update -> first action to the plant -> task progression.
Episodes that succeed, fall or diverge are masked out; the others go on unchanged, so each
episode's numbers are those it would have alone (per-episode generators, per-episode state).
"""

from __future__ import annotations

import dataclasses
import os
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Sequence

import numpy as np
import torch

from .checkpoint import generator_states, job_fingerprint, load_checkpoint, save_checkpoint, set_generator_states
from .config import RunConfig, SamplerConfig, build_robot, check_device_present
from .metrics import EpisodeMetrics, episode_metrics, smoothness_metrics
from .mppi import MPPIConfig, MPPIController
from .samplers import Sampler, build_from_config, sampler_class
from .sim.base import Plant, RolloutBackend
from .sim.cuda_sections import CUDA_SECTIONS
from .sim.disturbances import DisturbanceConfig, DisturbedPlant, perturb_plant_model
from .sim.models import build_model
from .tasks.cost import LocomotionCost
from .tasks.on_robot import task_for_robot
from .tasks.tracker import WaypointTracker

if TYPE_CHECKING:
    from .robots import Robot

DTYPES = {"float32": torch.float32, "float64": torch.float64}


@dataclass
class EpisodeResult:
    seed: int
    sampler: SamplerConfig
    metrics: EpisodeMetrics
    trace: dict[str, np.ndarray] = field(repr=False)


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode of a batch: its seed and, optionally, its own sampler (same N and H for all)."""

    seed: int
    sampler: SamplerConfig | None = None  # None: the run config's sampler


def on_robot(cfg: RunConfig) -> tuple[RunConfig, "Robot"]:
    """The run's robot, and the run config with its task as a run on that robot reads it
    (`task_for_robot`: the robot's noise, nominal, keyframe and standing height filled in)."""
    robot = build_robot(cfg.robot)
    return dataclasses.replace(cfg, task=task_for_robot(cfg.task, robot)), robot


def build_sampler(cfg: RunConfig, sampler_cfg: SamplerConfig | None = None) -> Sampler:
    """A sampler with the first waypoint's gait noise and the robot's control limits."""
    cfg, robot = on_robot(cfg)
    first_gait = cfg.task.waypoints[0].gait
    sigma = np.resize(np.asarray(cfg.task.noise_sigma[first_gait], dtype=np.float64), robot.action_dim)
    sampler = build_from_config(sampler_cfg or cfg.sampler, cfg.mppi.horizon, sigma, robot.ctrl_min, robot.ctrl_max)
    return sampler.to(device=cfg.backend.device, dtype=DTYPES[cfg.backend.dtype])


def _sampler_key(sc: SamplerConfig) -> tuple:
    """What makes two episodes' samplers the same (they then share one controller)."""
    per_step = sampler_class(sc._target_).one_knot_per_step
    return (sc._target_, None if per_step else sc.num_knots, repr(sorted((sc.params or {}).items())), sc.noise_mode,
            sc.noise_correlation, sc.sigma_scale)


@dataclass
class _ControllerGroup:
    """The episodes of a batch that share one sampler: one MPPIController over their rows."""

    controller: MPPIController
    rows: torch.Tensor  # (B_g,) long indices into the batch
    generators: list[torch.Generator]
    noise_scale: float  # noise_mode's factor (1, or the basis' variance-matching one) times sigma_scale


def _controller_groups(cfg: RunConfig, episodes: Sequence[EpisodeSpec], like: dict) -> list[_ControllerGroup]:
    mppi = MPPIConfig.from_settings(cfg.mppi)
    by_sampler: dict[tuple, list[int]] = {}
    for b, ep in enumerate(episodes):
        by_sampler.setdefault(_sampler_key(ep.sampler or cfg.sampler), []).append(b)
    groups = []
    for rows in by_sampler.values():
        sampler = build_sampler(cfg, episodes[rows[0]].sampler)
        controller = MPPIController(sampler, mppi, shift_steps=1.0 / cfg.task.plan_steps_per_control)
        initial = torch.tensor(np.resize(np.asarray(cfg.task.initial_nominal, dtype=np.float64), sampler.action_dim), **like)
        controller.reset(initial, len(rows))
        generators = [torch.Generator(device=like["device"]).manual_seed(int(episodes[b].seed)) for b in rows]
        chosen = episodes[rows[0]].sampler or cfg.sampler
        scale = controller.noise_sampler.noise_scale_for(chosen.noise_mode) * chosen.sigma_scale
        groups.append(_ControllerGroup(controller, torch.tensor(rows, device=like["device"]), generators, scale))
    return groups


def build_backend(cfg: RunConfig, batch_size: int, seeds: Sequence[int] | None = None) -> tuple[RolloutBackend, Plant]:
    """Planning-model rollout backend and plant for the configured backend.

    The plant steps `planner dt / plant dt` times per control step, carries the configured
    disturbances (model changes, pushes from per-episode streams of `seeds`, action delay).
    """
    cfg, robot = on_robot(cfg)
    planner = build_model(cfg.task.terrain, cfg.task.planner_model, robot)
    plant_model = build_plant_model(cfg)
    substeps = round(cfg.task.control_period / cfg.task.plant_model.timestep)
    if cfg.backend.name == "cpu":
        from .sim.mujoco_cpu import CpuPlant, CpuRolloutBackend

        backend: RolloutBackend = CpuRolloutBackend(planner, cfg.backend.nthread)
        plant: Plant = CpuPlant(plant_model, batch_size, cfg.task.start_keyframe, substeps=substeps)
    else:
        from .sim.mujoco_warp import WarpPlant, WarpRolloutBackend  # imported lazily: needs warp

        backend = WarpRolloutBackend(planner, batch_size=batch_size, num_samples=cfg.mppi.num_samples, horizon=cfg.mppi.horizon,
                                     nconmax=cfg.backend.nconmax, njmax=cfg.backend.njmax)
        plant = WarpPlant(plant_model, batch_size, cfg.task.start_keyframe, substeps=substeps)
    dist = _disturbance(cfg)
    if not dist.is_null():
        plant = DisturbedPlant(plant, dist, seeds if seeds is not None else range(batch_size), cfg.task.control_period)
    return backend, plant


def _disturbance(cfg: RunConfig) -> DisturbanceConfig:
    d = cfg.disturbance
    return DisturbanceConfig(
        d.push_impulse, d.push_interval_steps, d.push_duration_steps, d.friction_scale, d.payload_mass,
        d.action_delay_steps, list(d.contact_solref) if d.contact_solref else None,
    )


def build_plant_model(cfg: RunConfig):
    """The plant's MjModel: the task's plant_model physics with the model-level disturbances."""
    return perturb_plant_model(build_model(cfg.task.terrain, cfg.task.plant_model, build_robot(cfg.robot)), _disturbance(cfg))


@dataclass
class _LoopState:
    """What the lockstep loop carries from one control step to the next (for checkpoints)."""

    plant: Plant
    tracker: WaypointTracker
    groups: list[_ControllerGroup]
    trace: dict[str, np.ndarray]  # (B, T, ...) preallocated
    steps_run: np.ndarray  # (B,)
    failure: np.ndarray  # (B,) object
    active: np.ndarray  # (B,) bool

    def capture(self, next_step: int) -> dict:
        """The state before control step `next_step` (CPU tensors, lists, strings)."""
        return {
            "step": next_step,
            "plant": self.plant.state_dict(),
            "tracker": self.tracker.state_dict(),
            "controllers": [g.controller.state_dict() for g in self.groups],
            "generators": [generator_states(g.generators) for g in self.groups],
            "trace": {k: torch.from_numpy(v[:, :next_step].copy()) for k, v in self.trace.items()},
            "steps_run": torch.from_numpy(self.steps_run.copy()),
            "failure": [str(f) for f in self.failure],
            "active": torch.from_numpy(self.active.copy()),
        }

    def restore(self, saved: dict) -> int:
        """Load `capture`'s output in place; returns the control step to continue from."""
        if len(saved["controllers"]) != len(self.groups):
            raise ValueError(f"checkpoint has {len(saved['controllers'])} controller groups, this batch {len(self.groups)}")
        step = int(saved["step"])
        self.plant.load_state_dict(saved["plant"])
        self.tracker.load_state_dict(saved["tracker"])
        for group, controller, generators in zip(self.groups, saved["controllers"], saved["generators"]):
            group.controller.load_state_dict(controller)
            set_generator_states(group.generators, generators)
        for name, values in saved["trace"].items():
            self.trace[name][:, :step] = values.numpy()
        self.steps_run[:] = saved["steps_run"].numpy()
        self.failure[:] = saved["failure"]
        self.active[:] = saved["active"].numpy()
        return step


def _steady(iter_ms: np.ndarray, warmup: np.ndarray) -> np.ndarray:
    """The iteration times without the warm-up steps (all of them if nothing else is left)."""
    steady = iter_ms[~warmup]
    return steady if steady.size else iter_ms


def _new_trace(B: int, T: int, m: int, plant: Plant) -> dict[str, np.ndarray]:
    """The per-step records of B episodes of up to T control steps, preallocated."""
    return {
        "qpos": np.zeros((B, T, plant.state()[0].shape[1])),
        "qvel": np.zeros((B, T, plant.state()[1].shape[1])),
        "ctrl": np.zeros((B, T, m)),
        "actuator_force": np.zeros((B, T, m)),
        "goal_index": np.zeros((B, T), dtype=np.int64),
        "iter_ms": np.zeros((B, T)),
        # the first step of a process (also of a resumed one) captures the CUDA graphs and loads
        # kernels: it is kept in iter_ms but left out of ms_per_iter, which is the steady rate
        "timing_warmup": np.zeros((B, T), dtype=bool),
    }


@dataclass
class _Planner:
    """What one MPPI iteration over the batch uses: the controller groups, the rollouts and the
    cost, and the (B, N, H, m) controls / (B, m) action buffers every step reuses."""

    groups: list[_ControllerGroup]
    backend: RolloutBackend
    cost: LocomotionCost
    controls: torch.Tensor
    action: torch.Tensor
    like: dict
    stride: int  # control steps per planning step: the gait references are read that far apart

    def plan(self, qpos: torch.Tensor, qvel: torch.Tensor, refs: dict, active_t: torch.Tensor) -> torch.Tensor:
        """One iteration: the task's references, N samples per controller, their rollouts' costs,
        the update. Returns the (B, m) actions to apply."""
        like = self.like
        self.cost.set_reference(*(torch.as_tensor(refs[k], **like) for k in ("joint_ref", "goal_pos", "quat_ref", "base_vel_ref")))
        sigma = torch.as_tensor(refs["sigma"], **like)
        batches = []
        for group in self.groups:
            batches.append(group.controller.sample(group.generators, sigma[group.rows] * group.noise_scale))
            self.controls[group.rows] = batches[-1].controls
        costs = self.backend.rollout_costs(qpos.to(**like), qvel.to(**like), self.controls, self.cost)
        for group, batch in zip(self.groups, batches):
            self.action[group.rows] = group.controller.update(batch, costs[group.rows], active_t[group.rows])
        return self.action


def _control_step(loop: _LoopState, planner: _Planner, step: int, first_step: int, horizon: int, sync: Callable) -> None:
    """Control step `step` of the active episodes: plan (timed), apply the action, record it, and
    end the episodes that succeeded, fell or diverged."""
    plant, tracker, trace, active = loop.plant, loop.tracker, loop.trace, loop.active
    qpos, qvel = plant.state()
    refs = tracker.references(qpos.cpu().numpy(), horizon, planner.stride)
    active_t = torch.from_numpy(active).to(planner.like["device"])
    sync()
    start = time.perf_counter()
    action = planner.plan(qpos, qvel, refs, active_t)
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
    trace["timing_warmup"][rows, step] = step == first_step
    loop.steps_run[rows] = step + 1

    diverged = plant.diverged().cpu().numpy() | ~np.all(np.isfinite(qpos_np), axis=1)
    tracker.after_step(qpos_np, step, active)
    loop.failure[active & diverged] = "diverged"
    loop.failure[active & ~diverged & tracker.fallen] = "fell"
    active &= ~(tracker.success | tracker.fallen | diverged)


def _episode_results(cfg: RunConfig, episodes: Sequence[EpisodeSpec], loop: _LoopState, plant_model) -> list[EpisodeResult]:
    """Each episode's metrics (smoothness from a contact replay on the plant model) and trace."""
    tracker = loop.tracker
    loop.failure[~tracker.success & (loop.failure == "")] = "timeout"
    results = []
    for b, episode in enumerate(episodes):
        n = int(loop.steps_run[b])
        ep_trace = {k: v[b, :n] for k, v in loop.trace.items()}
        success = bool(tracker.success[b])
        metrics = episode_metrics(
            success, "none" if success else str(loop.failure[b]), int(tracker.success_step[b]) if success else n,
            _steady(ep_trace["iter_ms"], ep_trace["timing_warmup"]), ep_trace["ctrl"], ep_trace["actuator_force"], ep_trace["qpos"],
        )
        metrics = dataclasses.replace(metrics, **smoothness_metrics(ep_trace, plant_model, cfg.task.control_period))
        results.append(EpisodeResult(seed=episode.seed, sampler=episode.sampler or cfg.sampler, metrics=metrics, trace=ep_trace))
    return results


def run_episodes(
    cfg: RunConfig,
    episodes: Sequence[int | EpisodeSpec],
    backend: RolloutBackend | None = None,
    plant: Plant | None = None,
    progress: Callable[[int, np.ndarray], None] | None = None,
    checkpoint: str | os.PathLike | None = None,
    checkpoint_every_s: float = 0.0,
) -> list[EpisodeResult]:
    """Run the episodes in lockstep (B = len(episodes)); one result (metrics + trace) each.

    An int is a seed with the run config's sampler; an EpisodeSpec may bring its own sampler, so
    one batch can compare methods (episodes sharing a sampler share one MPPIController).
    backend / plant may be passed in to reuse them across calls (they are not closed then).
    progress(step, active) is called after every control step.
    checkpoint: a file to resume from if it holds this job's checkpoint (`mppi_torch.checkpoint`),
    and, when checkpoint_every_s > 0, to save the batch in flight to at most that often. The
    caller deletes it once the results are safely written.
    """
    check_device_present(cfg.backend.device)
    job_cfg = cfg  # the job as given names its checkpoint
    cfg, robot = on_robot(cfg)
    episodes = [ep if isinstance(ep, EpisodeSpec) else EpisodeSpec(int(ep)) for ep in episodes]
    B = len(episodes)
    if B == 0:
        raise ValueError("run_episodes needs at least one episode (a seed or an EpisodeSpec), got none")
    device, dtype = torch.device(cfg.backend.device), DTYPES[cfg.backend.dtype]
    like = dict(device=device, dtype=dtype)
    owns = backend is None
    H, m, N = cfg.mppi.horizon, robot.action_dim, cfg.mppi.num_samples
    with CUDA_SECTIONS.exclusive():  # allocation and kernel loading: no other thread may be capturing
        if owns:
            backend, plant = build_backend(cfg, B, [ep.seed for ep in episodes])
        groups = _controller_groups(cfg, episodes, like)
        planner = _Planner(groups, backend, LocomotionCost(cfg.task.cost, B, H, **like), torch.empty(B, N, H, m, **like),
                           torch.empty(B, m, **like), like, cfg.task.plan_steps_per_control)
        tracker = WaypointTracker(cfg.task, B, robot)
        plant.reset()

    T = cfg.max_steps
    loop = _LoopState(plant, tracker, groups, _new_trace(B, T, m, plant), np.zeros(B, dtype=np.int64),
                      np.array([""] * B, dtype=object), np.ones(B, dtype=bool))
    # the timing fence waits for this thread's stream only, so episode threads on other streams overlap
    sync = torch.cuda.current_stream(device).synchronize if device.type == "cuda" else (lambda: None)
    fingerprint = job_fingerprint(job_cfg, episodes) if checkpoint is not None else ""
    saved = load_checkpoint(checkpoint, fingerprint) if checkpoint is not None else None
    first_step = 0
    if saved is not None:
        with CUDA_SECTIONS.exclusive():  # copies onto the device: not while another thread captures
            first_step = loop.restore(saved)
    last_save = time.monotonic()
    # Warp's CPU device steps eagerly, and concurrent eager launches crash Warp; the backend's
    # EAGER_LAUNCHES lock prevents that, and taking whole steps in turn here also keeps the
    # other threads' launches out of each thread's timed iteration
    eager_warp = cfg.backend.name == "warp" and not backend.use_graph

    try:
        for step in range(first_step, T):
            # the first step captures the graphs (exclusive); later ones only replay them
            with CUDA_SECTIONS.exclusive() if step == first_step or eager_warp else CUDA_SECTIONS.shared():
                _control_step(loop, planner, step, first_step, H, sync)
                if progress is not None:
                    progress(step, loop.active)
                if not loop.active.any():
                    break
                if checkpoint_every_s > 0 and time.monotonic() - last_save >= checkpoint_every_s:
                    save_checkpoint(checkpoint, fingerprint, loop.capture(step + 1))
                    last_save = time.monotonic()
    finally:
        if owns:
            with CUDA_SECTIONS.exclusive():
                backend.close()
                plant.close()
    return _episode_results(cfg, episodes, loop, plant.model)
