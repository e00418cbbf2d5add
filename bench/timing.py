"""Shared timing helper of the bench scripts."""

from __future__ import annotations

import time
from typing import Callable

import numpy as np

from mppi_torch.machine import cpu_model  # noqa: F401 (the benches' CPU model, one definition)


def median_seconds(fn: Callable[[], object], repeats: int, sync: Callable[[], None] = lambda: None) -> float:
    """Median wall seconds of fn() over `repeats` calls, after one warm-up call; sync() fences each."""
    fn()
    sync()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        sync()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def keep_warp_logs_off_stdout() -> None:
    """Warp logs each module load on stdout, which would break the JSON these scripts print there."""
    try:
        import warp
    except ImportError:  # the CPU-only benches run without warp
        return
    warp.config.log_level = warp.LOG_WARNING
