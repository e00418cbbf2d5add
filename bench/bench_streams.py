"""Do the paper grid's three task jobs overlap on one GPU? Rollouts alone and side by side; JSON.

    python bench/bench_streams.py [--batch 25] [--samples 30] [--horizon 40] [--repeats 10]

One planning-model rollout backend per task (walk_straight, stairs, big_box), each with
B = --batch controllers x N = --samples worlds, as one job of `experiment=paper_batched` holds.
Times, per task, the captured rollout alone on torch's stream; then all three at once, each on its
own CUDA stream, launched from one thread (the best case) and from one thread per task with a
fence after every rollout (what the streams launcher does). overlap = (sum of the times alone) /
(time of the three together): 1 means the streams queue behind each other, 3 a full overlap.
Off CUDA (Warp's CPU device) it runs the same code as a smoke test and reports no overlap.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import time
from concurrent.futures import ThreadPoolExecutor

import torch

from rollout_inputs import rollout_inputs
from timing import keep_warp_logs_off_stdout, median_seconds

from mppi_torch.config import build_robot
from mppi_torch.compose import compose_config
from mppi_torch.sim.models import build_model

TASKS = ("walk_straight", "stairs", "big_box")


class TaskRollout:
    """One task's planning-model backend with fixed start states, controls and cost references."""

    def __init__(self, task: str, B: int, N: int, H: int, device: str) -> None:
        from mppi_torch.sim.mujoco_warp import WarpRolloutBackend

        cfg = compose_config([f"task={task}"])
        model = build_model(cfg.task.terrain, cfg.task.planner_model, build_robot(cfg.robot))
        like = dict(device=device, dtype=torch.float32)
        self.qpos0, self.qvel0, controls, self.cost = rollout_inputs(cfg, model, B, N, H, like)
        self.controls = torch.tensor(controls, **like)
        self.backend = WarpRolloutBackend(model, B, N, H, device=device)
        self.stream = torch.cuda.Stream(device=device) if device == "cuda" else None
        self.rollout()  # captures the graph

    def rollout(self) -> torch.Tensor:
        return self.backend.rollout_costs(self.qpos0, self.qvel0, self.controls, self.cost)

    def on_own_stream(self):
        return torch.cuda.stream(self.stream) if self.stream is not None else contextlib.nullcontext()


def main() -> None:
    keep_warp_logs_off_stdout()
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--batch", type=int, default=25)
    parser.add_argument("--samples", type=int, default=30)
    parser.add_argument("--horizon", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=10)
    args = parser.parse_args()
    cuda = torch.cuda.is_available()
    device = "cuda" if cuda else "cpu"
    sync = torch.cuda.synchronize if cuda else (lambda: None)
    jobs = {task: TaskRollout(task, args.batch, args.samples, args.horizon, device) for task in TASKS}
    alone = {task: median_seconds(job.rollout, args.repeats, sync) for task, job in jobs.items()}

    def one_thread() -> None:
        for job in jobs.values():
            with job.on_own_stream():
                job.rollout()

    def one_rollout_fenced(job: TaskRollout) -> None:
        with job.on_own_stream():
            job.rollout()
            if job.stream is not None:
                job.stream.synchronize()

    together_one_thread = median_seconds(one_thread, args.repeats, sync)
    with ThreadPoolExecutor(max_workers=len(jobs)) as pool:
        def threads() -> None:
            list(pool.map(one_rollout_fenced, jobs.values()))
        together_threads = median_seconds(threads, args.repeats, sync)
    for job in jobs.values():
        job.backend.close()
    total_alone = sum(alone.values())
    print(json.dumps({
        "bench": "streams",
        "device": torch.cuda.get_device_name() if cuda else "cpu (smoke run: no streams)",
        "B": args.batch, "N": args.samples, "H": args.horizon, "repeats": args.repeats,
        "alone_ms": {task: s * 1e3 for task, s in alone.items()},
        "together_one_thread_ms": together_one_thread * 1e3,
        "together_threads_ms": together_threads * 1e3,
        "overlap_one_thread": total_alone / together_one_thread if cuda else None,
        "overlap_threads": total_alone / together_threads if cuda else None,
        "measured_at": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }, indent=1))


if __name__ == "__main__":
    main()
