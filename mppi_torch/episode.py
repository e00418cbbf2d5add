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
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Sequence

import numpy as np
import torch

from .checkpoint import generator_states, job_fingerprint, load_checkpoint, save_checkpoint, set_generator_states
from .config import MPPIConfig, OptimizerConfig, RunConfig, SamplerConfig, build_robot, check_device_present
from .controller import SamplingController
from .interrupts import Interrupted, StopSignals
from .memory import check_run_memory
from .metrics import EpisodeMetrics, episode_metrics, smoothness_metrics
from .optimizers import build_optimizer
from .realtime import Latency, RealtimeLoop, resolve_latency
from .samplers import Sampler, build_from_config, sampler_class
from .sim.base import Plant, RolloutBackend
from .sim.cuda_sections import CUDA_SECTIONS
from .sim.disturbances import DisturbanceConfig, DisturbedPlant, perturb_plant_model
from .sim.models import build_model
from .sim.threads import set_torch_threads, torch_threads_for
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
    optimizer: OptimizerConfig = field(default_factory=OptimizerConfig)
    # the closed loop's latency (mppi_torch.realtime): its model, steps (measured: the median over the
    # job's plans) and ms (bench: the bench's; measured: the plans' mean)
    latency: Latency = field(default_factory=lambda: Latency("off", 0, 0.0, "none"))


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode of a batch: its seed and, optionally, its own sampler and optimizer (same budget N
    and horizon H for all)."""

    seed: int
    sampler: SamplerConfig | None = None  # None: the run config's sampler
    optimizer: OptimizerConfig | None = None  # None: the run config's optimizer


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


def _optimizer_key(oc: OptimizerConfig) -> tuple:
    """What makes two episodes' optimizers the same (with the same sampler they share one controller)."""
    return oc._target_, repr(sorted((oc.params or {}).items()))


@dataclass
class _ControllerGroup:
    """The episodes of a batch that share one sampler and optimizer: one controller over their rows."""

    controller: SamplingController
    rows: torch.Tensor  # (B_g,) long indices into the batch
    generators: list[torch.Generator]
    noise_scale: float  # noise_mode's factor (1, or the basis' variance-matching one) times sigma_scale


def _controller_groups(cfg: RunConfig, episodes: Sequence[EpisodeSpec], like: dict) -> list[_ControllerGroup]:
    mppi = MPPIConfig.from_settings(cfg.mppi)
    by_method: dict[tuple, list[int]] = {}
    for b, ep in enumerate(episodes):
        key = (_sampler_key(ep.sampler or cfg.sampler), _optimizer_key(ep.optimizer or cfg.optimizer))
        by_method.setdefault(key, []).append(b)
    groups = []
    for rows in by_method.values():
        sampler = build_sampler(cfg, episodes[rows[0]].sampler)
        optimizer = build_optimizer(episodes[rows[0]].optimizer or cfg.optimizer, mppi)
        controller = SamplingController(sampler, mppi, shift_steps=1.0 / cfg.task.plan_steps_per_control, optimizer=optimizer)
        initial = torch.tensor(np.resize(np.asarray(cfg.task.initial_nominal, dtype=np.float64), sampler.action_dim), **like)
        controller.reset(initial, len(rows))
        generators = [torch.Generator(device=like["device"]).manual_seed(int(episodes[b].seed)) for b in rows]
        chosen = episodes[rows[0]].sampler or cfg.sampler
        scale = controller.noise_sampler.noise_scale_for(chosen.noise_mode) * chosen.sigma_scale
        groups.append(_ControllerGroup(controller, torch.tensor(rows, device=like["device"]), generators, scale))
    return groups


