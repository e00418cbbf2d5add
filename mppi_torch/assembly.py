"""Assembly: a run's parts, resolved once from its config.

`resolve(cfg)` builds what every closed loop of a run needs and nothing builds again downstream:
the robot, the task as that robot reads it (`task_for_robot`), the planning and plant models, the
latency model, and the factories for the backend, plant, cost, tracker and the controller of each
episode group (a sampler and an optimizer). The lockstep runner (`mppi_torch.episode`) and the
episode pool (`mppi_torch.pool`) both drive `mppi_torch.loop.ClosedLoop` over a `Run`.

Shapes: B episodes (slots), N samples, H horizon, m action dimensions.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Sequence

import numpy as np
import torch

from .config import MPPIConfig, OptimizerConfig, RunConfig, SamplerConfig, build_robot
from .controller import SamplingController
from .optimizers import build_optimizer
from .realtime import Latency, resolve_latency
from .samplers import Sampler, build_from_config, sampler_class
from .sim.disturbances import DisturbanceConfig, DisturbedPlant, perturb_plant_model
from .sim.models import build_model
from .tasks.cost import LocomotionCost
from .tasks.on_robot import task_for_robot
from .tasks.tracker import WaypointTracker

if TYPE_CHECKING:
    from .robots import Robot
    from .sim.base import Plant, RolloutBackend

DTYPES = {"float32": torch.float32, "float64": torch.float64}


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode: its seed and, optionally, its own sampler and optimizer (the same budget N and
    horizon H for all episodes of a run)."""

    seed: int
    sampler: SamplerConfig | None = None  # None: the run config's sampler
    optimizer: OptimizerConfig | None = None  # None: the run config's optimizer


def sampler_key(sc: SamplerConfig) -> tuple:
    """What makes two episodes' samplers the same (they then share one controller)."""
    per_step = sampler_class(sc._target_).one_knot_per_step
    return (sc._target_, None if per_step else sc.num_knots, repr(sorted((sc.params or {}).items())), sc.noise_mode,
            sc.noise_correlation, sc.sigma_scale)


def optimizer_key(oc: OptimizerConfig) -> tuple:
    """What makes two episodes' optimizers the same (with the same sampler they share one controller)."""
    return oc._target_, repr(sorted((oc.params or {}).items()))


def disturbance_of(cfg: RunConfig) -> DisturbanceConfig:
    """The plant's disturbances of a run config."""
    d = cfg.disturbance
    return DisturbanceConfig(
        d.push_impulse, d.push_interval_steps, d.push_duration_steps, d.friction_scale, d.payload_mass,
        d.action_delay_steps, list(d.contact_solref) if d.contact_solref else None,
    )


def run_latency(cfg: RunConfig) -> Latency:
    """The closed loop's latency model for a run (its backend, task, planner preset, N, control period,
    and its optimizer's rounds per control step after the first)."""
    rounds = build_optimizer(cfg.optimizer, cfg.mppi).iterations(first=False)
    return resolve_latency(cfg.realtime, cfg.backend.name, cfg.task.name, cfg.planner_preset, cfg.mppi.num_samples,
                           cfg.task.control_period, rounds)


