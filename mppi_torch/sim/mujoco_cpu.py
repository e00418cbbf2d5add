"""CPU backend on MuJoCo: `mujoco.rollout` with a persistent thread pool, and a CPU plant.

Costs are computed from the returned states by the same torch cost code the GPU backend runs.
"""

from __future__ import annotations


import mujoco
import numpy as np
import torch
from mujoco import rollout as mj_rollout

from ..robots.physics import TRUNK
from ..shapes import require_shape
from .base import StageCost
from .threads import usable_cores

FULLPHYSICS = mujoco.mjtState.mjSTATE_FULLPHYSICS


def full_state_template(model: mujoco.MjModel, keyframe: str | None = None) -> np.ndarray:
    """(nstate,) full-physics state of `model` at reset (or at a keyframe)."""
    data = mujoco.MjData(model)
    if keyframe is not None:
        mujoco.mj_resetDataKeyframe(model, data, model.key(keyframe).id)
    state = np.empty(mujoco.mj_stateSize(model, FULLPHYSICS))
    mujoco.mj_getState(model, data, state, FULLPHYSICS)
    return state


class CpuRolloutBackend:
    """B*N rollouts of H steps with `mujoco.rollout.Rollout` (one MjData per thread, kept alive)."""

    def __init__(self, model: mujoco.MjModel, nthread: int | None = None) -> None:
        self.model = model
        self.nthread = int(nthread or usable_cores())
        self._pool = mj_rollout.Rollout(nthread=self.nthread)
        self._datas = [mujoco.MjData(model) for _ in range(self.nthread)]
        self._template = full_state_template(model)
        self._qpos_slice = slice(1, 1 + model.nq)  # full-physics layout: time, qpos, qvel, ...
        self._qvel_slice = slice(1 + model.nq, 1 + model.nq + model.nv)
        self._buffers: dict[tuple[int, int], tuple] = {}

    def _arrays(self, nroll: int, nstep: int) -> tuple:
        """The model list, initial states, recorded states and sensor data of nroll x nstep rollouts,
        allocated once per shape (the controls are read in place, see rollout_states)."""
        key = (nroll, nstep)
        if key not in self._buffers:
            self._buffers[key] = (
                [self.model] * nroll,
                np.empty((nroll, self._template.shape[0])),
                np.empty((nroll, nstep, self._template.shape[0])),
                np.empty((nroll, nstep, self.model.nsensordata)),
            )
        return self._buffers[key]

    def raw_rollout(self, initial_state: np.ndarray, control: np.ndarray, state: np.ndarray, sensordata: np.ndarray, models) -> None:
        """Step the rollouts; all arrays preallocated, float64, C-contiguous."""
        self._pool.rollout(
            models, self._datas, initial_state, control, skip_checks=True, nstep=control.shape[1],
            state=state, sensordata=sensordata, control_spec=mujoco.mjtState.mjSTATE_CTRL.value,
        )

    def rollout_states(self, qpos0: torch.Tensor, qvel0: torch.Tensor, controls: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """States after each step: qpos (B, N, H, nq), qvel (B, N, H, nv) as float64 CPU tensors."""
        B, N, H, m = controls.shape
        models, init, state, sensordata = self._arrays(B * N, H)
        init[:] = self._template
        init.reshape(B, N, -1)[:, :, self._qpos_slice] = qpos0.detach().cpu().double().numpy()[:, None]
        init.reshape(B, N, -1)[:, :, self._qvel_slice] = qvel0.detach().cpu().double().numpy()[:, None]
        # the controls' own memory when it is C-contiguous float64 on the CPU (the episode loop's
        # buffer is), so nothing is copied; a copy otherwise
        ctrl = np.ascontiguousarray(controls.detach().cpu().double().numpy()).reshape(B * N, H, m)
        self.raw_rollout(init, ctrl, state, sensordata, models)
        states = torch.from_numpy(state).view(B, N, H, -1)
        return states[..., self._qpos_slice], states[..., self._qvel_slice]

    def rollout_costs(self, qpos0: torch.Tensor, qvel0: torch.Tensor, controls: torch.Tensor, stage_cost: StageCost) -> torch.Tensor:
        qpos, qvel = self.rollout_states(qpos0, qvel0, controls)
        like = dict(device=controls.device, dtype=controls.dtype)
        costs = stage_cost(qpos.to(**like), qvel.to(**like), controls, slice(None)).sum(dim=-1)
        # a rollout MuJoCo had to reset or that went non-finite must not win the weighting
        return torch.where(torch.isfinite(costs), costs, torch.full_like(costs, float("inf")))

    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool = None


class CpuPlant:
    """B independent MuJoCo copies of the plant model, started from a keyframe.

    substeps: physics steps per control step (a plant with a finer timestep than the planner).
    """

    def __init__(self, model: mujoco.MjModel, batch_size: int, keyframe: str = "sit", substeps: int = 1) -> None:
        self.model = model
        self.keyframe_id = model.key(keyframe).id
        self.substeps = int(substeps)
        self.trunk_id = model.body(TRUNK).id
        self.datas = [mujoco.MjData(model) for _ in range(batch_size)]
        self.reset()

    def reset(self, rows: np.ndarray | None = None) -> None:
        """Start the copies in ``rows`` (all: None) from the keyframe, exactly as fresh MjData would."""
        for b in range(len(self.datas)) if rows is None else rows:
            data = self.datas[int(b)]
            mujoco.mj_resetDataKeyframe(self.model, data, self.keyframe_id)
            mujoco.mj_forward(self.model, data)

    def step(self, ctrl: torch.Tensor, active: torch.Tensor) -> None:
        u = ctrl.detach().cpu().double().numpy()
        for b in np.nonzero(active.cpu().numpy())[0]:
            self.datas[b].ctrl[:] = u[b]
            for _ in range(self.substeps):
                mujoco.mj_step(self.model, self.datas[b])

    def set_trunk_wrench(self, wrench: torch.Tensor) -> None:
        """World-frame force and torque (B, 6) on the trunk, held until set again."""
        w = wrench.detach().cpu().double().numpy()
        for b, data in enumerate(self.datas):
            data.xfrc_applied[self.trunk_id] = w[b]

    def state(self) -> tuple[torch.Tensor, torch.Tensor]:
        qpos = torch.from_numpy(np.stack([d.qpos for d in self.datas]))
        qvel = torch.from_numpy(np.stack([d.qvel for d in self.datas]))
        return qpos, qvel

    def actuator_force(self) -> torch.Tensor:
        return torch.from_numpy(np.stack([d.actuator_force for d in self.datas]))

    def diverged(self) -> torch.Tensor:
        bad = mujoco.mjtWarning.mjWARN_BADQACC
        return torch.tensor([d.warning[bad].number > 0 for d in self.datas])

    def state_dict(self) -> dict[str, torch.Tensor]:
        """MuJoCo's full integration state of each copy (B, size): mj_step continues from it exactly."""
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        size = mujoco.mj_stateSize(self.model, spec)
        states = np.zeros((len(self.datas), size))
        for b, data in enumerate(self.datas):
            mujoco.mj_getState(self.model, data, states[b], spec)
        return {"integration_state": torch.from_numpy(states), "diverged": self.diverged()}

    def load_state_dict(self, state: dict[str, torch.Tensor]) -> None:
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        states = state["integration_state"].numpy()
        require_shape("plant state", states.shape, (len(self.datas), mujoco.mj_stateSize(self.model, spec)))
        bad = mujoco.mjtWarning.mjWARN_BADQACC
        for data, s, diverged in zip(self.datas, states, state["diverged"].tolist()):
            mujoco.mj_setState(self.model, data, s, spec)  # no mj_forward: the next mj_step does it
            data.warning[bad].number = int(diverged)

    def close(self) -> None:
        pass
