"""CPU backend: mujoco.rollout through our backend equals a plain mj_step loop, real physics."""

import mujoco
import numpy as np
import torch

from mppi_torch.config import ModelConfig
from mppi_torch.sim.models import build_model
from mppi_torch.sim.mujoco_cpu import CpuPlant, CpuRolloutBackend


def _start_state(model, seed=0):
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    rng = np.random.default_rng(seed)
    data.qvel[:] = 0.1 * rng.standard_normal(model.nv)
    return data.qpos.copy(), data.qvel.copy()


def test_rollout_equals_plain_mj_step_loop():
    model = build_model("stairs", ModelConfig(cone="elliptic", contact_override=True))
    B, N, H = 2, 3, 25
    starts = [_start_state(model, s) for s in range(B)]
    qpos0 = torch.tensor(np.stack([s[0] for s in starts]))
    qvel0 = torch.tensor(np.stack([s[1] for s in starts]))
    rng = np.random.default_rng(1)
    home = model.key("home").ctrl
    controls = torch.tensor(home + 0.2 * rng.standard_normal((B, N, H, model.nu)))

    backend = CpuRolloutBackend(model, nthread=2)
    try:
        qpos, qvel = backend.rollout_states(qpos0, qvel0, controls)
    finally:
        backend.close()
    assert qpos.shape == (B, N, H, model.nq) and qvel.shape == (B, N, H, model.nv)

    data = mujoco.MjData(model)
    for b in range(B):
        for n in range(N):
            mujoco.mj_resetData(model, data)
            data.qpos[:], data.qvel[:] = starts[b]
            for t in range(H):
                data.ctrl[:] = controls[b, n, t].numpy()
                mujoco.mj_step(model, data)
                np.testing.assert_allclose(qpos[b, n, t].numpy(), data.qpos, atol=1e-9, rtol=0)
                np.testing.assert_allclose(qvel[b, n, t].numpy(), data.qvel, atol=1e-8, rtol=0)


def test_rollout_costs_use_the_stage_cost_over_the_whole_horizon():
    model = build_model("flat", ModelConfig())
    qpos0, qvel0 = (torch.tensor(x)[None] for x in _start_state(model))
    controls = torch.tensor(model.key("home").ctrl).expand(1, 4, 10, model.nu).clone()
    backend = CpuRolloutBackend(model, nthread=1)
    try:
        height = lambda qpos, qvel, ctrl, steps: qpos[..., 2]  # noqa: E731  (cost = trunk height)
        costs = backend.rollout_costs(qpos0, qvel0, controls, height)
        qpos, _ = backend.rollout_states(qpos0, qvel0, controls)
    finally:
        backend.close()
    torch.testing.assert_close(costs, qpos[..., 2].sum(-1))


def test_plant_steps_only_active_copies():
    model = build_model("flat", ModelConfig())
    plant = CpuPlant(model, 2, "sit")
    before, _ = plant.state()
    ctrl = torch.tensor(model.key("home").ctrl).expand(2, model.nu)
    for _ in range(10):
        plant.step(ctrl, torch.tensor([True, False]))
    after, _ = plant.state()
    assert not torch.allclose(after[0], before[0])
    torch.testing.assert_close(after[1], before[1])
    assert not plant.diverged().any()
