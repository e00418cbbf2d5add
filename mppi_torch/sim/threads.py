"""Who owns the CPU cores while episodes run: the rollout threads, and torch's intra-op pool beside them.

On the CPU backend `mujoco.rollout`'s pool keeps one thread per core busy for most of an iteration,
and the torch work between rollouts (sampling, cost, update on tensors of B*N*H*m elements) is
small. A torch intra-op pool of one thread per core then only adds wake-ups and OpenMP spin-waits
that compete with the rollout threads for the same cores (on a loaded 2-core machine sampling took
22 ms at two torch threads against 0.4 ms at one, and the whole iteration 1.9x as long;
`docs/results/benchmarks/`, the CPU floor). So the CPU backend runs torch at one thread. On the GPU
backend torch's CPU pool has no work during an iteration, and it is left as the process has it.

The count is process-wide (torch's intra-op pool, and MKL's, which `torch.set_num_threads` sets
with it): `run_episodes` sets it for its loop and restores the previous count after. numpy's BLAS
is not called on the loop's arrays, so its pool is left alone. The thread count changes no result
bit at the sizes tested (`tests/test_threads.py`: an episode at N = 256, one and two threads).
"""

from __future__ import annotations

import contextlib
import os
from typing import Iterator

import torch

# per backend, the torch intra-op threads its episodes run with when the config leaves it open
# (None: leave the process's setting)
TORCH_THREADS_POLICY: dict[str, int | None] = {"cpu": 1, "warp": None}


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity: `taskset -c 0,1` gives 2), which is what
    a pool of rollout threads should match; os.cpu_count() counts the machine's."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # no affinity call on this platform
        return os.cpu_count() or 1


def torch_threads_for(backend_name: str, torch_threads: int | None) -> int | None:
    """The torch intra-op thread count to run a backend's episodes with (None: leave it as it is).

    torch_threads: the config's `backend.torch_threads`: None for the backend's policy
    (`TORCH_THREADS_POLICY`), 0 to keep the process's setting, n >= 1 for n threads.
    """
    if torch_threads is None:
        return TORCH_THREADS_POLICY.get(backend_name)
    return int(torch_threads) or None


def set_torch_threads(threads: int | None) -> int | None:
    """Set torch's (and MKL's) intra-op thread count; returns the previous count to restore with
    another call. None changes nothing and returns None."""
    if threads is None:
        return None
    previous = torch.get_num_threads()
    torch.set_num_threads(threads)
    return previous


@contextlib.contextmanager
def torch_intraop_threads(threads: int | None) -> Iterator[None]:
    """`set_torch_threads` for the duration of a block."""
    previous = set_torch_threads(threads)
    try:
        yield
    finally:
        set_torch_threads(previous)
