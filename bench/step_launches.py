"""Kernel launches in one mjw.step of a task's planning model, counted on Warp's CPU device.

At N = 1024 a MuJoCo Warp step on the H100 is bound by per-launch latency more than by compute
(docs/results/benchmarks), so the kernels a step launches say much of what it costs there, and
counting them needs no GPU. This wraps Warp's launch, steps N worlds on the CPU device from the
states that a rollout of random controls around the standing pose reaches (feet in contact), and
counts the launches of one step with the Newton solver capped at 1 and at 2 iterations: their
difference is the launches per solver iteration, the rest is the step outside the solver. On the
GPU the solver runs as a CUDA-graph `while` until every world has converged (about 16 iterations
on the stairs), so a GPU step launches about `outside + 16 * per_iteration` kernels.

A proxy: some mujoco-warp code branches on the device (fused kernels only on CUDA with many
worlds, for one), and a launch's cost is not a constant. bench_backends.py's kernels_per_step is
the GPU's own count.

    python bench/step_launches.py --task stairs                            # the installed mujoco-warp
    PYTHONPATH=/tmp/site_alt python bench/step_launches.py --task stairs   # another one ahead of it
Prints JSON.
"""

from __future__ import annotations

import argparse
import json
import math
from collections import Counter

import torch

from mppi_torch.config import build_robot
from mppi_torch.compose import compose_config
from mppi_torch.sim.models import build_model
from mppi_torch.versions import installed_versions

from rollout_inputs import rollout_inputs
from timing import keep_warp_logs_off_stdout
from warp_launch_hook import hook_launches

NEWTON_ITERATIONS_ON_THE_GPU = 16  # per step on the stairs at N = 1024 (docs/results/solver_iterations)


def count_launches(step) -> Counter:
    """Kernel name -> launches on a non-empty grid while `step()` runs."""
    counts: Counter = Counter()

    def count(kernel, dim=1, *args, **kwargs):
        # warp returns before dispatch on an empty grid (no kernel runs on the GPU either)
        if math.prod(dim if isinstance(dim, (tuple, list)) else (dim,)) > 0:
            counts[kernel.key.split("(")[0]] += 1

    restore = hook_launches(count)
    try:
        step()
    finally:
        restore()
    return counts


def main() -> None:
    keep_warp_logs_off_stdout()
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="stairs")
    parser.add_argument("--samples", type=int, default=8, help="worlds N (the count does not depend on N)")
    parser.add_argument("--horizon", type=int, default=20, help="steps of the rollout that sets the counted state")
    args = parser.parse_args()

    import mujoco_warp as mjw

    from mppi_torch.sim.mujoco_warp import WarpRolloutBackend

    cfg = compose_config([f"task={args.task}"])
    model = build_model(cfg.task.terrain, cfg.task.planner_model, build_robot(cfg.robot))
    like = dict(device="cpu", dtype=torch.float32)
    qpos0, qvel0, controls, cost = rollout_inputs(cfg, model, 1, args.samples, args.horizon, like)
    backend = WarpRolloutBackend(model, 1, args.samples, args.horizon, device="cpu")
    backend.rollout_costs(qpos0, qvel0, torch.tensor(controls, **like), cost)  # leaves d at the rollouts' end

    per_cap = {}
    for cap in (1, 2):
        backend.m.opt.iterations = cap
        per_cap[cap] = count_launches(lambda: mjw.step(backend.m, backend.d))
    backend.check_overflow()
    backend.close()

    one, two = sum(per_cap[1].values()), sum(per_cap[2].values())
    per_iteration = per_cap[2] - per_cap[1]
    outside = one - (two - one)
    print(json.dumps({
        "bench": "step_launches", "task": args.task, "nv": model.nv, **installed_versions(),
        "launches_at_1_iteration": one, "launches_at_2_iterations": two,
        "per_newton_iteration": two - one, "outside_the_solver": outside,
        "gpu_step_estimate": outside + NEWTON_ITERATIONS_ON_THE_GPU * (two - one),
        "per_iteration_kernels": dict(per_iteration.most_common()),
        "kernels_at_1_iteration": dict(per_cap[1].most_common()),
    }, indent=1))


if __name__ == "__main__":
    main()
