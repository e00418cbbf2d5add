"""The lockstep runner: B closed-loop episodes from control step 0, one per slot of the one loop.

`run_episodes` drives `mppi_torch.loop.ClosedLoop` with one slot per episode and no refills:
every episode starts at step 0 and the batch runs until its last episode ends. Each episode's
numbers are those it would have alone (per-episode generators and state). The episode pool
(`mppi_torch.pool`) drives the same loop with fewer slots than episodes.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Sequence

import numpy as np
import torch

from .assembly import (DTYPES, EpisodeSpec, Run, build_plant_model, disturbance_of, optimizer_key, resolve, run_latency,
                       sampler_key)
from .checkpoint import job_fingerprint, load_checkpoint, save_checkpoint
from .config import RunConfig, SamplerConfig, check_device_present
from .interrupts import Interrupted, StopSignals
from .loop import ClosedLoop, ControllerGroup, EpisodeResult
from .samplers import Sampler
from .memory import check_run_memory
from .sim.base import Plant, RolloutBackend
from .sim.cuda_sections import CUDA_SECTIONS
from .sim.threads import set_torch_threads, torch_threads_for

if TYPE_CHECKING:
    from .robots import Robot

__all__ = ["DTYPES", "EpisodeResult", "EpisodeSpec", "build_backend", "build_plant_model", "build_sampler",
           "controller_groups", "on_robot", "run_episodes", "run_latency", "sampler_key", "optimizer_key",
           "disturbance_of"]


def on_robot(cfg: RunConfig) -> tuple[RunConfig, "Robot"]:
    """The run's robot, and the run config with its task as a run on that robot reads it
    (`task_for_robot`: the robot's noise, nominal, keyframe and standing height filled in)."""
    run = resolve(cfg)
    return run.cfg, run.robot


def build_sampler(cfg: RunConfig, sampler_cfg: SamplerConfig | None = None) -> Sampler:
    """A sampler with the first waypoint's gait noise and the robot's control limits."""
    return resolve(cfg).sampler(sampler_cfg)


def build_backend(cfg: RunConfig, batch_size: int, seeds: Sequence[int] | None = None,
                  num_samples: int | None = None) -> tuple[RolloutBackend, Plant]:
    """Planning-model rollout backend and plant for the configured backend (`Run.backend`,
    `Run.plant`); num_samples: the rollouts per controller of one backend call (default
    mppi.num_samples; fewer for optimizers that split the budget over several rounds)."""
    run = resolve(cfg)
    return run.backend(batch_size, num_samples or cfg.mppi.num_samples), run.plant(batch_size, seeds)


def controller_groups(cfg: RunConfig, episodes: Sequence[int | EpisodeSpec]) -> list[ControllerGroup]:
    """The controller groups a lockstep batch of ``episodes`` starts with: one per sampler and
    optimizer, over the episodes' rows, with their generators."""
    run = resolve(cfg)
    specs = [run.spec(ep) for ep in episodes]
    groups: dict[tuple, ControllerGroup] = {}
    for b, spec in enumerate(specs):
        key = run.method_key(spec)
        if key not in groups:
            controller, scale = run.controller(spec)
            groups[key] = ControllerGroup(controller, scale)
        groups[key].slots.append(b)
        groups[key].generators.append(torch.Generator(device=run.like["device"]).manual_seed(int(spec.seed)))
    for group in groups.values():
        group.controller.reset(run.initial_nominal(), len(group.slots))
        group.set_slots(group.slots, group.generators, run.like["device"])
    return list(groups.values())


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
    episodes = [ep if isinstance(ep, EpisodeSpec) else EpisodeSpec(int(ep)) for ep in episodes]
    B = len(episodes)
    if B == 0:
        raise ValueError("run_episodes needs at least one episode (a seed or an EpisodeSpec), got none")
    run = resolve(cfg)
    with CUDA_SECTIONS.exclusive():  # allocation and kernel loading: no other thread may be capturing
        loop = ClosedLoop(run, B, episodes, backend, plant, [ep.seed for ep in episodes])
        loop.start(list(range(B)), episodes, list(range(B)))
    fingerprint = job_fingerprint(cfg, episodes) if checkpoint is not None else ""
    saved = load_checkpoint(checkpoint, fingerprint) if checkpoint is not None else None
    if saved is not None:
        with CUDA_SECTIONS.exclusive():  # copies onto the device: not while another thread captures
            loop.restore(saved, lambda i: episodes[i])
    return _drive_lockstep(loop, run, progress, checkpoint, checkpoint_every_s, fingerprint, stop, B)


def _drive_lockstep(loop: ClosedLoop, run: Run, progress, checkpoint, checkpoint_every_s: float,
                    fingerprint: str, stop: StopSignals | None, B: int) -> list[EpisodeResult]:
    cfg = run.cfg
    last_save = time.monotonic()
    # Warp's CPU device steps eagerly, and concurrent eager launches crash Warp; the backend's
    # EAGER_LAUNCHES lock prevents that, and taking whole steps in turn here also keeps the
    # other threads' launches out of each thread's timed iteration
    eager_warp = cfg.backend.name == "warp" and not loop.backend.use_graph
    # torch's intra-op pool beside the rollout threads: process-wide, restored after the loop
    previous_threads = set_torch_threads(torch_threads_for(cfg.backend.name, cfg.backend.torch_threads))
    ended_before = [int(s) for s in np.nonzero(loop.ended)[0]]  # a checkpoint taken as episodes ended
    pending = list(ended_before)
    try:
        while loop.active.any():
            step = loop.step_index
            # the first step captures the graphs (exclusive); later ones only replay them
            with CUDA_SECTIONS.exclusive() if step == loop.first_step or eager_warp else CUDA_SECTIONS.shared():
                pending += [int(s) for s in loop.step()]
                if progress is not None:
                    progress(step, loop.active)
                if not loop.active.any():
                    break
                if stop is not None and stop.requested:
                    saving = checkpoint is not None and checkpoint_every_s > 0
                    if saving:
                        save_checkpoint(checkpoint, fingerprint, loop.capture())
                    raise Interrupted(stop.signum, step + 1, Path(checkpoint) if saving else None)
                if checkpoint_every_s > 0 and time.monotonic() - last_save >= checkpoint_every_s:
                    save_checkpoint(checkpoint, fingerprint, loop.capture())
                    last_save = time.monotonic()
        # the slots' results once the batch is done: a lockstep batch reports all its episodes together
        results = dict(zip(pending, loop.finish(pending)))
    finally:
        set_torch_threads(previous_threads)
        with CUDA_SECTIONS.exclusive():
            loop.close()
    return [results[b] for b in range(B)]