def build_backend(cfg: RunConfig, batch_size: int, seeds: Sequence[int] | None = None,
                  num_samples: int | None = None) -> tuple[RolloutBackend, Plant]:
    """Planning-model rollout backend and plant for the configured backend.

    The plant steps `planner dt / plant dt` times per control step, carries the configured
    disturbances (model changes, pushes from per-episode streams of `seeds`, action delay).
    num_samples: the rollouts per controller of one backend call (default mppi.num_samples; fewer
    for optimizers that split the budget over several rounds).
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

        backend = WarpRolloutBackend(planner, batch_size=batch_size, num_samples=num_samples or cfg.mppi.num_samples,
                                     horizon=cfg.mppi.horizon,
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
    realtime: RealtimeLoop | None = None  # None: the world waits for the planner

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
            **({"realtime": self.realtime.state_dict()} if self.realtime is not None else {}),
        }

    def latency_summary(self, cfg: RunConfig) -> Latency:
        """The job's latency as rows record it: a measured latency's median steps and mean ms over
        the plans (the first of a process, which loads kernels, left out)."""
        if self.realtime is None:
            return Latency("off", 0, 0.0, "none")
        latency = self.realtime.latency
        if latency.steps is not None:
            return latency
        planned = self.trace["planned"] & ~self.trace["timing_warmup"]
        ms = self.trace["iter_ms"][planned]
        steps = self.realtime.latencies[1:] or self.realtime.latencies
        return Latency(latency.model, int(np.median(steps)) if steps else 0, float(ms.mean()) if ms.size else 0.0,
                       latency.source)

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
        if self.realtime is not None:
            self.realtime.load_state_dict(saved["realtime"])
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
        # a plan started at this step (every step unless the closed loop pays for planning time)
        "planned": np.zeros((B, T), dtype=bool),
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
        """One control step's planning, the world waiting for it: `rounds`, then the (B, m) actions
        and the warm start by one step."""
        self.rounds(qpos, qvel, refs, active_t)
        for group in self.groups:
            self.action[group.rows] = group.controller.advance()
        return self.action

    def plan_trajectory(self, qpos: torch.Tensor, qvel: torch.Tensor, refs: dict, active_t: torch.Tensor,
                        sent_steps: int) -> torch.Tensor:
        """A plan the plant will follow: `rounds` with the first ``sent_steps`` actions pinned (they are
        executed while it is computed), and its (B, H, m) trajectories; `advance` warm-starts after."""
        for group in self.groups:
            group.controller.sent_steps = sent_steps
        self.rounds(qpos, qvel, refs, active_t)
        trajectory = torch.empty_like(self.controls[:, 0])  # a fresh tensor: the plant follows it for a while
        for group in self.groups:
            trajectory[group.rows] = group.controller.nominal_trajectory()
        return trajectory

    def advance(self, control_steps: int) -> None:
        """Warm-start every controller by the control steps until its next plan."""
        for group in self.groups:
            group.controller.advance_plan(control_steps)

    def rounds(self, qpos: torch.Tensor, qvel: torch.Tensor, refs: dict, active_t: torch.Tensor) -> None:
        """The task's references, then for each round the samples of every controller that plans one
        (N / its iterations each), their rollouts' costs and the optimizer's update."""
        like = self.like
        self.cost.set_reference(*(torch.as_tensor(refs[k], **like) for k in ("joint_ref", "goal_pos", "quat_ref", "base_vel_ref")))
        sigma = torch.as_tensor(refs["sigma"], **like)
        qpos, qvel = qpos.to(**like), qvel.to(**like)
        rounds = [group.controller.iterations for group in self.groups]
        for iteration in range(max(rounds)):
            batches = []
            for group, count in zip(self.groups, rounds):
                if iteration >= count:  # this group is done: its rows keep the last round's controls
                    continue
                batch = group.controller.sample(group.generators, sigma[group.rows] * group.noise_scale, iteration)
                samples = batch.controls.shape[1]
                self.controls[group.rows, :samples] = batch.controls
                if samples < self.controls.shape[1]:  # a group with fewer samples a round: pad with its first
                    self.controls[group.rows, samples:] = batch.controls[:, :1]
                batches.append((group, batch, samples))
            costs = self.backend.rollout_costs(qpos, qvel, self.controls, self.cost)
            for group, batch, samples in batches:
                group.controller.refine(batch, costs[group.rows, :samples], active_t[group.rows])


def _control_step(loop: _LoopState, planner: _Planner, step: int, first_step: int, horizon: int, sync: Callable) -> None:
    """Control step `step` of the active episodes: plan (timed), apply the action, record it, and
    end the episodes that succeeded, fell or diverged."""
    plant, tracker, trace, active = loop.plant, loop.tracker, loop.trace, loop.active
    qpos, qvel = plant.state()
    active_t = torch.from_numpy(active).to(planner.like["device"])

    def timed(plan: Callable[[], torch.Tensor]) -> tuple[torch.Tensor, float]:
        sync()
        start = time.perf_counter()
        out = plan()
        sync()
        return out, (time.perf_counter() - start) * 1e3

    def references() -> dict[str, np.ndarray]:
        # outside the timed plan; under a latency only at the steps a plan starts
        return tracker.references(qpos.cpu().numpy(), horizon, planner.stride)

    if loop.realtime is None:
        refs = references()
        action, elapsed_ms = timed(lambda: planner.plan(qpos, qvel, refs, active_t))
    else:
        def plan_started_now(sent: int) -> tuple[torch.Tensor, float]:
            refs = references()
            return timed(lambda: planner.plan_trajectory(qpos, qvel, refs, active_t, sent))

        action, elapsed_ms = loop.realtime.action(step, plan_started_now, planner.advance, warmup=step == first_step)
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
    trace["iter_ms"][rows, step] = 0.0 if elapsed_ms is None else elapsed_ms
    trace["planned"][rows, step] = elapsed_ms is not None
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
    latency = loop.latency_summary(cfg)
    loop.failure[~tracker.success & (loop.failure == "")] = "timeout"
    results = []
    for b, episode in enumerate(episodes):
        n = int(loop.steps_run[b])
        ep_trace = {k: v[b, :n] for k, v in loop.trace.items()}
        success = bool(tracker.success[b])
        metrics = episode_metrics(
            success, "none" if success else str(loop.failure[b]), int(tracker.success_step[b]) if success else n,
            _steady(ep_trace["iter_ms"][ep_trace["planned"]], ep_trace["timing_warmup"][ep_trace["planned"]]),
            ep_trace["ctrl"], ep_trace["actuator_force"], ep_trace["qpos"],
        )
        metrics = dataclasses.replace(metrics, **smoothness_metrics(ep_trace, plant_model, cfg.task.control_period))
        results.append(EpisodeResult(seed=episode.seed, sampler=episode.sampler or cfg.sampler, metrics=metrics, trace=ep_trace,
                                     optimizer=episode.optimizer or cfg.optimizer, latency=latency))
    return results


def run_latency(cfg: RunConfig) -> Latency:
    """The closed loop's latency model for a run (its backend, task, planner preset, N, control period,
    and its optimizer's rounds per control step after the first)."""
    rounds = build_optimizer(cfg.optimizer, cfg.mppi).iterations(first=False)
    return resolve_latency(cfg.realtime, cfg.backend.name, cfg.task.name, cfg.planner_preset, cfg.mppi.num_samples,
                           cfg.task.control_period, rounds)


