"""Shared / exclusive sections for several episode threads on one GPU.

Threads that each run episodes on their own CUDA stream (the `streams` launcher) can overlap
their graph replays, but a CUDA graph capture must not see another thread's CUDA calls, and Warp
switches a device's current stream globally while capturing. So setup (allocation, kernel loading,
capture) runs in an exclusive section and the steady control steps in shared ones; with one thread
both are free.
"""

from __future__ import annotations

import threading
from contextlib import contextmanager
from typing import Iterator


class SharedExclusiveLock:
    """A readers-writer lock that prefers the writer; re-entrant for the thread holding it exclusively.

    A thread holding it shared must not ask for it exclusively (that would deadlock two such threads).
    """

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._readers = 0
        self._writer: int | None = None
        self._writer_depth = 0
        self._writers_waiting = 0

    @contextmanager
    def shared(self) -> Iterator[None]:
        me = threading.get_ident()
        with self._cond:
            if self._writer == me:  # nested inside this thread's exclusive section
                nested = True
            else:
                nested = False
                while self._writer is not None or self._writers_waiting:
                    self._cond.wait()
                self._readers += 1
        try:
            yield
        finally:
            if not nested:
                with self._cond:
                    self._readers -= 1
                    if self._readers == 0:
                        self._cond.notify_all()

    @contextmanager
    def exclusive(self) -> Iterator[None]:
        me = threading.get_ident()
        with self._cond:
            if self._writer == me:
                self._writer_depth += 1
            else:
                self._writers_waiting += 1
                while self._writer is not None or self._readers:
                    self._cond.wait()
                self._writers_waiting -= 1
                self._writer, self._writer_depth = me, 1
        try:
            yield
        finally:
            with self._cond:
                self._writer_depth -= 1
                if self._writer_depth == 0:
                    self._writer = None
                    self._cond.notify_all()


# one per process: every episode thread on the GPU goes through it
CUDA_SECTIONS = SharedExclusiveLock()


def own_stream(device: str):
    """A context that puts this thread's torch work on a new CUDA stream of `device` (a no-op
    off CUDA), so episode threads overlap instead of queueing on one stream."""
    import contextlib

    import torch

    if str(device).startswith("cuda") and torch.cuda.is_available():
        return torch.cuda.stream(torch.cuda.Stream(device=device))
    return contextlib.nullcontext()
