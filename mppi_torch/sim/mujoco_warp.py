"""GPU backend on MuJoCo Warp: B*N rollouts in one `mjw.Data`, the whole horizon as one CUDA graph.

World index = b * N + n. The rollout loop -- reset the worlds from the start-state buffers, then
H x (copy ctrl_t, `mjw.step`, `cost += stage_cost(state)`) -- reads and writes only static
buffers (warp arrays of the Data, seen from torch through zero-copy views, and torch buffers owned
by the backend), so on CUDA it is captured once as a CUDA graph on a torch stream and replayed
every call; on Warp's CPU device (and with ``use_graph=False``) the same loop runs eagerly.

Contact / constraint capacity (MuJoCo Warp 4.0 semantics, see `mjw.make_data`):
- ``nconmax`` is per world, but the contact buffer is ONE pool of ``naconmax = nconmax * nworld``
  contacts shared by all worlds (one world may use more than nconmax as long as the total fits).
  The broadphase candidate-pair buffer has the same total size, so nconmax must cover the average
  number of broadphase candidates per world as well as the average number of contacts.
- ``njmax`` is a hard per-world limit on constraint rows (nefc).
On overflow MuJoCo Warp drops contacts / rows (wrong physics) and ORs a bit into ``d.overflow``
(per world; the contact-pool bits are set in every world since the pool is shared), while the
counters ``d.nacon``, ``d.ncollision`` (totals) and ``d.nefc`` (per world) keep counting past the
capacity. The backend (1) gives every world whose step overflowed a +inf cost (weight 0, in the
graph), (2) tracks the peaks of those counters on the device, and (3) reads them on the host every
``check_every`` calls (and on `check_overflow()`), raising a RuntimeError with the value to use.
"""

from __future__ import annotations

import math
import threading

import mujoco
import numpy as np
import torch
import warp as wp

import mujoco_warp as mjw

from ..robots.physics import TRUNK
from ..shapes import require_shape
from .base import StageCost

_OT = mjw.OverflowType
# capacity overflows: the physics of the flagged worlds is wrong (dropped contacts / rows)
CAPACITY_OVERFLOWS = int(
    _OT.NEFC | _OT.NJMAX_NNZ | _OT.BROADPHASE | _OT.NARROWPHASE | _OT.CCD | _OT.HFIELD | _OT.NVMAX | _OT.EPA_HORIZON
)
BADQACC = 1e10  # MuJoCo's mjMAXVAL: |qacc| beyond it is mjWARN_BADQACC on the CPU

# Eager Warp launches (every launch on Warp's CPU device, or use_graph=False) from several threads
# at once can crash Warp (a segfault in its argument packing, seen in CI with three rollout
# threads), so eager launches of all backends and plants of a process take turns here. Graph
# replays do not need it: that is what lets episode threads overlap on CUDA streams.
EAGER_LAUNCHES = threading.RLock()


def default_device() -> str:
    _init_warp()
    return "cuda:0" if wp.is_cuda_available() else "cpu"


def _init_warp() -> None:
    wp.config.quiet = True
    wp.init()


# ----------------------------------------------------------------------------------------------
# capacity sizing
# ----------------------------------------------------------------------------------------------


def _collidable_pairs(model: mujoco.MjModel) -> list[tuple[int, int]]:
    ct, ca, body = model.geom_contype, model.geom_conaffinity, model.geom_bodyid
    pairs = []
    for i in range(model.ngeom):
        for j in range(i + 1, model.ngeom):
            if body[i] == body[j]:
                continue
            if (ct[i] & ca[j]) or (ct[j] & ca[i]):
                pairs.append((i, j))
    pairs += [(int(a), int(b)) for a, b in zip(model.pair_geom1, model.pair_geom2)]
    return pairs


