"""How much contact the CPU planner's rollouts make, and where it comes from; prints JSON.

    python bench/contact_load.py [--task walk_straight] [--samples 30] [--episode-steps 300] [--every 20] \
        [--iterations 60]

The physics of a rollout costs what its contacts cost: solver iterations grow with the active
constraints. Three sources of controls, rolled out on the planning model with `mj_step` one world
at a time to count, per step, the contacts of the feet, the contacts of the other robot geoms, and
the Newton iterations:
- closed_loop: the sampled controls of a closed-loop episode (the task's default method, seed 0)
  every --every control steps, and the samples' mean control (the noise-free plan, nearly);
  beside them the plant's own contacts over the same horizons (the planning model at the states
  the plant then went through), which is what the walking itself touches;
- fixed_state_warm: the bench's iteration (bench_backends.py, bench_cpu_backend.py): MPPI iterated
  at the fixed 'home' state, the nominal warm-started (updated and shifted) every iteration although
  the state never moves;
- fixed_state_reset: the same iterations with the nominal reset to the standing controls each time,
  so only the warm start differs from fixed_state_warm.
Per source: means over rollouts and steps, per quarter of the horizon, and (fixed-state sources)
per iteration, so a drift over iterations shows.
"""

from __future__ import annotations

import argparse
import json

import mujoco
import numpy as np
import torch

from mppi_torch.compose import compose_config
from mppi_torch.episode import build_backend, build_sampler, run_episodes
from mppi_torch.mppi import MPPIConfig, MPPIController
from mppi_torch.sim.threads import torch_intraop_threads, torch_threads_for

from rollout_inputs import rollout_inputs


def contact_counts(model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray, ctrl: np.ndarray) -> dict[str, np.ndarray]:
    """Per world and step (n, H): foot contacts, other robot contacts, solver iterations.
    qpos (n, nq), qvel (n, nv), ctrl (n, H, m)."""
    feet = np.array(["foot" in model.geom(g).name for g in range(model.ngeom)])
    data = mujoco.MjData(model)
    n, h, _ = ctrl.shape
    out = {k: np.zeros((n, h), dtype=np.int64) for k in ("foot_contacts", "other_contacts", "solver_iterations")}
    for i in range(n):
        mujoco.mj_resetData(model, data)
        data.qpos[:], data.qvel[:] = qpos[i], qvel[i]
        for t in range(h):
            data.ctrl[:] = ctrl[i, t]
            mujoco.mj_step(model, data)
            geoms = np.stack([data.contact.geom1[: data.ncon], data.contact.geom2[: data.ncon]])
            on_foot = feet[geoms].any(axis=0)
            out["foot_contacts"][i, t] = int(on_foot.sum())
            out["other_contacts"][i, t] = int((~on_foot).sum())
            out["solver_iterations"][i, t] = int(data.solver_niter[0])
    return out


def state_contacts(model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray) -> dict[str, np.ndarray]:
    """Foot and other robot contacts (T,) of the model at each of T states (qpos (T, nq), qvel (T, nv))."""
    feet = np.array(["foot" in model.geom(g).name for g in range(model.ngeom)])
    data = mujoco.MjData(model)
    out = {k: np.zeros(len(qpos), dtype=np.int64) for k in ("foot_contacts", "other_contacts")}
    for k in range(len(qpos)):
        data.qpos[:], data.qvel[:] = qpos[k], qvel[k]
        mujoco.mj_forward(model, data)
        on_foot = feet[np.stack([data.contact.geom1[: data.ncon], data.contact.geom2[: data.ncon]])].any(axis=0)
        out["foot_contacts"][k], out["other_contacts"][k] = int(on_foot.sum()), int((~on_foot).sum())
    return out


def summary(counts: list[dict[str, np.ndarray]]) -> dict:
    """Means over worlds and steps, and per horizon quarter, of a list of contact_counts results."""
    stacked = {k: np.concatenate([c[k] for c in counts]) for k in counts[0]}
    horizon = stacked["foot_contacts"].shape[1]
    quarters = np.array_split(np.arange(horizon), 4)
    return {k: {"mean": float(v.mean()), "by_horizon_quarter": [float(v[:, q].mean()) for q in quarters]}
            for k, v in stacked.items()}


