"""Compile MuJoCo Warp's CUDA kernels ahead of time, on a machine without a GPU; pack the cache.

    python bench/aot_kernels.py --arch 90 --tasks walk_straight,stairs,big_box --out warp_cache.tgz

For your own GPU machine with a cold Warp kernel cache (a fresh container, a node without network
or build time to spare): its first step would spend minutes compiling mujoco_warp's kernels. Warp's NVRTC compiles for any CUDA arch without a GPU, so this runs the
episode code of each task on Warp's CPU device, records every (module, block_dim) that a CUDA
launch of the same call would load (a CPU launch resolves block_dim to 1, a CUDA one keeps the
requested value or 256), compiles each for ``--arch`` into Warp's kernel cache layout and packs
the CUDA artifacts. On the GPU machine, ``mkdir -p ~/.cache && tar xzf warp_cache.tgz -C ~/.cache``
puts them where Warp looks; it then finds the modules by hash ("(cached)" in its load log) and
compiles only what this run did not reach (the tile-Cholesky kernels, which need the driver to
link). The same versions of warp-lang and mujoco-warp must be installed on both machines.
Prints JSON: modules compiled, seconds, archive size.
"""

from __future__ import annotations

import argparse
import json
import os
import tarfile
import time
from pathlib import Path
from typing import Callable

from warp_launch_hook import hook_launches


def record_cuda_variants() -> tuple[set, Callable[[], None]]:
    """Record each launch's (module, the block_dim a CUDA launch would use); returns them and the undo."""
    seen: set = set()

    def record(kernel, *args, block_dim=None, **kwargs):
        seen.add((kernel.module, 256 if block_dim is None or block_dim <= 0 else int(block_dim)))

    return seen, hook_launches(record)


def run_tasks(tasks: list[str], samples: int, horizon: int, steps: int) -> None:
    """A few batched control steps of each task on the Warp backend (here: Warp's CPU device)."""
    from mppi_torch.compose import compose_config
    from mppi_torch.compose import sampler_config
    from mppi_torch.episode import EpisodeSpec, build_backend, run_episodes

    for task in tasks:
        # pushes every step, so the disturbed plant's code paths load their kernels too
        cfg = compose_config([
            f"task={task}", "backend=warp", "backend.device=cpu", f"max_steps={steps}", f"mppi.num_samples={samples}",
            f"mppi.horizon={horizon}", "disturbance.push_impulse=2", "disturbance.push_interval_steps=1",
            "disturbance.push_duration_steps=1",
        ])
        specs = [EpisodeSpec(0, sampler_config("cubic", num_knots=4)), EpisodeSpec(1, sampler_config("normal", num_knots=None))]
        backend, plant = build_backend(cfg, len(specs), seeds=[0, 1])
        run_episodes(cfg, specs, backend=backend, plant=plant)
        backend.raw_rollout_throughput(1)
        backend.close()


def compile_variants(variants: set, arch: int) -> tuple[list[str], dict[str, str]]:
    """Compile each (module, block_dim) for `arch` into Warp's kernel cache.

    Returns the dir names compiled and, per module that cannot be built here, why: kernels that
    link cuSOLVERDx/cuBLASDx LTO code (tile Cholesky) fail to link without a driver, so the GPU
    machine compiles those itself.
    """
    import warp as wp

    names, failed = [], {}
    for module, block_dim in sorted(variants, key=lambda v: (v[0].name, v[1])):
        saved = module.options["block_dim"]
        module.options["block_dim"] = block_dim  # the identifier (and hash) of the CUDA variant
        try:
            wp.compile_aot_module(module, arch=arch, module_dir=Path(wp.config.kernel_cache_dir) / module.get_module_identifier())
            names.append(module.get_module_identifier())
        except RuntimeError as e:
            failed[f"{module.name}@{block_dim}"] = str(e).strip().splitlines()[-1][:200]
        finally:
            module.options["block_dim"] = saved
    return names, failed


def pack(cache_dir: Path, names: list[str], arch: int, out: Path) -> int:
    """tar.gz of the named module dirs (CUDA artifacts, source and meta) as warp/<version>/<name>."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    with tarfile.open(tmp, "w:gz") as tar:
        for name in names:
            for f in sorted((cache_dir / name).iterdir()):
                if f.suffix in (".cu", ".meta") or f.name.endswith((f".sm{arch}.cubin", f".sm{arch}.ptx")):
                    tar.add(f, arcname=f"warp/{cache_dir.name}/{name}/{f.name}")
    os.replace(tmp, out)
    return out.stat().st_size


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--arch", type=int, default=90, help="CUDA arch (90: H100 and H200)")
    parser.add_argument("--tasks", default="walk_straight,stairs,big_box")
    parser.add_argument("--out", default="warp_cache.tgz")
    args = parser.parse_args()

    import warp as wp

    wp.config.quiet = True
    start = time.perf_counter()
    variants, restore = record_cuda_variants()
    try:
        run_tasks(args.tasks.split(","), samples=4, horizon=6, steps=2)
    finally:
        restore()
    ran_s = time.perf_counter() - start
    names, failed = compile_variants(variants, args.arch)
    size = pack(Path(wp.config.kernel_cache_dir), names, args.arch, Path(args.out))
    print(json.dumps({"modules": len(names), "not_built_here": failed, "arch": args.arch, "run_s": round(ran_s, 1),
                      "total_s": round(time.perf_counter() - start, 1), "archive": args.out, "bytes": size}))


if __name__ == "__main__":
    main()