class _PairCounter:
    """Broadphase candidates as MuJoCo Warp's default NXN filter (PLANE | SPHERE | OBB) counts them,
    mirrored in numpy (collision_driver._broadphase_filter) for one CPU MjData."""

    def __init__(self, model: mujoco.MjModel) -> None:
        pairs = np.array(_collidable_pairs(model), dtype=np.int64).reshape(-1, 2)
        self.n = len(pairs)
        i, j = pairs[:, 0], pairs[:, 1]
        self.i, self.j = i, j
        rb1, rb2 = model.geom_rbound[i], model.geom_rbound[j]
        self.rb1, self.rb2 = rb1, rb2
        self.plane1, self.plane2 = rb1 == 0.0, rb2 == 0.0
        self.margin = model.geom_margin[i] + model.geom_gap[i] + model.geom_margin[j] + model.geom_gap[j]
        aabb = model.geom_aabb.reshape(-1, 2, 3)
        self.c1, self.s1 = aabb[i, 0], aabb[i, 1]
        self.c2, self.s2 = aabb[j, 0], aabb[j, 1]

    def __call__(self, data: mujoco.MjData) -> int:
        if self.n == 0:
            return 0
        x1, x2 = data.geom_xpos[self.i], data.geom_xpos[self.j]
        R1, R2 = data.geom_xmat[self.i].reshape(-1, 3, 3), data.geom_xmat[self.j].reshape(-1, 3, 3)
        # planes
        d12 = ((x2 - x1) * R1[:, :, 2]).sum(-1)
        d21 = ((x1 - x2) * R2[:, :, 2]).sum(-1)
        plane_ok = np.where(self.plane1, d12 <= self.rb2 + self.margin, d21 <= self.rb1 + self.margin)
        # spheres
        sphere_ok = np.linalg.norm(x2 - x1, axis=-1) <= self.rb1 + self.rb2 + self.margin
        # oriented boxes: separating axes = the 6 face normals
        c1 = np.einsum("pij,pj->pi", R1, self.c1) + x1
        c2 = np.einsum("pij,pj->pi", R2, self.c2) + x2
        axes = np.concatenate([R1.transpose(0, 2, 1), R2.transpose(0, 2, 1)], axis=1)  # (P, 6, 3) rows = columns
        proj = np.abs(np.einsum("pai,pi->pa", axes, c2 - c1))
        rad1 = np.abs(np.einsum("pai,pik->pak", axes, R1) * self.s1[:, None, :]).sum(-1)
        rad2 = np.abs(np.einsum("pai,pik->pak", axes, R2) * self.s2[:, None, :]).sum(-1)
        obb_ok = (proj <= rad1 + rad2 + self.margin[:, None]).all(-1)
        ok = np.where(self.plane1 | self.plane2, plane_ok, sphere_ok & obb_ok)
        return int(ok.sum())


