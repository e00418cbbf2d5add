"""A run's physics backend schema (conf/backend/*.yaml, typed `BackendConfig`) and its checks,
including whether this machine has the device a run asks for (`check_device_present`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from ..errors import ConfigError, check as _check

BACKENDS = ("cpu", "warp")


@dataclass
class BackendConfig:
    name: str = "cpu"
    nthread: Optional[int] = None  # CPU rollout threads; None = one per core
    # torch's intra-op threads during episodes: None = the backend's policy (cpu: 1, beside the
    # rollout threads; warp: unchanged; mppi_torch.sim.threads), 0 = the process's setting, n >= 1
    torch_threads: Optional[int] = None
    device: str = "cpu"  # torch device for sampling, costs and the update
    dtype: str = "float64"
    # MuJoCo Warp rollouts: contacts and constraint rows per world the buffers hold (None: a margin
    # over the peaks a CPU probe of the planning model finds, mppi_torch.sim.mujoco_warp.default_capacity)
    nconmax: Optional[int] = None
    njmax: Optional[int] = None


def check_backend(b: BackendConfig) -> None:
    """backend.*: a known backend, thread counts, buffer sizes, dtype and a device name."""
    _check(b.name in BACKENDS, f"backend.name={b.name!r}; valid: {list(BACKENDS)}")
    _check(b.nthread is None or b.nthread >= 1, f"backend.nthread={b.nthread} must be >= 1")
    _check(b.torch_threads is None or b.torch_threads >= 0,
           f"backend.torch_threads={b.torch_threads} must be >= 0 (0: the process's setting; null: the backend's policy)")
    for key in ("nconmax", "njmax"):
        value = getattr(b, key)
        _check(value is None or value >= 1, f"backend.{key}={value} must be >= 1 (or null: sized from the planning model)")
    _check(b.dtype in ("float32", "float64"), f"backend.dtype={b.dtype!r}; valid: ['float32', 'float64']")
    check_device(b.device)


def check_device(device: str) -> None:
    """backend.device is a torch device name of a kind the backends run on (whether it is here: check_device_present)."""
    import torch

    try:
        parsed = torch.device(device)
    except (RuntimeError, TypeError):
        raise ConfigError(f"backend.device={device!r} is not a device; valid: 'cpu', 'cuda', 'cuda:<index>'") from None
    _check(parsed.type in ("cpu", "cuda"), f"backend.device={device!r}; valid: 'cpu', 'cuda', 'cuda:<index>'")


def check_device_present(device: str) -> None:
    """Raise ConfigError unless this machine has backend.device (else a run dies in its first CUDA call).

    Apart from validate_run_config, so that a GPU experiment's configs still compose and validate
    on a machine without one (planning a sweep, tests); runs call it before they start.
    """
    import torch

    if torch.device(device).type != "cuda":
        return
    _check(
        torch.cuda.is_available(),
        f"backend.device={device!r} but this machine has no CUDA device; use backend=cpu (MuJoCo on the CPU), "
        "or backend.device=cpu for MuJoCo Warp on Warp's CPU device (slow)",
    )
    count, index = torch.cuda.device_count(), torch.device(device).index
    _check(index is None or index < count, f"backend.device={device!r}: this machine has {count} CUDA device(s)")

