"""Wall time of B episodes run in lockstep against the same B episodes one after another; JSON.

    python bench/bench_batched_episodes.py --backend warp --task stairs --seeds 5 --max-steps 300

B = (5 paper methods) x seeds. The sequential runs reuse one backend and plant built for a single
episode (so neither side pays model loading or graph capture inside the timing, beyond its first
episode). Also reports whether each episode's outcome (success, steps) agrees between the two.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import torch
from timing import keep_warp_logs_off_stdout

from mppi_torch.compose import compose_config
from mppi_torch.compose import sampler_config
from mppi_torch.episode import EpisodeSpec, build_backend, run_episodes

PAPER_METHODS = [sampler_config("normal", num_knots=None), sampler_config("cubic", num_knots=4), sampler_config("cubic", num_knots=8),
                 sampler_config("bezier", num_knots=4), sampler_config("linear", num_knots=10)]


def main() -> None:
    keep_warp_logs_off_stdout()
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--backend", default="warp", choices=["cpu", "warp"])
    parser.add_argument("--task", default="walk_straight")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--max-steps", type=int, default=300)
    parser.add_argument("--samples", type=int, default=30)
    args = parser.parse_args()

    cfg = compose_config([f"task={args.task}", f"backend={args.backend}", f"max_steps={args.max_steps}",
                          f"mppi.num_samples={args.samples}"])
    specs = [EpisodeSpec(seed, sampler) for sampler in PAPER_METHODS for seed in range(args.seeds)]
    sync = torch.cuda.synchronize if cfg.backend.device.startswith("cuda") else (lambda: None)

    backend, plant = build_backend(cfg, len(specs))
    run_episodes(cfg, specs[:1] * len(specs), backend=backend, plant=plant)  # warm-up: compile, capture
    sync()
    start = time.perf_counter()
    batched = run_episodes(cfg, specs, backend=backend, plant=plant)
    sync()
    batched_s = time.perf_counter() - start
    backend.close()

    backend, plant = build_backend(cfg, 1)
    run_episodes(cfg, specs[:1], backend=backend, plant=plant)
    sync()
    start = time.perf_counter()
    sequential = [run_episodes(cfg, [spec], backend=backend, plant=plant)[0] for spec in specs]
    sync()
    sequential_s = time.perf_counter() - start
    backend.close()

    same = [(a.metrics.success, a.metrics.steps_to_goal) == (b.metrics.success, b.metrics.steps_to_goal)
            for a, b in zip(batched, sequential)]
    print(json.dumps({
        "bench": "batched_episodes", "backend": args.backend, "task": args.task, "episodes": len(specs),
        "N": args.samples, "H": cfg.mppi.horizon, "max_steps": args.max_steps,
        "device": torch.cuda.get_device_name() if torch.cuda.is_available() else "cpu",
        "batched_s": batched_s, "sequential_s": sequential_s, "speedup": sequential_s / batched_s,
        "steps_run_batched": int(sum(r.metrics.steps_run for r in batched)),
        "steps_run_sequential": int(sum(r.metrics.steps_run for r in sequential)),
        # the steady MPPI iteration of one lockstep step (all B episodes) and of one single episode
        "batched_iteration_ms": float(np.mean([r.metrics.ms_per_iter_mean for r in batched])),
        "sequential_iteration_ms": float(np.mean([r.metrics.ms_per_iter_mean for r in sequential])),
        "outcome_agrees": f"{sum(same)}/{len(same)}",
        "successes_batched": int(sum(r.metrics.success for r in batched)),
        "successes_sequential": int(sum(r.metrics.success for r in sequential)),
    }, indent=2))


if __name__ == "__main__":
    main()
