"""CPU backend throughput against raw `mujoco.rollout` on the same rollouts; prints JSON.

    python bench/bench_cpu_backend.py [--task walk_straight] [--samples 30] [--horizon 40] [--repeats 50]

Three timings of the same B*N x H rollouts from one start state:
- raw: `mujoco.rollout.Rollout.rollout` on preallocated numpy arrays (the floor);
- backend_states: our CpuRolloutBackend, torch controls in, torch states out;
- backend_costs: the same plus the task's torch cost over (B, N, H);
and the full MPPI iteration (sampling + rollout + cost + update).
"""

from __future__ import annotations

import argparse
import json
import os
import platform

import mujoco
import numpy as np
import torch
from mujoco import rollout as mj_rollout

from mppi_torch.app import compose_config
from mppi_torch.episode import build_sampler
from mppi_torch.mppi import MPPIConfig, MPPIController
from mppi_torch.sim.models import build_model
from mppi_torch.sim.mujoco_cpu import CpuRolloutBackend, full_state_template
from mppi_torch.tasks.cost import LocomotionCost
from mppi_torch.tasks.tracker import WaypointTracker

from timing import median_seconds as best_of


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="walk_straight")
    parser.add_argument("--sampler", default="cubic")
    parser.add_argument("--samples", type=int, default=30)
    parser.add_argument("--horizon", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=50)
    parser.add_argument("--nthread", type=int, default=os.cpu_count())
    args = parser.parse_args()

    cfg = compose_config([f"task={args.task}", f"sampler={args.sampler}", f"mppi.num_samples={args.samples}", f"mppi.horizon={args.horizon}"])
    model = build_model(cfg.task.scene, cfg.task.planner_model)
    N, H, m = args.samples, args.horizon, model.nu
    start = full_state_template(model, "home")
    qpos0 = torch.tensor(start[1 : 1 + model.nq])[None]
    qvel0 = torch.tensor(start[1 + model.nq : 1 + model.nq + model.nv])[None]
    rng = np.random.default_rng(0)
    controls_np = model.key("home").ctrl + 0.1 * rng.standard_normal((N, H, m))
    controls = torch.tensor(controls_np)[None]

    # raw mujoco.rollout with its own pool and preallocated arrays
    pool = mj_rollout.Rollout(nthread=args.nthread)
    datas = [mujoco.MjData(model) for _ in range(args.nthread)]
    init = np.tile(start, (N, 1))
    state = np.empty((N, H, start.shape[0]))
    raw_s = best_of(lambda: pool.rollout([model] * N, datas, init, controls_np, state=state, skip_checks=False), args.repeats)
    pool.close()

    backend = CpuRolloutBackend(model, args.nthread)
    tracker = WaypointTracker(cfg.task, 1)
    refs = tracker.references(qpos0.numpy(), H)
    cost = LocomotionCost(cfg.task.cost, 1, H)
    cost.set_reference(*(torch.as_tensor(refs[k]) for k in ("joint_ref", "goal_pos", "quat_ref", "base_vel_ref")))
    states_s = best_of(lambda: backend.rollout_states(qpos0, qvel0, controls), args.repeats)
    costs_s = best_of(lambda: backend.rollout_costs(qpos0, qvel0, controls, cost), args.repeats)

    sampler = build_sampler(cfg)
    controller = MPPIController(sampler, MPPIConfig(N, cfg.mppi.temperature, cfg.mppi.weighting, cfg.mppi.nominal_mode))
    controller.reset(torch.tensor(model.key("home").ctrl), 1)
    gen = torch.Generator().manual_seed(0)

    def iteration() -> None:
        batch = controller.sample(gen)
        controller.update(batch, backend.rollout_costs(qpos0, qvel0, batch.controls, cost))

    iter_s = best_of(iteration, args.repeats)
    backend.close()

    steps = N * H
    print(json.dumps({
        "bench": "cpu_backend",
        "machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine(), "nthread": args.nthread},
        "task": args.task, "N": N, "H": H, "repeats": args.repeats, "mujoco": mujoco.__version__,
        "raw_rollout": {"ms": raw_s * 1e3, "world_steps_per_s": steps / raw_s},
        "backend_states": {"ms": states_s * 1e3, "world_steps_per_s": steps / states_s, "overhead_vs_raw": states_s / raw_s - 1},
        "backend_costs": {"ms": costs_s * 1e3, "world_steps_per_s": steps / costs_s, "overhead_vs_raw": costs_s / raw_s - 1},
        "mppi_iteration": {"ms": iter_s * 1e3, "overhead_vs_raw": iter_s / raw_s - 1},
    }, indent=2))


if __name__ == "__main__":
    main()
