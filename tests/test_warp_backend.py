"""MuJoCo Warp backend: parity with the CPU backend / plant on Warp's CPU device; graph replay on CUDA.

The first run compiles MuJoCo Warp's kernels for the CPU device (~40 s on 2 cores, cached in
warp's kernel cache afterwards).
"""

import mujoco
import numpy as np
import pytest
import torch

pytest.importorskip("warp")
pytest.importorskip("mujoco_warp")

from mppi_torch.config import CostWeightsConfig, ModelConfig  # noqa: E402
from mppi_torch.sim.models import build_model  # noqa: E402
from mppi_torch.sim.mujoco_cpu import CpuPlant, CpuRolloutBackend  # noqa: E402
from mppi_torch.sim.mujoco_warp import WarpPlant, WarpRolloutBackend  # noqa: E402
from mppi_torch.tasks.cost import LocomotionCost  # noqa: E402

B, N, H = 2, 2, 20
QPOS_ATOL, QVEL_ATOL = 1e-3, 2e-2  # float32 + Warp's solver tolerance (>= 1e-6) vs float64 MuJoCo


@pytest.fixture(scope="module")
def flat():
    return build_model("flat", ModelConfig(contact_override=True))


def _inputs(model, seed=0, scale=0.15):
    rng = np.random.default_rng(seed)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    qpos0 = torch.tensor(np.tile(data.qpos, (B, 1)))
    qvel0 = torch.tensor(0.05 * rng.standard_normal((B, model.nv)))
    home = model.key("home").ctrl
    controls = torch.tensor(home + scale * rng.standard_normal((B, N, H, model.nu)))
    return qpos0, qvel0, controls


class Recorder:
    """Stage cost that keeps the states it is shown (eager path only) and costs trunk height."""

    def __init__(self):
        self.qpos, self.qvel = [], []

    def __call__(self, qpos, qvel, ctrl, steps):
        self.qpos.append(qpos.clone())
        self.qvel.append(qvel.clone())
        return qpos[..., 2].double()

    def states(self):
        return torch.cat(self.qpos, dim=2).double(), torch.cat(self.qvel, dim=2).double()


def _locomotion_cost(model, controls):
    cost = LocomotionCost(CostWeightsConfig(), B, H)
    rng = np.random.default_rng(3)
    home = model.key("home")
    joint_ref = torch.tensor(np.concatenate([np.tile(home.qpos[7:], (B, H, 1)), 0.1 * rng.standard_normal((B, H, 12))], -1))
    cost.set_reference(joint_ref, torch.tensor([[1.0, 0.0, 0.27]] * B), torch.tensor([[1.0, 0, 0, 0]] * B), torch.zeros(B, 6))
    return cost


@pytest.fixture(scope="module")
def warp_backend(flat):
    backend = WarpRolloutBackend(flat, B, N, H, device="cpu")
    yield backend
    backend.close()


def _check_states_match_cpu(model, backend, qpos0, qvel0, controls, name):
    cpu = CpuRolloutBackend(model, nthread=2)
    try:
        ref_qpos, ref_qvel = cpu.rollout_states(qpos0, qvel0, controls)
    finally:
        cpu.close()
    rec = Recorder()
    costs = backend.rollout_costs(qpos0, qvel0, controls, rec)
    qpos, qvel = rec.states()
    assert qpos.shape == ref_qpos.shape == (B, N, H, model.nq)
    err_q = (qpos - ref_qpos).abs().max().item()
    err_v = (qvel - ref_qvel).abs().max().item()
    print(f"\n{name} {H} steps: max |qpos err| {err_q:.2e}, max |qvel err| {err_v:.2e}")
    assert err_q < QPOS_ATOL and err_v < QVEL_ATOL
    torch.testing.assert_close(costs, ref_qpos[..., 2].sum(-1), atol=H * QPOS_ATOL, rtol=0)
    assert costs.shape == (B, N) and costs.dtype == controls.dtype


def test_rollout_states_match_cpu_backend(flat, warp_backend):
    _check_states_match_cpu(flat, warp_backend, *_inputs(flat), "flat")


def test_rollout_states_match_cpu_backend_on_stairs():
    stairs = build_model("stairs", ModelConfig(contact_override=True))
    qpos0, qvel0, controls = _inputs(stairs, seed=6)
    # controller 0 stands on the third stair, controller 1 straddles the edge of the second
    stair = [stairs.geom(f"stair_{k}") for k in (1, 2)]
    tops = [g.pos[2] + g.size[2] for g in stair]
    qpos0[0, :3] = torch.tensor([stair[1].pos[0], 0.0, tops[1] + qpos0[0, 2]])
    qpos0[1, :3] = torch.tensor([stair[0].pos[0] + stair[0].size[0], 0.0, tops[1] + qpos0[1, 2]])
    backend = WarpRolloutBackend(stairs, B, N, H, device="cpu")
    try:
        _check_states_match_cpu(stairs, backend, qpos0, qvel0, controls, "stairs")
        backend.check_overflow()
    finally:
        backend.close()


