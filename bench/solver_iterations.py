"""How many Newton iterations the planning model's solver needs, per world and per step.

On the GPU, mujoco_warp runs the solver loop as a CUDA-graph `while` over all worlds at once: a
step costs the iterations of its slowest world, so the per-step maximum over N worlds is what
sets the kernel count. This measures that maximum (and the mean) with CPU MuJoCo on the task's
planning model, from states of a recorded episode with sampled controls around its applied
ones, for solver iteration caps; and how far a capped rollout drifts from the uncapped one.

    python bench/solver_iterations.py --task stairs --trace runs/.../trace_seed0.npz
Prints JSON.
"""

from __future__ import annotations

import argparse
import copy
import json

import mujoco
import numpy as np
import torch

from mppi_torch.config import build_robot
from mppi_torch.compose import compose_config
from mppi_torch.episode import build_sampler, on_robot
from mppi_torch.sim.models import build_model


def rollout_niter(model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray, ctrl: np.ndarray):
    """Step N worlds H steps; solver iterations (N, H), line-search cost evaluations summed over
    a step's iterations (N, H), and final qpos (N, nq).

    qpos (N, nq), qvel (N, nv), ctrl (N, H, m).
    """
    data = mujoco.MjData(model)
    n, h, _ = ctrl.shape
    niter = np.zeros((n, h), dtype=np.int64)
    neval = np.zeros((n, h), dtype=np.int64)
    final = np.zeros((n, model.nq))
    for i in range(n):
        mujoco.mj_resetData(model, data)
        data.qpos[:] = qpos[i]
        data.qvel[:] = qvel[i]
        for t in range(h):
            data.ctrl[:] = ctrl[i, t]
            mujoco.mj_step(model, data)
            niter[i, t] = int(data.solver_niter[0])
            neval[i, t] = sum(int(data.solver[k].neval) for k in range(min(niter[i, t], len(data.solver))))
        final[i] = data.qpos
    return niter, neval, final


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="stairs")
    parser.add_argument("--trace", required=True, help="trace npz of an episode of this task (mppi-run save_trace=true)")
    parser.add_argument("--samples", type=int, default=256)
    parser.add_argument("--horizon", type=int, default=40)
    parser.add_argument("--states", type=int, default=4, help="episode states to start from, evenly spaced")
    parser.add_argument(
        "--variants",
        default="default;iterations=8;iterations=4;tolerance=1e-5;tolerance=1e-4;tolerance=1e-5,iterations=8",
        help="';'-separated planning-model option sets, each 'field=value,...' on MjModel.opt; 'default' as configured",
    )
    args = parser.parse_args()

    cfg = compose_config([f"task={args.task}", "sampler=cubic", "sampler.num_knots=4", f"mppi.num_samples={args.samples}"])
    trace = np.load(args.trace)
    steps = np.linspace(0, len(trace["qpos"]) - args.horizon - 1, args.states).astype(int)
    sampler = build_sampler(cfg)
    generator = torch.Generator().manual_seed(0)
    sigma = torch.tensor(list(on_robot(cfg)[0].task.noise_sigma["walk"]) * 4, dtype=torch.float64)
    starts = []
    for step in steps:
        applied = torch.as_tensor(trace["ctrl"][step : step + args.horizon], dtype=torch.float64)
        batch = sampler.sample(sampler.knots_of(applied)[None], args.samples, generator, sigma=sigma)
        starts.append((int(step), trace["qpos"][step], trace["qvel"][step], batch.controls[0].numpy()))

    results = {"task": args.task, "samples": args.samples, "horizon": args.horizon, "states": steps.tolist(), "variants": {}}
    reference_final = {}
    base_model = build_model(cfg.task.terrain, cfg.task.planner_model, build_robot(cfg.robot))
    for variant in args.variants.split(";"):
        model = copy.deepcopy(base_model)
        for assignment in [] if variant == "default" else variant.split(","):
            name, value = assignment.split("=")
            if not hasattr(model.opt, name):
                raise SystemExit(f"unknown MjModel.opt field {name!r} in variant {variant!r}")
            setattr(model.opt, name, type(getattr(model.opt, name))(float(value)))
        per_state = []
        for step, qpos, qvel, ctrl in starts:
            niter, neval, final = rollout_niter(model, np.repeat(qpos[None], args.samples, 0), np.repeat(qvel[None], args.samples, 0), ctrl)
            if variant == "default":
                reference_final[step] = final
            drift = np.linalg.norm(final[:, :3] - reference_final[step][:, :3], axis=1)
            per_state.append(
                {
                    "step": step,
                    "mean_niter": float(niter.mean()),
                    "max_over_worlds_per_step_mean": float(niter.max(axis=0).mean()),
                    "max_niter": int(niter.max()),
                    # the line search (24 % of a GPU step) evaluates the cost this often per step
                    "mean_linesearch_evals": float(neval.mean()),
                    "max_over_worlds_linesearch_evals_per_step_mean": float(neval.max(axis=0).mean()),
                    "trunk_drift_m_median": float(np.median(drift)),
                    "trunk_drift_m_p95": float(np.percentile(drift, 95)),
                }
            )
        results["variants"][variant] = per_state
    print(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
