"""Throughput of the episode pool against the raw engine at the same world count (prints JSON).

    python bench/bench_pool.py --task stairs --slots 300 --samples 30 --episodes 900 --max-steps 300
    python bench/bench_pool.py --backend cpu --slots 4 --episodes 8 --max-steps 30   # a CPU smoke run

Runs a queue of ``--episodes`` episodes (the paper's five methods in turn, seeds 0, 1, ...) through
``--slots`` slots of one closed loop (`mppi_torch.pool`) and reports, over the whole pool (refills
and tail included, the first control step -- kernel loading and graph capture -- timed apart):

- ``ratio_to_raw``: the physics steps of the episodes in flight per second of wall time, over the
  raw engine's rate at the same S x N worlds (reset, then H x (ctrl, mjw.step), graph-captured,
  no cost, on the same backend after the pool);
- ``outside_iteration_fraction``: the share of each control step spent outside the planning
  iteration (references, plant step, trace and episode bookkeeping, host transfers, refills);
- ``occupancy``: the share of slot-steps that run an episode.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import pstats
import tempfile
import time
from pathlib import Path

import torch

from mppi_torch.assembly import EpisodeSpec
from mppi_torch.compose import compose_config
from mppi_torch.pool import PoolStats, run_pool
from mppi_torch.versions import installed_versions


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="stairs")
    parser.add_argument("--backend", default="warp" if torch.cuda.is_available() else "cpu")
    parser.add_argument("--slots", type=int, default=300)
    parser.add_argument("--samples", type=int, default=30)
    parser.add_argument("--horizon", type=int, default=40)
    parser.add_argument("--episodes", type=int, default=900)
    parser.add_argument("--max-steps", type=int, default=300, help="each episode's step limit")
    parser.add_argument("--repeats", type=int, default=5, help="raw-engine timing repeats")
    parser.add_argument("--override", action="append", default=[], help="more config overrides (repeatable)")
    parser.add_argument("--out", default=None, help="also write the JSON here")
    parser.add_argument("--profile", default=None, help="write cProfile's top functions (by own time) here")
    args = parser.parse_args()

    cfg = compose_config([f"task={args.task}", f"backend={args.backend}", "+batch=paper_methods",
                          f"mppi.num_samples={args.samples}", f"mppi.horizon={args.horizon}",
                          f"max_steps={args.max_steps}", *args.override])
    methods = list(cfg.batch_samplers)
    specs = [EpisodeSpec(i // len(methods), methods[i % len(methods)]) for i in range(args.episodes)]
    stats, raw = PoolStats(), {}

    def time_raw(loop) -> None:
        raw["steps_per_s"] = loop.backend.raw_rollout_throughput(repeats=args.repeats) if args.backend == "warp" else None
        raw["worlds"] = loop.S * loop.controls.shape[1]

    first = {}

    def progress(step, active) -> None:
        if step == 0:  # the first step loads kernels and captures graphs: timed apart from the pool
            first["s"], first["wall"] = stats.wall_s, time.perf_counter()
            stats.wall_s = stats.plan_s = 0.0
            stats.steps = stats.slot_steps = stats.busy_slot_steps = stats.planned_slot_steps = 0

    start = time.perf_counter()
    profiler = cProfile.Profile() if args.profile else None
    with tempfile.TemporaryDirectory() as folder:
        if profiler is not None:
            profiler.enable()
        run_pool(cfg, specs, Path(folder), lambda index, result: None, slots=args.slots, stats=stats,
                 progress=progress, before_close=time_raw)
        if profiler is not None:
            profiler.disable()
    total_s = time.perf_counter() - start
    if profiler is not None:
        text = io.StringIO()
        pstats.Stats(profiler, stream=text).sort_stats("tottime").print_stats(40)
        Path(args.profile).write_text(text.getvalue())
    physics = stats.planned_slot_steps * args.samples * args.horizon
    sustained = physics / stats.wall_s if stats.wall_s else 0.0
    device = torch.cuda.get_device_name() if args.backend == "warp" and torch.cuda.is_available() else "cpu"
    out = {
        "task": args.task, "backend": args.backend, "slots": args.slots, "N": args.samples, "H": args.horizon,
        "episodes": args.episodes, "max_steps": args.max_steps, "device": device, "versions": installed_versions(),
        "first_step_s": first.get("s"), "pool_wall_s": stats.wall_s, "total_s": total_s,
        "pool_physics_steps_per_s": sustained, "raw_steps_per_s": raw.get("steps_per_s"), "worlds": raw.get("worlds"),
        "ratio_to_raw": sustained / raw["steps_per_s"] if raw.get("steps_per_s") else None,
        "outside_iteration_fraction": stats.as_dict()["outside_iteration_fraction"],
        "occupancy": stats.occupancy, "control_steps": stats.steps, "ms_per_control_step": 1e3 * stats.wall_s / max(stats.steps, 1),
    }
    text = json.dumps(out, indent=1)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