def _realtime_loop(cfg: RunConfig, groups: list[_ControllerGroup], planner: _Planner) -> RealtimeLoop | None:
    """The latency-charged loop of a run, or None where the world waits for the planner."""
    latency = run_latency(cfg)
    if latency.off:
        return None
    initial = torch.empty_like(planner.controls[:, 0])  # until the first plan lands: the initial nominal
    for group in groups:
        initial[group.rows] = group.controller.nominal_trajectory()
    return RealtimeLoop(latency, cfg.realtime.plan_from, cfg.task.control_period, initial)


def run_episodes(
    cfg: RunConfig,
    episodes: Sequence[int | EpisodeSpec],
    backend: RolloutBackend | None = None,
    plant: Plant | None = None,
    progress: Callable[[int, np.ndarray], None] | None = None,
    checkpoint: str | os.PathLike | None = None,
    checkpoint_every_s: float = 0.0,
    stop: StopSignals | None = None,
) -> list[EpisodeResult]:
    """Run the episodes in lockstep (B = len(episodes)); one result (metrics + trace) each.

    An int is a seed with the run config's sampler and optimizer; an EpisodeSpec may bring its own,
    so one batch can compare methods (episodes sharing both share one controller).
    backend / plant may be passed in to reuse them across calls (they are not closed then).
    progress(step, active) is called after every control step.
    checkpoint: a file to resume from if it holds this job's checkpoint (`mppi_torch.checkpoint`),
    and, when checkpoint_every_s > 0, to save the batch in flight to at most that often. The
    caller deletes it once the results are safely written.
    stop: once it has a stop requested (a signal), the batch is saved to `checkpoint` (when
    checkpoint_every_s > 0) at the end of the control step and `Interrupted` is raised.
    """
    check_device_present(cfg.backend.device)
    check_run_memory(cfg, batch_size=len(episodes))  # before an allocation the machine cannot hold
    job_cfg = cfg  # the job as given names its checkpoint
    cfg, robot = on_robot(cfg)
    episodes = [ep if isinstance(ep, EpisodeSpec) else EpisodeSpec(int(ep)) for ep in episodes]
    B = len(episodes)
    if B == 0:
        raise ValueError("run_episodes needs at least one episode (a seed or an EpisodeSpec), got none")
    device, dtype = torch.device(cfg.backend.device), DTYPES[cfg.backend.dtype]
    like = dict(device=device, dtype=dtype)
    owns = backend is None
    H, m = cfg.mppi.horizon, robot.action_dim
    with CUDA_SECTIONS.exclusive():  # allocation and kernel loading: no other thread may be capturing
        groups = _controller_groups(cfg, episodes, like)
        N = max(group.controller.samples_per_iteration for group in groups)  # rollouts per controller and call
        if owns:
            backend, plant = build_backend(cfg, B, [ep.seed for ep in episodes], num_samples=N)
        planner = _Planner(groups, backend, LocomotionCost(cfg.task.cost, B, H, **like), torch.empty(B, N, H, m, **like),
                           torch.empty(B, m, **like), like, cfg.task.plan_steps_per_control)
        tracker = WaypointTracker(cfg.task, B, robot)
        plant.reset()

    T = cfg.max_steps
    loop = _LoopState(plant, tracker, groups, _new_trace(B, T, m, plant), np.zeros(B, dtype=np.int64),
                      np.array([""] * B, dtype=object), np.ones(B, dtype=bool), _realtime_loop(cfg, groups, planner))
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
    # torch's intra-op pool beside the rollout threads: process-wide, restored after the loop
    previous_threads = set_torch_threads(torch_threads_for(cfg.backend.name, cfg.backend.torch_threads))

    try:
        for step in range(first_step, T):
            # the first step captures the graphs (exclusive); later ones only replay them
            with CUDA_SECTIONS.exclusive() if step == first_step or eager_warp else CUDA_SECTIONS.shared():
                _control_step(loop, planner, step, first_step, H, sync)
                if progress is not None:
                    progress(step, loop.active)
                if not loop.active.any():
                    break
                if stop is not None and stop.requested:
                    saved = checkpoint is not None and checkpoint_every_s > 0
                    if saved:
                        save_checkpoint(checkpoint, fingerprint, loop.capture(step + 1))
                    raise Interrupted(stop.signum, step + 1, Path(checkpoint) if saved else None)
                if checkpoint_every_s > 0 and time.monotonic() - last_save >= checkpoint_every_s:
                    save_checkpoint(checkpoint, fingerprint, loop.capture(step + 1))
                    last_save = time.monotonic()
    finally:
        set_torch_threads(previous_threads)
        if owns:
            with CUDA_SECTIONS.exclusive():
                backend.close()
                plant.close()
    return _episode_results(cfg, episodes, loop, plant.model)
