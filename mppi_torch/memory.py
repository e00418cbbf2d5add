"""What a run's buffers take, estimated from its config before the first step, against what the machine has.

A run of B episodes (num_episodes x batch methods) with N samples over H steps of m controls holds,
for as long as it runs:

- on the torch device, the (B, N, H, m) controls of the rollouts and the noise drawn for them;
- on the CPU backend, what `mujoco.rollout` writes: the (B*N, H, nstate) states and the
  (B*N, H, nsensordata) sensor data, and one MjData per rollout thread;
- on the Warp backend, on the GPU, the Data of B*N worlds (its per-world size read off
  `mujoco_warp.make_data` for the planning model at the run's nconmax / njmax) and the backend's
  (H, B*N, m) control and (B*N, H, nq + nv) state records;
- on the host, the episode trace: (B, max_steps) rows of qpos, qvel, ctrl and actuator force.

The sum leaves out torch's temporaries and the models themselves, so it is a lower bound: a run
refused by `check_run_memory` cannot start here, and one it passes may still be tight.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

from .config import ConfigError

FLOAT_BYTES = {"float32": 4, "float64": 8}
WARP_FLOAT_BYTES = 4  # MuJoCo Warp's Data is float32
# the floors of sim.mujoco_warp.default_capacity: an unset capacity is at least these
WARP_MIN_NCONMAX, WARP_MIN_NJMAX = 16, 32


@dataclass
class MemoryEstimate:
    """Bytes a run needs, by what holds them: on the host, and on a CUDA device (0: none)."""

    host: dict[str, int] = field(default_factory=dict)
    device: dict[str, int] = field(default_factory=dict)

    def describe(self, part: dict[str, int]) -> str:
        """'1.9 TB (rollout states 1.5 TB, ...)': the total and its largest parts."""
        largest = sorted(part.items(), key=lambda item: -item[1])[:3]
        return f"{format_bytes(sum(part.values()))} ({', '.join(f'{name} {format_bytes(b)}' for name, b in largest)})"


def format_bytes(n: float) -> str:
    """'384.0 GB' (powers of 1000; beyond petabytes, '3.1e+06 PB')."""
    for unit in ("B", "KB", "MB", "GB", "TB"):
        if abs(n) < 1000:
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000
    return f"{n:.1f} PB" if n < 1000 else f"{n:.2g} PB"


def run_memory(cfg: Any, batch_size: int | None = None) -> MemoryEstimate:
    """The buffers of a run (a validated RunConfig); batch_size: B, default the job's episodes."""
    from .optimizers import build_optimizer

    B = _batch_size(cfg, batch_size)
    N = max(build_optimizer(o, cfg.mppi).samples_per_iteration for o in (list(cfg.batch_optimizers) or [cfg.optimizer]))
    H, T = cfg.mppi.horizon, cfg.max_steps
    dims = _model_dims(cfg)
    m, rollouts = dims["nu"], B * N
    itemsize = FLOAT_BYTES.get(cfg.backend.dtype, 8)
    estimate = MemoryEstimate()
    on_device = estimate.device if cfg.backend.device.startswith("cuda") else estimate.host
    on_device["controls and noise"] = 2 * rollouts * H * m * itemsize
    if cfg.backend.name == "cpu":
        estimate.host["rollout states"] = rollouts * H * (dims["nstate"] + dims["nsensordata"]) * 8
        estimate.host["rollout threads"] = (cfg.backend.nthread or os.cpu_count() or 1) * dims["data_bytes"]
    else:
        per_world = _warp_world_bytes(cfg)
        worlds = estimate.device if cfg.backend.device.startswith("cuda") else estimate.host
        worlds["MuJoCo Warp worlds"] = rollouts * per_world
        worlds["rollout records"] = rollouts * H * (2 * m + dims["nq"] + dims["nv"]) * WARP_FLOAT_BYTES
    estimate.host["episode trace"] = B * T * (dims["nq"] + dims["nv"] + 2 * m + 3) * 8
    return estimate


def _batch_size(cfg: Any, batch_size: int | None) -> int:
    """B: the episodes run in lockstep (num_episodes for each batch sampler x batch optimizer)."""
    if batch_size is not None:
        return batch_size
    return cfg.num_episodes * max(1, len(cfg.batch_samplers)) * max(1, len(cfg.batch_optimizers))


