"""CPU backend throughput against raw `mujoco.rollout` on the same rollouts; prints JSON.

    python bench/bench_cpu_backend.py [--task walk_straight] [--samples 30] [--horizon 40] [--repeats 50]

Three timings of the same B*N x H rollouts from one start state:
- raw: `mujoco.rollout.Rollout.rollout` on preallocated numpy arrays (the floor);
- backend_states: our CpuRolloutBackend, torch controls in, torch states out;
- backend_costs: the same plus the task's torch cost over (B, N, H);
and the full MPPI iteration (sampling + rollout + cost + update), compared with the raw rollout of
the same kind of sampled controls (the physics cost depends on the contacts the controls make).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import mujoco
import numpy as np
import torch
from mujoco import rollout as mj_rollout

from mppi_torch.config import build_robot
from mppi_torch.compose import compose_config
from mppi_torch.episode import build_sampler
from mppi_torch.mppi import MPPIConfig, MPPIController
from mppi_torch.sim.models import build_model
from mppi_torch.sim.mujoco_cpu import CpuRolloutBackend, full_state_template
from mppi_torch.sim.threads import set_torch_threads, torch_threads_for
from mppi_torch.tasks.cost import LocomotionCost
from mppi_torch.tasks.tracker import WaypointTracker
from mppi_torch.versions import installed_versions



def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="walk_straight")
    parser.add_argument("--sampler", default="cubic")
    parser.add_argument("--samples", type=int, default=30)
    parser.add_argument("--horizon", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=50)
    parser.add_argument("--nthread", type=int, default=os.cpu_count())
    args = parser.parse_args()
    set_torch_threads(torch_threads_for("cpu", None))  # as the CPU backend's episodes run (mppi_torch.sim.threads)

    cfg = compose_config([f"task={args.task}", f"sampler={args.sampler}", f"mppi.num_samples={args.samples}", f"mppi.horizon={args.horizon}"])
    model = build_model(cfg.task.terrain, cfg.task.planner_model, build_robot(cfg.robot))
    N, H, m = args.samples, args.horizon, model.nu
    start = full_state_template(model, "home")
    qpos0 = torch.tensor(start[1 : 1 + model.nq])[None]
    qvel0 = torch.tensor(start[1 + model.nq : 1 + model.nq + model.nv])[None]
    rng = np.random.default_rng(0)
    controls_np = model.key("home").ctrl + 0.1 * rng.standard_normal((N, H, m))
    controls = torch.tensor(controls_np)[None]

    pool = mj_rollout.Rollout(nthread=args.nthread)  # raw mujoco.rollout, preallocated arrays
    datas = [mujoco.MjData(model) for _ in range(args.nthread)]
    init = np.tile(start, (N, 1))
    state = np.empty((N, H, start.shape[0]))
    backend = CpuRolloutBackend(model, args.nthread)
    tracker = WaypointTracker(cfg.task, 1, build_robot(cfg.robot))
    refs = tracker.references(qpos0.numpy(), H)
    cost = LocomotionCost(cfg.task.cost, 1, H)
    cost.set_reference(*(torch.as_tensor(refs[k]) for k in ("joint_ref", "goal_pos", "quat_ref", "base_vel_ref")))
    controller = MPPIController(build_sampler(cfg), MPPIConfig.from_settings(cfg.mppi))
    controller.reset(torch.tensor(model.key("home").ctrl), 1)
    gen = torch.Generator().manual_seed(0)

    def timed(fn) -> float:
        t0 = time.perf_counter()
        fn()
        return time.perf_counter() - t0

    # interleaved, so drift of a shared 2-core machine hits every variant alike
    samples: dict[str, list[float]] = {k: [] for k in ("raw", "states", "costs", "iteration", "raw_iteration", "sample_update")}
    for repeat in range(args.repeats + 1):
        row = {
            "raw": timed(lambda: pool.rollout([model] * N, datas, init, controls_np, state=state)),
            "states": timed(lambda: backend.rollout_states(qpos0, qvel0, controls)),
            "costs": timed(lambda: backend.rollout_costs(qpos0, qvel0, controls, cost)),
        }
        t0 = time.perf_counter()
        batch = controller.sample(gen)
        t1 = time.perf_counter()
        costs = backend.rollout_costs(qpos0, qvel0, batch.controls, cost)
        t2 = time.perf_counter()
        controller.update(batch, costs)
        t3 = time.perf_counter()
        row["iteration"], row["sample_update"] = t3 - t0, (t1 - t0) + (t3 - t2)
        # the same sampled controls through raw mujoco.rollout: their contacts set the physics cost
        sampled = batch.controls[0].numpy().copy()
        row["raw_iteration"] = timed(lambda: pool.rollout([model] * N, datas, init, sampled, state=state))
        if repeat:  # the first round warms up
            for k, v in row.items():
                samples[k].append(v)
    pool.close()
    backend.close()
    raw_s, states_s, costs_s, iter_s, raw_iter_s, sample_update_s = (
        float(np.median(samples[k])) for k in ("raw", "states", "costs", "iteration", "raw_iteration", "sample_update")
    )

    steps = N * H
    print(json.dumps({
        "bench": "cpu_backend",
        "machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine(), "nthread": args.nthread,
                    "torch_threads": torch.get_num_threads()},
        "task": args.task, "N": N, "H": H, "repeats": args.repeats, **installed_versions(),
        "raw_rollout": {"ms": raw_s * 1e3, "world_steps_per_s": steps / raw_s},
        "backend_states": {"ms": states_s * 1e3, "world_steps_per_s": steps / states_s, "overhead_vs_raw": states_s / raw_s - 1},
        "backend_costs": {"ms": costs_s * 1e3, "world_steps_per_s": steps / costs_s, "overhead_vs_raw": costs_s / raw_s - 1},
        "raw_rollout_of_iteration_controls": {"ms": raw_iter_s * 1e3, "world_steps_per_s": steps / raw_iter_s},
        "mppi_iteration": {"ms": iter_s * 1e3, "overhead_vs_raw_same_controls": iter_s / raw_iter_s - 1,
                           "sample_and_update_ms": sample_update_s * 1e3},
    }, indent=2))


if __name__ == "__main__":
    main()
