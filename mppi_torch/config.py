"""The run's configuration: `RunConfig`, composed of each subsystem's typed schema, and its checks.

Each schema and its value checks live beside the code they configure (the table in docs/design.md):
the task (`mppi_torch.tasks.settings`: waypoints, cost, terrain, models), the robot
(`mppi_torch.robots.settings`), the sampler (`mppi_torch.samplers.settings`), the optimizer
(`mppi_torch.optimizers.settings`), the shell's ``mppi`` group (`mppi_torch.controller_settings`),
the backend and the disturbances (`mppi_torch.sim.settings`, `mppi_torch.sim.disturbance_settings`)
and real time (`mppi_torch.realtime_settings`). This module composes them into `RunConfig`, runs
their checks in one pass (`validate_run_config`) and re-exports their names, so
``from mppi_torch.config import TaskConfig`` keeps working. Hydra rejects unknown groups/keys and
wrong types by itself (the schemas make that possible); `check_overrides`
(`mppi_torch.overrides`) names, before Hydra runs, the keys an unknown override key could have
been. Both raise `ConfigError` with a message naming the bad value and the valid choices.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, List, Optional, Sequence

from omegaconf import MISSING

from .controller_settings import (DELAY_SAMPLINGS, NOMINAL_MODES, SAMPLE_AROUND, MPPIConfig, MPPISettings, check_mppi,
                                  move_deprecated)
from .errors import ConfigError, check as _check
from .optimizers.settings import OptimizerConfig, check_optimizer
from .overrides import check_override_keys
from .paths import CONF_DIR
from .pool_settings import PoolSettings
from .realtime_settings import RealtimeSettings, check_realtime
from .robots.settings import (DEFAULT_ROBOT, FootConfig, GaitConfig, LegConfig, RobotConfig, build_robot, robot_config,
                              with_robot_map)
from .samplers.settings import SamplerConfig, check_sampler
from .sim.disturbance_settings import DisturbanceSettings, check_disturbance, contact_solref_label
from .sim.settings import BACKENDS, BackendConfig, check_backend, check_device, check_device_present
from .tasks.settings import (CONDIMS, CONES, PAPER_SCENES, SOLVERS, CostWeightsConfig, ModelConfig, TaskConfig,
                             TerrainConfig, WaypointConfig, check_task, check_terrain, paper_terrain)

# Config keys that change nothing a run computes (progress, bookkeeping, thread counts): kept out of
# a job's checkpoint fingerprint and out of its run directory's name (mppi_torch.rows)
BOOKKEEPING_KEYS: tuple[str, ...] = (
    "progress", "save_trace", "output_dir", "resume", "checkpoint_every_s", "sweep_name", "backend.nthread",
    "backend.torch_threads", "pool", "pool.slots", "pool.max_wall_s",
)


@dataclass
class RunConfig:
    task: TaskConfig = MISSING
    robot: RobotConfig = MISSING
    sampler: SamplerConfig = field(default_factory=SamplerConfig)
    optimizer: OptimizerConfig = field(default_factory=OptimizerConfig)
    backend: BackendConfig = field(default_factory=BackendConfig)
    mppi: MPPISettings = field(default_factory=MPPISettings)
    disturbance: DisturbanceSettings = field(default_factory=DisturbanceSettings)
    realtime: RealtimeSettings = field(default_factory=RealtimeSettings)
    pool: PoolSettings = field(default_factory=PoolSettings)  # the episode pool (mppi_torch.pool)
    # the planning-model preset (conf/planner/NAME.yaml) the run's planner_model comes from;
    # "task": the task's own, the reference's physics
    planner_preset: str = "task"
    seed: int = 0
    max_steps: int = 4000
    num_episodes: int = 1
    progress: bool = True
    save_trace: bool = True
    output_dir: Optional[str] = None  # None: Hydra's run directory
    sweep_name: str = "default"  # multirun output goes to runs/sweeps/<sweep_name>/<overrides>
    resume: bool = True  # skip a run whose results.json exists (a rerun of a killed sweep)
    # save the episodes in flight to <run dir>/checkpoint.pt at most this often (0: never); a
    # rerun of a killed job continues from there instead of from step 0
    checkpoint_every_s: float = 120.0
    # pack several methods into one process: each optimizer x sampler x num_episodes seeds, in lockstep
    batch_samplers: List[SamplerConfig] = field(default_factory=list)
    batch_optimizers: List[OptimizerConfig] = field(default_factory=list)


def check_overrides(overrides: Sequence[str], groups: Sequence[str] = ()) -> None:
    """Raise ConfigError for an override key the RunConfig schema does not have, or an optimizer
    parameter the chosen optimizer does not take (`mppi_torch.overrides.check_override_keys`)."""
    check_override_keys(RunConfig, overrides, groups)


def validate_run_config(cfg: Any) -> None:
    """Value checks beyond types, each subsystem's in turn. Raises ConfigError naming the bad value
    and valid choices. First the value walk over every field (`mppi_torch.checks`: finiteness and
    ranges), so that no check below computes with a NaN or an inf; then moves the deprecated
    ``mppi.temperature`` / ``mppi.weighting`` into the params of the run's MPPI optimizers
    (`controller_settings.move_deprecated`)."""
    from .checks import check_values

    try:
        check_values(cfg, with_robot_map(cfg.robot))
    except ValueError as err:
        raise ConfigError(str(err)) from None
    _check(cfg.checkpoint_every_s >= 0, f"checkpoint_every_s={cfg.checkpoint_every_s} must be >= 0 (0: no checkpoints)")
    move_deprecated(cfg)
    m = cfg.mppi
    check_mppi(m)
    check_sampler("sampler", cfg.sampler, m.horizon)
    check_optimizer("optimizer", cfg.optimizer, m)
    for i, oc in enumerate(cfg.batch_optimizers):
        check_optimizer(f"batch_optimizers[{i}]", oc, m)
    check_backend(cfg.backend)
    t = cfg.task
    check_task(t, build_robot(cfg.robot))
    robot = build_robot(cfg.robot)
    if t.start_keyframe is not None and t.start_keyframe != robot.start_keyframe:  # one of the robot model's
        try:
            build_robot(dataclasses.replace(with_robot_map(cfg.robot), start_keyframe=t.start_keyframe))
        except ConfigError as err:
            raise ConfigError(f"task.{str(err).removeprefix('robot.')}") from None
    for i, sc in enumerate(cfg.batch_samplers):
        check_sampler(f"batch_samplers[{i}]", sc, m.horizon)
    check_disturbance(cfg.disturbance)
    _check(t.plan_steps_per_control == 1 or m.assumed_delay_steps == 0,
           f"mppi.assumed_delay_steps={m.assumed_delay_steps} needs the planner to step at the control period "
           f"(task.planner_model.timestep={t.planner_model.timestep}, task.control_period={t.control_period})")
    check_realtime(cfg)
    try:
        cfg.pool.check()
    except ValueError as err:
        raise ConfigError(str(err)) from None
    _check(cfg.max_steps >= 1, f"max_steps={cfg.max_steps} must be >= 1")
    _check(cfg.num_episodes >= 1, f"num_episodes={cfg.num_episodes} must be >= 1")


__all__ = [
    "BACKENDS", "BOOKKEEPING_KEYS", "CONDIMS", "CONES", "CONF_DIR", "DEFAULT_ROBOT", "DELAY_SAMPLINGS", "NOMINAL_MODES",
    "PAPER_SCENES", "SAMPLE_AROUND", "SOLVERS", "BackendConfig", "ConfigError", "CostWeightsConfig",
    "DisturbanceSettings", "FootConfig", "GaitConfig", "LegConfig", "MPPIConfig", "MPPISettings", "ModelConfig",
    "OptimizerConfig", "PoolSettings", "RealtimeSettings", "RobotConfig", "RunConfig", "SamplerConfig", "TaskConfig", "TerrainConfig",
    "WaypointConfig", "build_robot", "check_device", "check_device_present", "check_overrides", "contact_solref_label",
    "paper_terrain", "robot_config", "validate_run_config", "with_robot_map",
]
