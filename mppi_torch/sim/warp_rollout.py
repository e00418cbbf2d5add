"""The GPU rollout backend on MuJoCo Warp: B*N rollouts in one `mjw.Data`, the whole horizon as one
CUDA graph.

World index = b * N + n. The rollout loop -- reset the worlds from the start-state buffers, then
H x (copy ctrl_t, `mjw.step`, `cost += stage_cost(state)`) -- reads and writes only static
buffers (warp arrays of the Data, seen from torch through zero-copy views, and torch buffers owned
by the backend), so on CUDA it is captured once as a CUDA graph on a torch stream
(`mppi_torch.sim.warp_graph`) and replayed every call; on Warp's CPU device (and with
``use_graph=False``) the same loop runs eagerly. A world whose step overflowed the capacity
(`mppi_torch.sim.warp_capacity`) gets a +inf cost.
"""

from __future__ import annotations

import math

import mujoco
import torch
import warp as wp

import mujoco_warp as mjw

from .base import StageCost
from .warp_capacity import CAPACITY_OVERFLOWS, EAGER_LAUNCHES, _init_warp, _warn_mask, default_capacity, default_device
from .warp_graph import GraphCapture


class WarpRolloutBackend(GraphCapture):
    """B*N rollouts of H steps on MuJoCo Warp; costs from the torch stage cost, on the device.

    Args:
      model: planning model (host MjModel).
      batch_size, num_samples, horizon: B, N, H the Data and buffers are sized for (other shapes
        passed to `rollout_costs` reallocate and recapture).
      device: warp device ("cuda:0" if CUDA is available else "cpu").
      use_graph: capture the rollout as one CUDA graph (default: on CUDA).
      nconmax, njmax: per-world contact / constraint capacity (default `default_capacity`).
      check_every: host check of the overflow counters every this many calls (0: never
        automatically; `check_overflow()` still works).
      per_step_cost: evaluate the stage cost inside the step loop (one set of torch kernels per
        step) instead of once over the recorded (B, N, H) states after it. Same numbers; the
        default records the states, which keeps the captured loop to mjw.step plus a few copies,
        since at small N each extra kernel per step costs latency, not arithmetic.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        batch_size: int,
        num_samples: int,
        horizon: int,
        *,
        device: str | None = None,
        use_graph: bool | None = None,
        nconmax: int | None = None,
        njmax: int | None = None,
        check_every: int = 50,
        per_step_cost: bool = False,
    ) -> None:
        _init_warp()
        self.model = model
        self.per_step_cost = bool(per_step_cost)
        self.wp_device = wp.get_device(device or default_device())
        self.device = torch.device(wp.device_to_torch(self.wp_device))
        self.use_graph = self.wp_device.is_cuda if use_graph is None else bool(use_graph)
        if self.use_graph and not self.wp_device.is_cuda:
            raise ValueError("use_graph needs a CUDA device")
        if nconmax is None or njmax is None:
            auto_ncon, auto_nj = default_capacity(model)
            nconmax = auto_ncon if nconmax is None else nconmax
            njmax = auto_nj if njmax is None else njmax
        self.nconmax, self.njmax = int(nconmax), int(njmax)
        self.check_every = int(check_every)
        self.nq, self.nv, self.nu = model.nq, model.nv, model.nu
        with wp.ScopedDevice(self.wp_device):
            self.m = mjw.put_model(model)
            _warn_mask(self.m)
        self._calls = 0
        self._graph = None
        self._graph_key = None
        self._stage_cost: StageCost | None = None
        self._mempool = None
        self._capture_stream = None
        self._wp_streams: dict[int, object] = {}
        self.d = None
        self._alloc(batch_size, num_samples, horizon)

    # -- buffers -------------------------------------------------------------------------------

    def _alloc(self, B: int, N: int, H: int) -> None:
        """(Re)allocate the Data for B*N worlds and the static torch buffers."""
        self._graph = None  # the old graph points at the old buffers
        self._graph_key = None
        self.B, self.N, self.H = B, N, H
        nworld = B * N
        if self.d is None or self.d.nworld != nworld:
            # make_data, not put_data: every call sets the state, and put_data refuses a capacity
            # below the template state's contacts
            with wp.ScopedDevice(self.wp_device):
                self.d = mjw.make_data(self.model, nworld=nworld, nconmax=self.nconmax, njmax=self.njmax)
                wp.synchronize_device(self.wp_device)
            d = self.d
            # zero-copy torch views of the Data's state
            self._qpos = wp.to_torch(d.qpos)
            self._qvel = wp.to_torch(d.qvel)
            self._ctrl = wp.to_torch(d.ctrl)
            self._act = wp.to_torch(d.act)
            self._time = wp.to_torch(d.time)
            self._qacc_ws = wp.to_torch(d.qacc_warmstart)
            self._qacc = wp.to_torch(d.qacc)
            self._overflow = wp.to_torch(d.overflow)
            self._nacon = wp.to_torch(d.nacon)
            self._ncollision = wp.to_torch(d.ncollision)
            self._nefc = wp.to_torch(d.nefc)
        like = dict(device=self.device, dtype=self._qpos.dtype)
        self._qpos0_buf = torch.zeros(nworld, self.nq, **like)
        self._qvel0_buf = torch.zeros(nworld, self.nv, **like)
        self._ctrl_buf = torch.zeros(H, nworld, self.nu, **like)
        self._ctrl_bnhm = torch.zeros(B, N, H, self.nu, **like)
        # per-step records for the deferred cost and the overflow peaks (one copy kernel each)
        self._qpos_hist = torch.zeros(nworld, H, self.nq, **like)
        self._qvel_hist = torch.zeros(nworld, H, self.nv, **like)
        self._nacon_hist = torch.zeros(H, *self._nacon.shape, device=self.device, dtype=self._nacon.dtype)
        self._ncollision_hist = torch.zeros(H, *self._ncollision.shape, device=self.device, dtype=self._ncollision.dtype)
        self._nefc_hist = torch.zeros(H, *self._nefc.shape, device=self.device, dtype=self._nefc.dtype)
        self._cost_acc = torch.zeros(nworld, device=self.device, dtype=torch.float64)
        self._cost_out = torch.zeros(nworld, device=self.device, dtype=torch.float64)
        # device-side overflow bookkeeping: OR of the capacity bits, peaks of the counters
        self._overflow_seen = torch.zeros(1, device=self.device, dtype=self._overflow.dtype)
        self._nacon_peak = torch.zeros(1, device=self.device, dtype=self._nacon.dtype)
        self._ncollision_peak = torch.zeros(1, device=self.device, dtype=self._ncollision.dtype)
        self._nefc_peak = torch.zeros(1, device=self.device, dtype=self._nefc.dtype)

    # -- the loop ------------------------------------------------------------------------------

    def _reset_worlds(self) -> None:
        self._qpos.copy_(self._qpos0_buf)
        self._qvel.copy_(self._qvel0_buf)
        self._time.zero_()
        self._qacc_ws.zero_()  # as mj_resetData: no warm start carried over between calls
        self._qacc.zero_()
        if self._act.numel():
            self._act.zero_()
        self._overflow.zero_()
        self._cost_acc.zero_()

    def _step(self, t: int) -> None:
        """Control step t of every world: its ctrl row into the Data, one `mjw.step`."""
        self._ctrl.copy_(self._ctrl_buf[t])
        mjw.step(self.m, self.d)

    def _loop(self, stage_cost: StageCost) -> None:
        """Reset + H steps + costs; reads/writes only static buffers (graph-capturable)."""
        B, N, H = self.B, self.N, self.H
        self._reset_worlds()
        qpos = self._qpos.view(B, N, 1, self.nq)
        qvel = self._qvel.view(B, N, 1, self.nv)
        for t in range(H):
            self._step(t)
            if self.per_step_cost:
                cost = stage_cost(qpos, qvel, self._ctrl_buf[t].view(B, N, 1, self.nu), slice(t, t + 1))
                self._cost_acc.add_(cost.reshape(-1))
            else:
                self._qpos_hist[:, t].copy_(self._qpos)
                self._qvel_hist[:, t].copy_(self._qvel)
            self._nacon_hist[t].copy_(self._nacon)
            self._ncollision_hist[t].copy_(self._ncollision)
            self._nefc_hist[t].copy_(self._nefc)
        if not self.per_step_cost:
            cost = stage_cost(
                self._qpos_hist.view(B, N, H, self.nq), self._qvel_hist.view(B, N, H, self.nv), self._ctrl_bnhm, slice(None)
            )
            self._cost_acc.copy_(cost.sum(dim=-1).reshape(-1))
        torch.maximum(self._nacon_peak, self._nacon_hist.amax().view(1), out=self._nacon_peak)
        torch.maximum(self._ncollision_peak, self._ncollision_hist.amax().view(1), out=self._ncollision_peak)
        torch.maximum(self._nefc_peak, self._nefc_hist.amax().view(1), out=self._nefc_peak)
        bad = (self._overflow & CAPACITY_OVERFLOWS) != 0
        self._overflow_seen.bitwise_or_((self._overflow & CAPACITY_OVERFLOWS).amax().view(1))
        ok = torch.isfinite(self._cost_acc) & ~bad
        torch.where(ok, self._cost_acc, torch.full_like(self._cost_acc, math.inf), out=self._cost_out)

    # -- API -----------------------------------------------------------------------------------

    def rollout_costs(
        self, qpos0: torch.Tensor, qvel0: torch.Tensor, controls: torch.Tensor, stage_cost: StageCost
    ) -> torch.Tensor:
        B, N, H, m = controls.shape
        if m != self.nu:
            raise ValueError(f"controls have {m} actions, the model has nu={self.nu}")
        if (B, N, H) != (self.B, self.N, self.H):
            self._alloc(B, N, H)
        # inputs into the static buffers (device copies; no host round trip)
        self._qpos0_buf.view(B, N, self.nq).copy_(qpos0.detach().unsqueeze(1))
        self._qvel0_buf.view(B, N, self.nv).copy_(qvel0.detach().unsqueeze(1))
        self._ctrl_buf.copy_(controls.detach().reshape(B * N, H, m).transpose(0, 1))
        self._ctrl_bnhm.copy_(controls.detach())
        if self.use_graph:
            key = (B, N, H, id(stage_cost))
            if self._graph is None or self._graph_key != key or self._stage_cost is not stage_cost:
                self._capture(stage_cost)
                self._graph_key, self._stage_cost = key, stage_cost
            wp.capture_launch(self._graph, stream=self._wp_stream(torch.cuda.current_stream(self.device)))
        elif self.wp_device.is_cuda:
            with EAGER_LAUNCHES, wp.ScopedStream(self._wp_stream(torch.cuda.current_stream(self.device))):
                self._loop(stage_cost)
        else:
            with EAGER_LAUNCHES, wp.ScopedDevice(self.wp_device):
                self._loop(stage_cost)
        self._calls += 1
        if self.check_every and self._calls % self.check_every == 0:
            self.check_overflow()
        return self._cost_out.view(B, N).to(controls.dtype, copy=True)

    def overflow_report(self) -> dict[str, int]:
        """Host copy of the overflow bookkeeping since the last reset (syncs the device)."""
        nworld = self.B * self.N
        return dict(
            overflow_bits=int(self._overflow_seen.item()),
            nacon_peak=int(self._nacon_peak.item()),
            ncollision_peak=int(self._ncollision_peak.item()),
            nefc_peak=int(self._nefc_peak.item()),
            naconmax=self.nconmax * nworld,
            nworld=nworld,
        )

    def check_overflow(self) -> None:
        """Raise RuntimeError if any rollout so far overflowed the contact/constraint buffers."""
        r = self.overflow_report()
        if not r["overflow_bits"]:
            return
        nworld = r["nworld"]
        msgs = []
        need_con = max(r["nacon_peak"], r["ncollision_peak"])
        if need_con > r["naconmax"]:
            msgs.append(
                f"nconmax={self.nconmax} overflowed (needed >= {math.ceil(need_con / nworld)} per world: peak "
                f"{r['nacon_peak']} contacts / {r['ncollision_peak']} broadphase pairs over {nworld} worlds); "
                f"raise backend.nconmax (WarpRolloutBackend(..., nconmax=...))"
            )
        if r["nefc_peak"] > self.njmax:
            msgs.append(
                f"njmax={self.njmax} overflowed (needed >= {r['nefc_peak']} constraint rows in one world); "
                f"raise backend.njmax (WarpRolloutBackend(..., njmax=...))"
            )
        if not msgs:
            msgs.append(f"MuJoCo Warp overflow bits {mjw.OverflowType(r['overflow_bits'])!r}")
        raise RuntimeError("MuJoCo Warp rollout buffers overflowed, affected costs were set to +inf: " + "; ".join(msgs))

    def reset_overflow(self) -> None:
        for t in (self._overflow_seen, self._nacon_peak, self._ncollision_peak, self._nefc_peak):
            t.zero_()

    def raw_rollout_throughput(self, repeats: int = 5) -> float:
        """World-steps per second of the last rollout's physics alone -- reset, then H x (ctrl copy,
        `mjw.step`), graph-captured on CUDA -- from the same start states and controls, without the
        cost or the state records. The ceiling the full iteration is measured against; syncs."""
        import time

        def physics() -> None:
            self._reset_worlds()
            for t in range(self.H):
                self._step(t)

        if self.wp_device.is_cuda:
            stream = torch.cuda.Stream(device=self.device)
            stream.wait_stream(torch.cuda.current_stream(self.device))
            with torch.cuda.stream(stream), wp.ScopedStream(self._wp_stream(stream)):
                physics()  # warm-up outside the capture
                with wp.ScopedCapture(device=self.wp_device, stream=self._wp_stream(stream)) as cap:
                    physics()
            torch.cuda.current_stream(self.device).wait_stream(stream)
            run = lambda: wp.capture_launch(cap.graph, stream=self._wp_stream(torch.cuda.current_stream(self.device)))  # noqa: E731
        else:

            def run() -> None:
                with wp.ScopedDevice(self.wp_device):
                    physics()

        run()
        wp.synchronize_device(self.wp_device)
        t0 = time.perf_counter()
        for _ in range(repeats):
            run()
        wp.synchronize_device(self.wp_device)
        return self.B * self.N * self.H * repeats / (time.perf_counter() - t0)

    def synchronize(self) -> None:
        wp.synchronize_device(self.wp_device)

    def close(self) -> None:
        if self.d is not None:
            wp.synchronize_device(self.wp_device)
        self._graph = None
        self._stage_cost = None
        self._wp_streams.clear()
        self.d = None
        self._mempool = None