def _terrain_anchors(model: mujoco.MjModel, data: mujoco.MjData, max_anchors: int = 16) -> list[np.ndarray]:
    """Points on top of the static (world-body) collidable non-plane geoms: stairs, boxes, ..."""
    mujoco.mj_forward(model, data)
    anchors = []
    for g in range(model.ngeom):
        static = model.body_weldid[model.geom_bodyid[g]] == 0
        if not static or model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            continue
        if not (model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        top = data.geom_xpos[g, 2] + (model.geom_size[g, 2] if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX else model.geom_rbound[g])
        anchors.append(np.array([data.geom_xpos[g, 0], data.geom_xpos[g, 1], top]))
    if len(anchors) > max_anchors:
        anchors = [anchors[k] for k in np.linspace(0, len(anchors) - 1, max_anchors).round().astype(int)]
    return anchors


def scene_contact_stats(model: mujoco.MjModel, nstep: int = 60) -> dict[str, int]:
    """Peak per-world contacts, broadphase candidates and constraint rows, simulated on the CPU.

    Scenarios: every keyframe (or qpos0) where it is, and dropped onto the top of every static
    terrain geom (stairs, ...); each upright, lying on its side and upside down (a fallen robot
    is the contact-richest state a rollout reaches); `nstep` steps holding the keyframe's ctrl.
    """
    data = mujoco.MjData(model)
    count = _PairCounter(model)
    free = bool(model.njnt) and model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    keys = list(range(model.nkey)) or [None]
    anchors = [None] + (_terrain_anchors(model, data) if free else [])
    rolls = (0.0, 0.5 * math.pi, math.pi) if free else (0.0,)
    peak = dict(ncon=0, ncandidates=0, nefc=0)
    for key in keys:
        for anchor in anchors:
            for roll in rolls:
                if key is None:
                    mujoco.mj_resetData(model, data)
                else:
                    mujoco.mj_resetDataKeyframe(model, data, key)
                if anchor is not None:
                    data.qpos[:2] = anchor[:2]
                    data.qpos[2] += anchor[2]
                if roll:
                    data.qpos[3:7] = [math.cos(roll / 2), math.sin(roll / 2), 0.0, 0.0]
                    data.qpos[2] = max(float(data.qpos[2]), 0.25 + (anchor[2] if anchor is not None else 0.0))
                ctrl = data.ctrl.copy()
                for k in range(nstep):
                    data.ctrl[:] = ctrl
                    mujoco.mj_step(model, data)
                    peak["ncon"] = max(peak["ncon"], int(data.ncon))
                    peak["nefc"] = max(peak["nefc"], int(data.nefc))
                    if k % 3 == 0:  # (numpy, the slow part)
                        peak["ncandidates"] = max(peak["ncandidates"], count(data))
    return peak


def default_capacity(model: mujoco.MjModel, safety: float = 2.0) -> tuple[int, int]:
    """(nconmax per world, njmax per world) = safety x the CPU peaks, rounded up to 8."""
    stats = scene_contact_stats(model)
    r8 = lambda x: int(8 * math.ceil(x / 8))  # noqa: E731
    nconmax = r8(max(16, safety * max(stats["ncon"], stats["ncandidates"])))
    njmax = r8(max(32, safety * stats["nefc"]))
    return nconmax, njmax


def _warn_mask(m) -> None:
    # print only capacity problems (solver iteration limits are routine, not errors)
    m.opt.warn_overflow = CAPACITY_OVERFLOWS


# ----------------------------------------------------------------------------------------------
# rollout backend
# ----------------------------------------------------------------------------------------------


class WarpRolloutBackend:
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


class _nullctx:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


# ----------------------------------------------------------------------------------------------
# plant
# ----------------------------------------------------------------------------------------------


class WarpPlant:
    """B independent copies of the plant model in one B-world MuJoCo Warp Data.

    All worlds are stepped each call; the state of inactive worlds is restored afterwards, so they
    stay frozen as in `CpuPlant`. Capacity defaults to 4x the CPU peaks (the plant is small).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        batch_size: int,
        keyframe: str = "sit",
        *,
        device: str | None = None,
        nconmax: int | None = None,
        njmax: int | None = None,
        use_graph: bool | None = None,
        substeps: int = 1,
    ) -> None:
        _init_warp()
        self.model = model
        self.B = int(batch_size)
        self.substeps = int(substeps)
        self.trunk_id = model.body(TRUNK).id
        self.keyframe_id = model.key(keyframe).id
        self.wp_device = wp.get_device(device or default_device())
        self.device = torch.device(wp.device_to_torch(self.wp_device))
        if nconmax is None or njmax is None:
            auto_ncon, auto_nj = default_capacity(model, safety=4.0)
            nconmax = auto_ncon if nconmax is None else nconmax
            njmax = auto_nj if njmax is None else njmax
        self.nconmax, self.njmax = int(nconmax), int(njmax)
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, self.keyframe_id)
        mujoco.mj_forward(model, data)
        with wp.ScopedDevice(self.wp_device):
            self.m = mjw.put_model(model)
            _warn_mask(self.m)
            self.d = mjw.put_data(model, data, nworld=self.B, nconmax=self.nconmax, njmax=self.njmax)
        d = self.d
        self._views = {name: wp.to_torch(getattr(d, name)) for name in ("qpos", "qvel", "act", "time", "qacc_warmstart", "qacc", "actuator_force")}
        self._ctrl = wp.to_torch(d.ctrl)
        self._xfrc = wp.to_torch(d.xfrc_applied)  # (B, nbody, 6)
        self._overflow = wp.to_torch(d.overflow)
        self._nacon = wp.to_torch(d.nacon)
        self._nefc = wp.to_torch(d.nefc)
        self._diverged = torch.zeros(self.B, dtype=torch.bool, device=self.device)
        self.use_graph = self.wp_device.is_cuda if use_graph is None else bool(use_graph)
        self._graph = None
        self._graph_stream = None
        self._launch_stream = None
        self.reset()

    def _mjw_step(self) -> None:
        """One mjw.step on torch's current stream; on CUDA as a captured graph (no host syncs
        from the solver's early-exit loop)."""
        if not self.use_graph:
            with EAGER_LAUNCHES, self._stream_ctx():
                mjw.step(self.m, self.d)
            return
        cur = torch.cuda.current_stream(self.device)
        if self._graph is None:
            s = torch.cuda.Stream(device=self.device)
            self._graph_stream = wp.stream_from_torch(s)
            s.wait_stream(cur)
            with torch.cuda.stream(s), wp.ScopedStream(self._graph_stream):
                saved = {k: v.clone() for k, v in self._views.items()}
                mjw.step(self.m, self.d)  # loads the kernels
                with wp.ScopedCapture(device=self.wp_device, stream=self._graph_stream) as cap:
                    mjw.step(self.m, self.d)
                for k, v in self._views.items():  # undo the warm-up steps
                    v.copy_(saved[k])
            cur.wait_stream(s)
            self._graph = cap.graph
        if self._launch_stream is None or self._launch_stream._torch_stream is not cur:
            self._launch_stream = wp.stream_from_torch(cur)
        wp.capture_launch(self._graph, stream=self._launch_stream)

    def _stream_ctx(self):
        if self.wp_device.is_cuda:
            return wp.ScopedStream(wp.stream_from_torch(torch.cuda.current_stream(self.device)))
        return wp.ScopedDevice(self.wp_device)

    def reset(self) -> None:
        with EAGER_LAUNCHES, self._stream_ctx():
            mjw.reset_data_keyframe(self.m, self.d, self.keyframe_id)
            mjw.forward(self.m, self.d)
        self._diverged.zero_()

    def step(self, ctrl: torch.Tensor, active: torch.Tensor) -> None:
        active = active.to(self.device, torch.bool)
        saved = {k: v.clone() for k, v in self._views.items()}
        self._ctrl.copy_(ctrl.detach())
        for _ in range(self.substeps):
            self._mjw_step()
        inactive = ~active
        for k, v in self._views.items():
            if v.numel():
                mask = inactive.view(-1, *([1] * (v.dim() - 1)))
                v.copy_(torch.where(mask, saved[k], v))
        qacc = self._views["qacc"]
        bad = ~(torch.isfinite(self._views["qpos"]).all(1) & torch.isfinite(self._views["qvel"]).all(1))
        bad |= ~torch.isfinite(qacc).all(1) | (qacc.abs() > BADQACC).any(1)
        self._diverged |= bad & active
        if int((self._overflow & CAPACITY_OVERFLOWS).amax().item()):
            raise RuntimeError(
                f"MuJoCo Warp plant buffers overflowed (bits {mjw.OverflowType(int(self._overflow.amax().item()))!r}, "
                f"nacon={int(self._nacon.item())} > naconmax={self.nconmax * self.B} or nefc={int(self._nefc.amax().item())} "
                f"> njmax={self.njmax}); raise WarpPlant(..., nconmax=..., njmax=...)"
            )

    def state(self) -> tuple[torch.Tensor, torch.Tensor]:
        return self._views["qpos"].clone(), self._views["qvel"].clone()

    def set_trunk_wrench(self, wrench: torch.Tensor) -> None:
        """World-frame force and torque (B, 6) on the trunk, held until set again."""
        self._xfrc[:, self.trunk_id].copy_(wrench.to(self._xfrc.device, self._xfrc.dtype))

    def actuator_force(self) -> torch.Tensor:
        return self._views["actuator_force"].clone()

    def diverged(self) -> torch.Tensor:
        return self._diverged.clone()

    def state_dict(self) -> dict[str, torch.Tensor]:
        """The state mjw.step reads (qpos, qvel, act, time, warm start, ctrl, applied wrenches)."""
        state = {k: v.detach().cpu().clone() for k, v in self._views.items()}
        state.update(ctrl=self._ctrl.cpu().clone(), xfrc_applied=self._xfrc.cpu().clone(), diverged=self._diverged.cpu().clone())
        return state

    def load_state_dict(self, state: dict[str, torch.Tensor]) -> None:
        targets = {**self._views, "ctrl": self._ctrl, "xfrc_applied": self._xfrc, "diverged": self._diverged}
        for name, target in targets.items():
            value = state[name]
            require_shape(f"plant {name}", value.shape, target.shape)
            target.copy_(value.to(target.device, target.dtype))

    def close(self) -> None:
        wp.synchronize_device(self.wp_device)
        self._graph = None
        self.d = None