def machine_memory(device: str) -> tuple[int, int | None]:
    """(bytes of RAM, bytes of the CUDA device's memory or None off CUDA)."""
    ram = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    if not device.startswith("cuda"):
        return ram, None
    import torch

    if not torch.cuda.is_available():
        return ram, None
    _, total = torch.cuda.mem_get_info(torch.device(device))
    return ram, total


def check_run_memory(cfg: Any, batch_size: int | None = None) -> None:
    """ConfigError, in one line, when a run's buffers (`run_memory`) are more than this machine's
    RAM or its CUDA device's memory: it would fail on an allocation once started."""
    estimate = run_memory(cfg, batch_size)
    ram, gpu = machine_memory(cfg.backend.device)
    budget = (f"B={_batch_size(cfg, batch_size)} episodes x mppi.num_samples="
              f"{cfg.mppi.num_samples} x mppi.horizon={cfg.mppi.horizon}, max_steps={cfg.max_steps}")
    knob = "backend.nthread" if cfg.backend.name == "cpu" else "backend.nconmax, backend.njmax"
    hint = f"lower mppi.num_samples, mppi.horizon, num_episodes (or the batch's methods), max_steps or {knob}"
    if sum(estimate.host.values()) > ram:
        raise ConfigError(f"{budget} needs at least {estimate.describe(estimate.host)} of RAM; this machine has "
                          f"{format_bytes(ram)}; {hint}")
    if gpu is not None and sum(estimate.device.values()) > gpu:
        raise ConfigError(f"{budget} needs at least {estimate.describe(estimate.device)} on {cfg.backend.device}; it has "
                          f"{format_bytes(gpu)}; {hint}")


def _model_dims(cfg: Any) -> dict[str, int]:
    """nq, nv, nu, nstate, nsensordata and an MjData's buffer bytes of the run's planning model,
    computed once per planning model in a process (a sweep's jobs mostly share one)."""
    import mujoco
    from omegaconf import OmegaConf

    key = OmegaConf.to_yaml(OmegaConf.create({"terrain": OmegaConf.structured(cfg.task.terrain),
                                              "model": OmegaConf.structured(cfg.task.planner_model),
                                              "robot": OmegaConf.structured(cfg.robot)}))
    if key not in _DIMS:
        model = _planning_model(cfg)
        _DIMS[key] = {"nq": model.nq, "nv": model.nv, "nu": model.nu, "nsensordata": model.nsensordata,
                      "nstate": mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS),
                      "data_bytes": mujoco.MjData(model).nbuffer}
    return _DIMS[key]


_DIMS: dict[str, dict[str, int]] = {}  # planning model (its config as YAML) -> its dims


def _planning_model(cfg: Any):
    from .config import build_robot
    from .sim.models import build_model

    return build_model(cfg.task.terrain, cfg.task.planner_model, build_robot(cfg.robot))


def _warp_world_bytes(cfg: Any) -> int:
    """Bytes of one world of a MuJoCo Warp Data for the run's planning model and capacities (an
    unset capacity at default_capacity's floor). Its size is linear in the worlds and, per world,
    in nconmax and njmax: the slopes are read off small Datas made on Warp's CPU device, so that
    no capacity is ever allocated to size it."""
    import dataclasses

    import warp as wp

    import mujoco_warp as mjw

    nconmax = cfg.backend.nconmax or WARP_MIN_NCONMAX
    njmax = cfg.backend.njmax or WARP_MIN_NJMAX
    model = _planning_model(cfg)

    def nbytes(node: Any) -> int:
        total = 0
        for f in dataclasses.fields(node):
            value = getattr(node, f.name)
            if isinstance(value, wp.array):
                total += value.capacity
            elif dataclasses.is_dataclass(value):
                total += nbytes(value)
        return total

    def world(ncon: int, nj: int) -> int:  # the Data of two worlds less that of one
        one, two = (nbytes(mjw.make_data(model, nworld=n, nconmax=ncon, njmax=nj)) for n in (1, 2))
        return two - one

    wp.init()
    c0, j0, step = WARP_MIN_NCONMAX, WARP_MIN_NJMAX, 64
    with wp.ScopedDevice("cpu"):
        base = world(c0, j0)
        per_contact = (world(c0 + step, j0) - base) / step
        per_row = (world(c0, j0 + step) - base) / step
    return max(int(base + per_contact * (nconmax - c0) + per_row * (njmax - j0)), 0)
