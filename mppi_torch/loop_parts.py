"""What the closed loop keeps of each episode: its result, its controller group, its trace.

Shapes: B episodes (slots), N samples, H horizon, m action dimensions, T max_steps.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch

from .controller import SamplingController
from .metrics import EpisodeMetrics
from .realtime import Latency


@dataclass
class EpisodeResult:
    seed: int
    sampler: object
    metrics: EpisodeMetrics
    trace: dict[str, np.ndarray] = field(repr=False)
    optimizer: object = None
    # the closed loop's latency (mppi_torch.realtime): its model, steps (measured: the median over the
    # job's plans) and ms (bench: the bench's; measured: the plans' mean)
    latency: Latency = field(default_factory=lambda: Latency("off", 0, 0.0, "none"))


@dataclass
class ControllerGroup:
    """The episodes in flight that share one sampler and optimizer: one controller over their slots."""

    controller: SamplingController
    noise_scale: float  # noise_mode's factor (1, or the basis' variance-matching one) times sigma_scale
    slots: list[int] = field(default_factory=list)  # in the controller's row order
    generators: list[torch.Generator] = field(default_factory=list)
    index: torch.Tensor | None = None  # slots as a long tensor on the run's device

    def set_slots(self, slots: list[int], generators: list[torch.Generator], device: torch.device) -> None:
        self.slots, self.generators = slots, generators
        self.index = torch.tensor(slots, dtype=torch.long, device=device)


def new_trace(B: int, T: int, nq: int, nv: int, m: int) -> dict[str, np.ndarray]:
    """The per-step records of B episodes of up to T control steps, preallocated."""
    return {
        "qpos": np.zeros((B, T, nq)),
        "qvel": np.zeros((B, T, nv)),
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


def steady(iter_ms: np.ndarray, warmup: np.ndarray) -> np.ndarray:
    """The iteration times without the warm-up steps (all of them if nothing else is left)."""
    kept = iter_ms[~warmup]
    return kept if kept.size else iter_ms