@dataclass
class Run:
    """A run's parts: its config as given (``job``: it names the checkpoint), the same config with
    the task on the run's robot (``cfg``), the robot and the latency model."""

    job: RunConfig
    cfg: RunConfig
    robot: "Robot"
    latency: Latency
    _samplers: dict = field(default_factory=dict, repr=False)

    @property
    def like(self) -> dict:
        """The device and dtype of every tensor of the run's loop."""
        return dict(device=torch.device(self.cfg.backend.device), dtype=DTYPES[self.cfg.backend.dtype])

    def spec(self, episode: int | EpisodeSpec) -> EpisodeSpec:
        """An episode as a spec with its sampler and optimizer filled in from the run config."""
        episode = episode if isinstance(episode, EpisodeSpec) else EpisodeSpec(int(episode))
        return EpisodeSpec(episode.seed, episode.sampler or self.cfg.sampler, episode.optimizer or self.cfg.optimizer)

    def method_key(self, episode: EpisodeSpec) -> tuple:
        """What makes two episodes share one controller: the same sampler and optimizer."""
        episode = self.spec(episode)
        return sampler_key(episode.sampler), optimizer_key(episode.optimizer)

    def sampler(self, sampler_cfg: SamplerConfig | None = None) -> Sampler:
        """A sampler with the first waypoint's gait noise and the robot's control limits, on the
        run's device and dtype."""
        cfg, robot = self.cfg, self.robot
        first_gait = cfg.task.waypoints[0].gait
        sigma = np.resize(np.asarray(cfg.task.noise_sigma[first_gait], dtype=np.float64), robot.action_dim)
        sampler = build_from_config(sampler_cfg or cfg.sampler, cfg.mppi.horizon, sigma, robot.ctrl_min, robot.ctrl_max)
        return sampler.to(**self.like)

    def controller(self, episode: EpisodeSpec) -> tuple[SamplingController, float]:
        """A controller shell (no rows yet: `SamplingController.keep_and_start` adds them) for the
        episode's sampler and optimizer, and its noise factor (noise_mode's, times sigma_scale)."""
        episode = self.spec(episode)
        mppi = MPPIConfig.from_settings(self.cfg.mppi)
        controller = SamplingController(self.sampler(episode.sampler), mppi,
                                        shift_steps=1.0 / self.cfg.task.plan_steps_per_control,
                                        optimizer=build_optimizer(episode.optimizer, mppi))
        scale = controller.noise_sampler.noise_scale_for(episode.sampler.noise_mode) * episode.sampler.sigma_scale
        return controller, scale

    def initial_nominal(self) -> torch.Tensor:
        """(m,) the task's initial nominal, every episode's first plan's warm start."""
        nominal = np.resize(np.asarray(self.cfg.task.initial_nominal, dtype=np.float64), self.robot.action_dim)
        return torch.tensor(nominal, **self.like)

    @cached_property
    def planner_model(self):
        """The planning model's MjModel (the task's planner physics, or a preset's)."""
        return build_model(self.cfg.task.terrain, self.cfg.task.planner_model, self.robot)

    @cached_property
    def plant_model(self):
        """The plant's MjModel: the task's plant physics with the model-level disturbances."""
        return build_plant_model(self.cfg)

    @property
    def disturbance(self) -> DisturbanceConfig:
        return disturbance_of(self.cfg)

    def backend(self, batch_size: int, num_samples: int) -> "RolloutBackend":
        """The planning rollouts of batch_size controllers x num_samples rollouts per call."""
        cfg = self.cfg
        if cfg.backend.name == "cpu":
            from .sim.mujoco_cpu import CpuRolloutBackend

            return CpuRolloutBackend(self.planner_model, cfg.backend.nthread)
        from .sim.mujoco_warp import WarpRolloutBackend  # imported lazily: needs warp

        return WarpRolloutBackend(self.planner_model, batch_size=batch_size, num_samples=num_samples,
                                  horizon=cfg.mppi.horizon, nconmax=cfg.backend.nconmax, njmax=cfg.backend.njmax)

    def plant(self, batch_size: int, seeds: Sequence[int] | None = None) -> "Plant":
        """batch_size plant copies stepping `control period / plant dt` physics steps per control
        step, with the run's disturbances (pushes from per-episode streams of `seeds`, action delay)."""
        cfg = self.cfg
        substeps = round(cfg.task.control_period / cfg.task.plant_model.timestep)
        if cfg.backend.name == "cpu":
            from .sim.mujoco_cpu import CpuPlant

            plant: "Plant" = CpuPlant(self.plant_model, batch_size, cfg.task.start_keyframe, substeps=substeps)
        else:
            from .sim.mujoco_warp import WarpPlant

            plant = WarpPlant(self.plant_model, batch_size, cfg.task.start_keyframe, substeps=substeps)
        dist = self.disturbance
        if not dist.is_null():
            plant = DisturbedPlant(plant, dist, seeds if seeds is not None else range(batch_size), cfg.task.control_period)
        return plant

    def cost(self, batch_size: int) -> LocomotionCost:
        return LocomotionCost(self.cfg.task.cost, batch_size, self.cfg.mppi.horizon, **self.like)

    def tracker(self, batch_size: int) -> WaypointTracker:
        return WaypointTracker(self.cfg.task, batch_size, self.robot)


def resolve(cfg: RunConfig) -> Run:
    """A run config's parts (`Run`), each built once."""
    robot = build_robot(cfg.robot)
    on_robot = dataclasses.replace(cfg, task=task_for_robot(cfg.task, robot))
    return Run(job=cfg, cfg=on_robot, robot=robot, latency=run_latency(on_robot))


def build_plant_model(cfg: RunConfig):
    """The plant's MjModel of a run config: the task's plant_model physics with the model-level disturbances."""
    return perturb_plant_model(build_model(cfg.task.terrain, cfg.task.plant_model, build_robot(cfg.robot)),
                               disturbance_of(cfg))