def test_locomotion_costs_match_cpu_backend_and_repeat(flat, warp_backend):
    qpos0, qvel0, controls = _inputs(flat, seed=1)
    cost = _locomotion_cost(flat, controls)
    cpu = CpuRolloutBackend(flat, nthread=2)
    try:
        ref = cpu.rollout_costs(qpos0, qvel0, controls, cost)
    finally:
        cpu.close()
    got = warp_backend.rollout_costs(qpos0, qvel0, controls, cost)
    rel = ((got - ref).abs() / ref.abs()).max().item()
    print(f"\nlocomotion cost rel err {rel:.2e}")
    assert rel < 1e-3
    # the state is reset every call: same inputs -> same answer
    again = warp_backend.rollout_costs(qpos0, qvel0, controls, cost)
    torch.testing.assert_close(again, got, rtol=1e-6, atol=0)


def test_cost_in_the_step_loop_equals_cost_over_recorded_states(flat, warp_backend):
    qpos0, qvel0, controls = _inputs(flat, seed=4)
    cost = _locomotion_cost(flat, controls)
    deferred = warp_backend.rollout_costs(qpos0, qvel0, controls, cost)
    per_step = WarpRolloutBackend(flat, B, N, H, device="cpu", per_step_cost=True)
    try:
        in_loop = per_step.rollout_costs(qpos0, qvel0, controls, cost)
    finally:
        per_step.close()
    torch.testing.assert_close(in_loop, deferred, rtol=1e-5, atol=0)


def test_non_finite_cost_is_inf(flat, warp_backend):
    qpos0, qvel0, controls = _inputs(flat, seed=2)
    nan_at_first = lambda qpos, qvel, ctrl, steps: torch.where(  # noqa: E731
        torch.arange(B * N).view(B, N, 1) == 0, torch.nan, qpos[..., 2].double()
    )
    costs = warp_backend.rollout_costs(qpos0, qvel0, controls, nan_at_first)
    assert costs[0, 0] == float("inf") and torch.isfinite(costs.view(-1)[1:]).all()


def test_contact_overflow_is_reported(flat):
    qpos0, qvel0, controls = _inputs(flat)
    backend = WarpRolloutBackend(flat, B, N, 3, device="cpu", nconmax=1, njmax=16, check_every=0)
    try:
        costs = backend.rollout_costs(qpos0, qvel0, controls[:, :, :3], Recorder())
        assert torch.isinf(costs).all()  # overflowed worlds never win the weighting
        with pytest.raises(RuntimeError, match=r"nconmax=1 overflowed \(needed >= \d+") as err:
            backend.check_overflow()
        assert "njmax=16 overflowed" in str(err.value)
    finally:
        backend.close()


def test_default_capacity_does_not_overflow(flat, warp_backend):
    assert warp_backend.nconmax >= 16 and warp_backend.njmax >= 32
    warp_backend.check_overflow()
    r = warp_backend.overflow_report()
    print(f"\ncapacity nconmax={warp_backend.nconmax} njmax={warp_backend.njmax}; peaks {r}")


def test_plant_matches_cpu_plant(flat):
    steps, nb = 20, 3
    cpu = CpuPlant(flat, nb, "sit")
    plant = WarpPlant(flat, nb, "sit", device="cpu")
    rng = np.random.default_rng(0)
    home = flat.key("home").ctrl
    try:
        q_cpu, _ = cpu.state()
        q_w, _ = plant.state()
        np.testing.assert_allclose(q_w.double().numpy(), q_cpu.numpy(), atol=1e-6)
        err_q = err_v = 0.0
        for t in range(steps):
            ctrl = torch.tensor(home + 0.1 * rng.standard_normal((nb, flat.nu)))
            active = torch.tensor([True, t < 10, True])  # copy 1 stops half-way: it must freeze
            cpu.step(ctrl, active)
            plant.step(ctrl, active)
            (q_cpu, v_cpu), (q_w, v_w) = cpu.state(), plant.state()
            err_q = max(err_q, (q_w.double() - q_cpu).abs().max().item())
            err_v = max(err_v, (v_w.double() - v_cpu).abs().max().item())
        print(f"\nplant {steps} steps: max |qpos err| {err_q:.2e}, max |qvel err| {err_v:.2e}")
        assert err_q < QPOS_ATOL and err_v < QVEL_ATOL
        f_cpu, f_w = cpu.actuator_force(), plant.actuator_force()
        assert (f_w.double() - f_cpu).abs().max().item() < 0.1 * (1 + f_cpu.abs().max().item())
        assert not plant.diverged().any()
        plant.reset()
        cpu.reset()
        np.testing.assert_allclose(plant.state()[0].double().numpy(), cpu.state()[0].numpy(), atol=1e-6)
    finally:
        plant.close()
        cpu.close()


# ---------------------------------------------------------------------------------------------
# CUDA graph (skipped without a GPU)
# ---------------------------------------------------------------------------------------------

