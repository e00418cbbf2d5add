"""Checkpoints of a batch of episodes in flight, so that a killed long job resumes where it was.

A lockstep batch runs until its last episode ends (up to max_steps control steps), which under a
job scheduler's wall-clock limit, or on a pre-emptible machine, can be longer than one process
lives. A checkpoint holds everything the control loop carries from one step to
the next: the plant's physics state, each controller's nominal and generator states, the
tracker's progress, the disturbance streams, and the trace so far. It is written atomically and
tagged with a fingerprint of the job, so a checkpoint of another job is never resumed.

Resuming on the CPU backend continues bit for bit (tests/test_checkpoint.py). On the Warp
backend the plant state is restored exactly but float32 GPU reductions may order sums
differently in a new process, as they may between any two GPU runs.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import warnings
from pathlib import Path
from typing import Any, Sequence

import torch

from .config import BOOKKEEPING_KEYS
from .io import write_torch

CHECKPOINT_NAME = "checkpoint.pt"
FORMAT_VERSION = 2  # 2: the closed loop's slots (each its episode, start step and controller rows)


def job_fingerprint(cfg: Any, episodes: Sequence[Any]) -> str:
    """sha256 of the run config (minus its top-level bookkeeping fields, config.BOOKKEEPING_KEYS) and
    the episode list."""
    fields = {f.name: getattr(cfg, f.name) for f in dataclasses.fields(cfg) if f.name not in BOOKKEEPING_KEYS}
    text = repr(sorted(fields.items())) + repr(list(episodes))
    return hashlib.sha256(text.encode()).hexdigest()


def save_checkpoint(path: str | os.PathLike, fingerprint: str, state: dict[str, Any]) -> Path:
    """Write {fingerprint, step, ...state} atomically (tensors, numbers, strings, lists, dicts)."""
    payload = {"format": FORMAT_VERSION, "fingerprint": fingerprint, **state}
    return write_torch(path, payload)


def load_checkpoint(path: str | os.PathLike, fingerprint: str) -> dict[str, Any] | None:
    """The checkpoint's state if `path` holds one of this job, else None (with a warning if it
    holds one of another job or cannot be read: the job then starts from step 0)."""
    path = Path(path)
    if not path.exists():
        return None
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # a checkpoint is an optimisation: an unreadable one means a fresh start
        warnings.warn(f"ignoring unreadable checkpoint {path}: {type(err).__name__}: {err}", stacklevel=2)
        return None
    if payload.get("format") != FORMAT_VERSION or payload.get("fingerprint") != fingerprint:
        warnings.warn(f"ignoring checkpoint {path}: it belongs to another job (config or episodes differ)", stacklevel=2)
        return None
    return payload


def generator_states(generators: Sequence[torch.Generator]) -> list[torch.Tensor]:
    return [g.get_state() for g in generators]


def set_generator_states(generators: Sequence[torch.Generator], states: Sequence[torch.Tensor]) -> None:
    if len(states) != len(generators):
        raise ValueError(f"checkpoint has {len(states)} generator states for {len(generators)} generators")
    for g, s in zip(generators, states):
        g.set_state(s)
