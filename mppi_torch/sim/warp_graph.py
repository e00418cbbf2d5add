"""CUDA-graph capture of the rollout loop: the loop runs once eagerly (loading Warp's kernels and
filling a private torch memory pool), then once more under `wp.ScopedCapture` on a side stream,
and every later call replays the graph on torch's current stream."""

from __future__ import annotations

import torch
import warp as wp

from .base import StageCost


class _nullctx:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


class GraphCapture:
    """The capture half of `WarpRolloutBackend`: needs its ``_loop(stage_cost)``, ``device``,
    ``wp_device`` and the ``_graph``, ``_mempool``, ``_capture_stream`` and ``_wp_streams`` fields
    it sets up."""

    def _wp_stream(self, torch_stream):
        key = torch_stream.cuda_stream
        if key not in self._wp_streams:
            self._wp_streams[key] = wp.stream_from_torch(torch_stream)
        return self._wp_streams[key]

    def _capture(self, stage_cost: StageCost) -> None:
        """Warm up once (loads kernels, fills the private torch pool), then capture the loop."""
        self._graph = None
        if self._mempool is None:
            self._mempool = torch.cuda.MemPool() if hasattr(torch.cuda, "MemPool") else None
        if self._capture_stream is None:
            self._capture_stream = torch.cuda.Stream(device=self.device)
        cur = torch.cuda.current_stream(self.device)
        s = self._capture_stream
        s.wait_stream(cur)
        pool_ctx = torch.cuda.use_mem_pool(self._mempool) if self._mempool is not None else _nullctx()
        # torch temporaries of the captured cost live in a private pool: after capture no other
        # tensor can be given their memory, which every replay writes
        with torch.cuda.stream(s), wp.ScopedStream(self._wp_stream(s)), pool_ctx:
            self._loop(stage_cost)  # eager warm-up, same allocations as the capture
            with wp.ScopedCapture(device=self.wp_device, stream=self._wp_stream(s)) as cap:
                self._loop(stage_cost)
        cur.wait_stream(s)
        self._graph = cap.graph
