"""The plant on MuJoCo Warp: B copies of the plant model in one B-world `mjw.Data`, each step one
captured CUDA graph of `mjw.step` on the GPU."""

from __future__ import annotations

import mujoco
import torch
import warp as wp

import mujoco_warp as mjw

from ..robots.physics import TRUNK
from ..shapes import require_shape
from .warp_capacity import BADQACC, CAPACITY_OVERFLOWS, EAGER_LAUNCHES, _init_warp, _warn_mask, default_capacity, default_device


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
        # one world's state right after the keyframe reset: what `reset(rows)` writes into those worlds
        self._fresh = {name: view[0].clone() for name, view in self._views.items()}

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

    def reset(self, rows=None) -> None:
        """Start the worlds in ``rows`` (all: None) from the keyframe. All worlds: MuJoCo Warp's own
        reset and forward pass; some: the integration state (qpos, qvel, act, time, warm start) of
        a freshly reset world copied into them on the device, which launches no kernel of the
        engine and captures nothing, so the other worlds run on undisturbed."""
        if rows is None:
            with EAGER_LAUNCHES, self._stream_ctx():
                mjw.reset_data_keyframe(self.m, self.d, self.keyframe_id)
                mjw.forward(self.m, self.d)
            self._diverged.zero_()
            return
        index = torch.as_tensor(rows, dtype=torch.long, device=self.device)
        for name, view in self._views.items():
            view[index] = self._fresh[name]
        self._xfrc[index] = 0.0
        self._diverged[index] = False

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
