"""The machine a row was measured on: its CPU model and core count, and the GPU of a Warp run.

Timings (``ms_per_iter_*``) and a ``measured`` latency hold for one machine only, so every row says
which one (the ``machine`` column): ``"AMD EPYC 7B13 (2 cores)"``, or with the GPU a MuJoCo Warp
backend ran on, ``"AMD EPYC 7B13 (16 cores) + NVIDIA H100 80GB HBM3"``.
"""

from __future__ import annotations

import functools
import os
import platform
from pathlib import Path


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo's, else what platform says)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def gpu_name(device: str = "cuda") -> str:
    """The CUDA device's name ('' where there is none)."""
    import torch

    if not torch.cuda.is_available() or torch.device(device).type != "cuda":
        return ""
    return torch.cuda.get_device_name(torch.device(device))


@functools.lru_cache(maxsize=None)
def machine_label(backend: str = "cpu", device: str = "cpu") -> str:
    """The ``machine`` column of a row run on ``backend`` ('cpu', 'warp') with torch ``device``:
    the CPU model and core count, and for a Warp run the GPU's name."""
    label = f"{cpu_model()} ({os.cpu_count() or 1} cores)"
    gpu = gpu_name(device) if backend == "warp" else ""
    return f"{label} + {gpu}" if gpu else label