cuda = pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")


@pytest.mark.gpu
@cuda
def test_graph_replay_equals_eager_and_reads_buffers_in_place(flat):
    qpos0, qvel0, controls = (x.cuda() for x in _inputs(flat, seed=4))
    cost = LocomotionCost(CostWeightsConfig(), B, H, device="cuda")
    ref_cpu = _locomotion_cost(flat, controls)
    cost.set_reference(ref_cpu.joint_ref.cuda(), ref_cpu.goal_pos.cuda(), ref_cpu.quat_ref.cuda(), ref_cpu.base_vel_ref.cuda())
    graph = WarpRolloutBackend(flat, B, N, H, device="cuda:0", use_graph=True)
    eager = WarpRolloutBackend(flat, B, N, H, device="cuda:0", use_graph=False)
    try:
        g1 = graph.rollout_costs(qpos0, qvel0, controls, cost)
        e1 = eager.rollout_costs(qpos0, qvel0, controls, cost)
        torch.testing.assert_close(g1, e1, rtol=1e-4, atol=0)
        g1b = graph.rollout_costs(qpos0, qvel0, controls, cost)  # a replay, not a capture
        torch.testing.assert_close(g1b, g1, rtol=1e-5, atol=0)
        # new inputs and references, changed in place: the replay must see them
        _, _, controls2 = (x.cuda() for x in _inputs(flat, seed=5))
        cost.goal_pos.add_(0.5)
        g2 = graph.rollout_costs(qpos0 + 0.01, qvel0, controls2, cost)
        e2 = eager.rollout_costs(qpos0 + 0.01, qvel0, controls2, cost)
        assert not torch.allclose(g2, g1, rtol=1e-3)
        torch.testing.assert_close(g2, e2, rtol=1e-4, atol=0)
        graph.check_overflow()
    finally:
        graph.close()
        eager.close()


@pytest.mark.gpu
@cuda
def test_plant_on_cuda_matches_cpu_device(flat):
    ctrl = torch.tensor(flat.key("home").ctrl).expand(2, -1)
    a, b = WarpPlant(flat, 2, "sit", device="cuda:0"), WarpPlant(flat, 2, "sit", device="cpu")
    active = torch.ones(2, dtype=torch.bool)
    for _ in range(10):
        a.step(ctrl.cuda(), active.cuda())
        b.step(ctrl, active)
    torch.testing.assert_close(a.state()[0].cpu(), b.state()[0], atol=1e-4, rtol=0)


THREADED_EAGER_ROLLOUTS = """
import sys
from concurrent.futures import ThreadPoolExecutor
import torch
from mppi_torch.compose import compose_config
from mppi_torch.sim.models import build_model
from mppi_torch.sim.mujoco_warp import WarpRolloutBackend
sys.path.insert(0, sys.argv[1])
from rollout_inputs import rollout_inputs

jobs = []
for task in ("walk_straight", "stairs", "big_box"):
    cfg = compose_config([f"task={task}"])
    model = build_model(cfg.task.terrain, cfg.task.planner_model)
    qpos0, qvel0, controls, cost = rollout_inputs(cfg, model, 2, 2, 3, dict(dtype=torch.float32))
    backend = WarpRolloutBackend(model, 2, 2, 3, device="cpu")
    jobs.append((backend, qpos0, qvel0, torch.tensor(controls, dtype=torch.float32), cost))
sequential = [backend.rollout_costs(*rest).clone() for backend, *rest in jobs]

def many(job):
    backend, *rest = job
    return [backend.rollout_costs(*rest).clone() for _ in range(int(sys.argv[2]))]

with ThreadPoolExecutor(len(jobs)) as pool:
    threaded = list(pool.map(many, jobs))
assert all(torch.equal(c, seq) for runs, seq in zip(threaded, sequential) for c in runs), "threaded costs differ"
print("ok")
"""


@pytest.mark.slow
@pytest.mark.parametrize("rollouts_per_thread", [pytest.param(60), pytest.param(300, marks=pytest.mark.study)])
def test_eager_rollouts_from_several_threads_take_turns_and_match_the_sequential_ones(rollouts_per_thread):
    """Concurrent eager Warp launches from threads crash Warp (SIGSEGV in CI's bench_streams smoke
    run) or go wrong: without the backend's EAGER_LAUNCHES lock, 1 of 4 runs of this script (300
    rollouts a thread) failed here and 1 of 2 runs of a longer one segfaulted. A subprocess, so a crash
    fails only this test. The default run makes 60 rollouts a thread; `-m study` the 300."""
    import subprocess
    import sys
    from pathlib import Path

    bench = Path(__file__).resolve().parents[1] / "bench"
    proc = subprocess.run([sys.executable, "-c", THREADED_EAGER_ROLLOUTS, str(bench), str(rollouts_per_thread)], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, f"rc={proc.returncode}\n{proc.stderr[-3000:]}"
    assert proc.stdout.strip().endswith("ok")
