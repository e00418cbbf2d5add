"""MuJoCo Warp backend throughput; prints JSON.

    python bench/bench_warp.py [--scene flat] [--batch 1] [--samples 1024] [--horizon 50] [--repeats 20] [--device cuda:0]

Timings (median of --repeats after a warm-up that includes the graph capture):
- raw_steps_per_s: a graph-captured plain `mjw.step` loop over the same B*N worlds (the floor);
- rollout_ms: `WarpRolloutBackend.rollout_costs` with the locomotion cost (input copies + one
  graph replay + output copy), and its world-steps per second;
- eager_rollout_ms (--eager): the same loop uncaptured (slow on CUDA: the solver's early exit
  syncs with the host every iteration).
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco
import numpy as np
import torch

from mppi_torch.config import CostWeightsConfig, ModelConfig
from mppi_torch.sim.models import build_model
from mppi_torch.sim.mujoco_warp import WarpRolloutBackend, default_device
from mppi_torch.tasks.cost import LocomotionCost


def median_seconds(fn, repeats: int, sync) -> float:
    fn()
    sync()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        sync()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", default="flat")
    ap.add_argument("--batch", type=int, default=1)
    ap.add_argument("--samples", type=int, default=1024)
    ap.add_argument("--horizon", type=int, default=50)
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--device", default=None)
    ap.add_argument("--eager", action="store_true")
    args = ap.parse_args()

    device = args.device or default_device()
    B, N, H = args.batch, args.samples, args.horizon
    model = build_model(args.scene, ModelConfig(contact_override=True))
    backend = WarpRolloutBackend(model, B, N, H, device=device)
    tdev = backend.device
    sync = (lambda: torch.cuda.synchronize(tdev)) if tdev.type == "cuda" else (lambda: None)

    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    qpos0 = torch.tensor(np.tile(data.qpos, (B, 1)), device=tdev, dtype=torch.float32)
    qvel0 = torch.zeros(B, model.nv, device=tdev, dtype=torch.float32)
    gen = torch.Generator(device=tdev).manual_seed(0)
    home = torch.tensor(model.key("home").ctrl, device=tdev, dtype=torch.float32)
    controls = home + 0.1 * torch.randn(B, N, H, model.nu, device=tdev, generator=gen)
    cost = LocomotionCost(CostWeightsConfig(), B, H, device=tdev, dtype=torch.float32)

    out = dict(scene=args.scene, device=str(tdev), B=B, N=N, H=H, nconmax=backend.nconmax, njmax=backend.njmax)
    if tdev.type == "cuda":
        out["gpu"] = torch.cuda.get_device_name(tdev)
    t0 = time.perf_counter()
    backend.rollout_costs(qpos0, qvel0, controls, cost)
    sync()
    out["first_call_s"] = time.perf_counter() - t0  # kernel load + warm-up + capture
    dt = median_seconds(lambda: backend.rollout_costs(qpos0, qvel0, controls, cost), args.repeats, sync)
    out["rollout_ms"] = dt * 1e3
    out["rollout_steps_per_s"] = B * N * H / dt
    if args.eager and backend.use_graph:
        backend.use_graph = False
        de = median_seconds(lambda: backend.rollout_costs(qpos0, qvel0, controls, cost), max(1, args.repeats // 5), sync)
        backend.use_graph = True
        out["eager_rollout_ms"] = de * 1e3
    backend.check_overflow()
    out["overflow_report"] = backend.overflow_report()
    out["raw_steps_per_s"] = backend.raw_step_throughput(nsteps=H, repeats=max(1, args.repeats // 2))
    backend.close()
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