class CapturingBackend:
    """A rollout backend that keeps copies of the start states and controls of every k-th call."""

    def __init__(self, inner, every: int) -> None:
        self.inner, self.every, self.calls, self.captured = inner, every, 0, []

    def rollout_costs(self, qpos0, qvel0, controls, stage_cost):
        if self.calls % self.every == 0:
            self.captured.append((qpos0.numpy().copy(), qvel0.numpy().copy(), controls.numpy().copy()))
        self.calls += 1
        return self.inner.rollout_costs(qpos0, qvel0, controls, stage_cost)

    def close(self) -> None:
        self.inner.close()


def closed_loop(cfg, model: mujoco.MjModel, every: int) -> dict:
    inner, plant = build_backend(cfg, 1, [cfg.seed])
    backend = CapturingBackend(inner, every)
    try:
        (result,) = run_episodes(cfg, [cfg.seed], backend=backend, plant=plant)
    finally:
        backend.close()
    # the plant's own contacts, on the planning model at the plant's states: trace row s + t is
    # where step t of the plan made at control step s would have led
    trace = result.trace
    plant = state_contacts(model, trace["qpos"], trace["qvel"])
    sampled, nominal, plant_ahead = [], [], []
    for step, (qpos0, qvel0, controls) in zip(range(0, len(trace["qpos"]), every), backend.captured):
        N, H = controls.shape[1:3]
        if step + H > len(trace["qpos"]):
            break
        sampled.append(contact_counts(model, np.repeat(qpos0, N, 0), np.repeat(qvel0, N, 0), controls[0]))
        # the samples' mean stands for the noise-free plan (the knot noise has zero mean)
        nominal.append(contact_counts(model, qpos0, qvel0, controls[0].mean(axis=0, keepdims=True)))
        plant_ahead.append({k: v[None, step:step + H] for k, v in plant.items()})
    return {"steps_run": int(result.metrics.steps_run), "success": bool(result.metrics.success),
            "iterations_counted": len(sampled), "sampled_rollouts": summary(sampled),
            "mean_control_rollout": summary(nominal), "plant_over_the_same_horizons": summary(plant_ahead)}


def fixed_state(cfg, model: mujoco.MjModel, iterations: int, warm: bool) -> dict:
    like = dict(device="cpu", dtype=torch.float64)
    N, H = cfg.mppi.num_samples, cfg.mppi.horizon
    qpos0, qvel0, _, cost = rollout_inputs(cfg, model, 1, N, H, like)
    backend, _ = build_backend(cfg, 1)
    controller = MPPIController(build_sampler(cfg), MPPIConfig.from_settings(cfg.mppi))
    standing = torch.tensor(model.key("home").ctrl, **like)
    controller.reset(standing, 1)
    gen = torch.Generator().manual_seed(0)
    per_iteration = []
    try:
        for _ in range(iterations):
            if not warm:
                controller.reset(standing, 1)
            batch = controller.sample(gen)
            controller.update(batch, backend.rollout_costs(qpos0, qvel0, batch.controls, cost))
            counts = contact_counts(model, np.repeat(qpos0.numpy(), N, 0), np.repeat(qvel0.numpy(), N, 0),
                                    batch.controls[0].numpy())
            per_iteration.append(counts)
    finally:
        backend.close()
    tenths = np.array_split(np.arange(iterations), min(10, iterations))
    return {"iterations": iterations, "sampled_rollouts": summary(per_iteration),
            "by_iteration_tenth": {k: [float(np.mean([per_iteration[i][k].mean() for i in part])) for part in tenths]
                                   for k in per_iteration[0]}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="walk_straight")
    parser.add_argument("--samples", type=int, default=30)
    parser.add_argument("--horizon", type=int, default=40)
    parser.add_argument("--episode-steps", type=int, default=300, help="control steps of the closed-loop episode")
    parser.add_argument("--every", type=int, default=20, help="closed loop: count the rollouts of every k-th iteration")
    parser.add_argument("--iterations", type=int, default=60, help="fixed-state iterations")
    args = parser.parse_args()

    cfg = compose_config([f"task={args.task}", f"mppi.num_samples={args.samples}", f"mppi.horizon={args.horizon}",
                          f"max_steps={args.episode_steps}"])
    backend, _ = build_backend(cfg, 1)
    model = backend.model  # the planning model
    backend.close()
    with torch_intraop_threads(torch_threads_for("cpu", None)):
        result = {
            "bench": "contact_load", "task": args.task, "N": args.samples, "H": args.horizon,
            "closed_loop": closed_loop(cfg, model, args.every),
            "fixed_state_warm": fixed_state(cfg, model, args.iterations, warm=True),
            "fixed_state_reset": fixed_state(cfg, model, args.iterations, warm=False),
        }
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
