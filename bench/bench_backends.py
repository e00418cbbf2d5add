"""Both backends over N: raw step throughput, full MPPI iteration, graph vs eager; prints JSON.

    python bench/bench_backends.py --backends cpu,warp --samples 30,256,1024,4096,16384 --horizon 40 \
        [--task stairs] [--variants default,feet] [--repeats 10] [--eager-max 1024]
    python bench/bench_backends.py --backends warp --tasks walk_straight,stairs,big_box --planners task,fast,fast_dt20

--planners times planning-model presets (conf/planner/) instead of variants: each point's
planning model and horizon are the preset's (dt20 plans H = 20 steps of 20 ms), unless --horizon
is given.

Per (backend, planning-model variant, N), with B = 1 controller and H steps:
- raw_steps_per_s: the ceiling. CPU: `mujoco.rollout` on preallocated arrays. Warp: the same
  rollouts' physics alone (reset, H x (ctrl copy, `mjw.step`)), graph-captured, same start state
  and sampled controls, without cost or state records.
- iteration_ms: one full MPPI iteration (sampling + rollout + cost + update), the timing fence
  included, torch at the backend's thread policy (`torch_threads`; mppi_torch.sim.threads); iteration_steps_per_s = N*H / iteration time, and its ratio to the raw floor.
- warp only: eager_rollout_ms (the same rollout uncaptured, N <= --eager-max) and graph_speedup;
  kernels_per_step, the kernel launches of one eager `mjw.step` (warp's activity timing), and at
  N = --kernel-names-at the launches and GPU time per kernel name (step_kernels).
Variants change only the planning model: default (the task's), feet (only the feet collide),
pyramidal (pyramidal friction cones), iter8 (solver iterations capped at 8), ls4 (line-search
iterations capped at 4; the line search is 24 % of a step on the H100), iter4 (solver and
line-search iterations capped at 4), cg (the conjugate-gradient solver: no Cholesky factorisation
per iteration, more iterations); per_step_cost evaluates the cost inside the captured step
loop instead of once over the recorded states (warp only); skip_qacc_smooth sets MuJoCo Warp's
experimental `opt.run_qacc_smooth = False` (Newton starts from the warm start, the step skips
qacc_smooth and the factorisation of M: fewer kernels per step; warp only).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os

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
from mppi_torch.sim.threads import usable_cores
from mppi_torch.sim.threads import torch_intraop_threads, torch_threads_for
from mppi_torch.versions import installed_versions

from rollout_inputs import rollout_inputs
from timing import keep_warp_logs_off_stdout, median_seconds

VARIANTS = {"default": {}, "feet": {"robot_collision": "feet"}, "pyramidal": {"cone": "pyramidal"},
            "iter8": {"solver_iterations": 8}, "iter4": {"solver_iterations": 4, "ls_iterations": 4},
            "ls4": {"ls_iterations": 4}, "cg": {"solver": "cg"},
            "per_step_cost": {}, "skip_qacc_smooth": {}}  # the last two are backend options
# MuJoCo Warp options (mjw.Model.opt fields with no MjModel counterpart), set before capture
WARP_OPTIONS = {"skip_qacc_smooth": {"run_qacc_smooth": False}}


def raw_cpu_steps_per_s(model: mujoco.MjModel, start: np.ndarray, controls: np.ndarray, repeats: int) -> float:
    N, H, _ = controls.shape
    nthread = usable_cores()
    pool = mj_rollout.Rollout(nthread=nthread)
    datas = [mujoco.MjData(model) for _ in range(nthread)]
    init, state = np.tile(start, (N, 1)), np.empty((N, H, start.shape[0]))
    seconds = median_seconds(lambda: pool.rollout([model] * N, datas, init, controls, state=state), repeats)
    pool.close()
    return N * H / seconds


def step_kernels(backend) -> dict | None:
    """Kernel launches of one eager mjw.step on the backend's Data: their count and, per kernel
    name, launches and GPU microseconds (None if warp cannot tell)."""
    import mujoco_warp as mjw
    import warp as wp

    try:
        wp.timing_begin(cuda_filter=wp.TIMING_KERNEL)
        mjw.step(backend.m, backend.d)
        results = wp.timing_end()
    except Exception:  # older warp without activity timing
        return None
    per_name: dict[str, list] = {}
    for r in results:
        entry = per_name.setdefault(r.name.split("(")[0], [0, 0.0])
        entry[0] += 1
        entry[1] += r.elapsed * 1e3  # ms -> us
    top = sorted(per_name.items(), key=lambda kv: -kv[1][0])[:25]
    return {"count": len(results), "gpu_us": sum(r.elapsed for r in results) * 1e3,
            "top": {name: {"launches": n, "us": round(us, 1)} for name, (n, us) in top}}


def bench_point(cfg, backend_name: str, variant: str, N: int, H: int, repeats: int, eager_max: int,
                with_kernel_names: bool = False) -> dict:
    model_cfg = dataclasses.replace(cfg.task.planner_model, **VARIANTS[variant])
    model = build_model(cfg.task.terrain, model_cfg, build_robot(cfg.robot))
    device = "cuda" if backend_name == "warp" and torch.cuda.is_available() else "cpu"  # warp on CPU: a smoke run
    dtype = torch.float32 if backend_name == "warp" else torch.float64
    like = dict(device=device, dtype=dtype)
    sync = torch.cuda.synchronize if device == "cuda" else (lambda: None)
    start = full_state_template(model, "home")  # the raw CPU rollout's initial full state
    qpos0, qvel0, controls, cost = rollout_inputs(cfg, model, 1, N, H, like)
    controls_np = controls[0]  # (N, H, m)
    run_cfg = dataclasses.replace(cfg, backend=dataclasses.replace(cfg.backend, device=device, dtype=str(dtype).split(".")[1]),
                                  mppi=dataclasses.replace(cfg.mppi, horizon=H, num_samples=N))
    controller = MPPIController(build_sampler(run_cfg), MPPIConfig.from_settings(run_cfg.mppi))
    controller.reset(torch.tensor(model.key("home").ctrl, **like), 1)
    gen = torch.Generator(device=device).manual_seed(0)

    point = {"backend": backend_name, "task": cfg.task.name, "planner": cfg.planner_preset, "variant": variant, "N": N, "H": H,
             "planner_timestep": model.opt.timestep}
    if backend_name == "cpu":
        backend = CpuRolloutBackend(model)
        point["raw_steps_per_s"] = raw_cpu_steps_per_s(model, start, controls_np, repeats)
    else:
        from mppi_torch.sim.mujoco_warp import WarpRolloutBackend

        backend = WarpRolloutBackend(model, 1, N, H, per_step_cost=variant == "per_step_cost")
        for option, value in WARP_OPTIONS.get(variant, {}).items():
            setattr(backend.m.opt, option, value)
        point["nconmax"], point["njmax"] = backend.nconmax, backend.njmax

    def iteration() -> None:
        batch = controller.sample(gen)
        controller.update(batch, backend.rollout_costs(qpos0, qvel0, batch.controls, cost))

    iteration_s = median_seconds(iteration, repeats, sync)
    point["iteration_ms"] = iteration_s * 1e3
    point["iteration_steps_per_s"] = N * H / iteration_s
    if backend_name == "warp":
        controls = torch.tensor(controls_np, **like)[None]
        graph_s = median_seconds(lambda: backend.rollout_costs(qpos0, qvel0, controls, cost), repeats, sync)
        point["rollout_ms"] = graph_s * 1e3
        if N <= eager_max:
            graph, backend.use_graph = backend.use_graph, False
            eager_s = median_seconds(lambda: backend.rollout_costs(qpos0, qvel0, controls, cost), max(1, repeats // 5), sync)
            backend.use_graph = graph
            point["eager_rollout_ms"] = eager_s * 1e3
            point["graph_speedup"] = eager_s / graph_s
        kernels = step_kernels(backend)
        point["kernels_per_step"] = None if kernels is None else kernels["count"]
        if kernels is not None and with_kernel_names:
            point["step_kernels"] = kernels
        backend.check_overflow()
        # the same rollouts (reset, H x (ctrl, mjw.step)) without cost or records, graph-captured,
        # with the sampled controls of one more iteration (contacts, hence solver work, follow them)
        iteration()
        point["raw_steps_per_s"] = backend.raw_rollout_throughput(repeats=repeats)
    point["iteration_vs_raw"] = point["iteration_steps_per_s"] / point["raw_steps_per_s"]
    backend.close()
    return point


def main() -> None:
    keep_warp_logs_off_stdout()
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--backends", default="cpu,warp")
    parser.add_argument("--samples", default="30,256,1024,4096,16384")
    parser.add_argument("--horizon", type=int, default=None, help="H (default: the planner preset's, 40 for the task's)")
    parser.add_argument("--task", default="stairs")
    parser.add_argument("--tasks", default=None, help="several tasks, comma-separated (overrides --task)")
    parser.add_argument("--variants", default="default")
    parser.add_argument("--planners", default="task", help="planner presets (conf/planner/), comma-separated")
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--eager-max", type=int, default=1024)
    parser.add_argument("--cpu-max", type=int, default=16384, help="largest N for the CPU backend")
    parser.add_argument("--kernel-names-at", type=int, default=1024, help="N at which to list each step's kernels by name")
    args = parser.parse_args()

    tasks = (args.tasks or args.task).split(",")
    points = []
    for task in tasks:
        for planner in args.planners.split(","):
            cfg = compose_config([f"task={task}", f"planner={planner}"])
            horizon = args.horizon or cfg.mppi.horizon
            for backend_name in args.backends.split(","):
                for variant in args.variants.split(","):
                    for N in (int(n) for n in args.samples.split(",")):
                        if backend_name == "cpu" and N > args.cpu_max:
                            continue
                        # torch's threads as the backend's episodes run them (mppi_torch.sim.threads)
                        with torch_intraop_threads(torch_threads_for(backend_name, None)):
                            points.append(bench_point(cfg, backend_name, variant, N, horizon, args.repeats, args.eager_max,
                                                      with_kernel_names=N == args.kernel_names_at))
                            points[-1]["torch_threads"] = torch.get_num_threads()
                        print(json.dumps(points[-1]), flush=True)
    print(json.dumps({
        "bench": "backends", "task": ",".join(tasks), "cpus": os.cpu_count(), "rollout_threads": usable_cores(),
        **installed_versions(),  # which mujoco-warp ran matters: /tmp/site_alt can put another ahead of /tmp/site
        "gpu": torch.cuda.get_device_name() if torch.cuda.is_available() else None, "points": points,
    }, indent=1))


if __name__ == "__main__":
    main()
