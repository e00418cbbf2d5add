"""The episode pool on the MuJoCo Warp backend (GPU only; skipped without CUDA)."""

import numpy as np
import pytest
import torch

pytestmark = [
    pytest.mark.gpu,
    pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device for the MuJoCo Warp backend"),
]


def test_pooled_gpu_episodes_stay_as_close_to_the_lockstep_batch_as_two_lockstep_runs(tmp_path):
    """On the GPU no two runs agree bit for bit (float atomics), so a pooled episode is held against
    the lockstep batch's as the lockstep batch is against itself: over the first control steps the
    two distances are of one size (the closed loop amplifies float32 differences from the start)."""
    from mppi_torch.assembly import EpisodeSpec
    from mppi_torch.compose import compose_config
    from mppi_torch.episode import run_episodes
    from mppi_torch.pool import run_pool

    cfg = compose_config(["backend=warp", "task=walk_straight", "max_steps=40", "+batch=paper_methods"])
    specs = [EpisodeSpec(seed, sampler) for sampler in cfg.batch_samplers for seed in (0, 1)]
    lockstep, again = run_episodes(cfg, specs), run_episodes(cfg, specs)
    pooled = {}
    run_pool(cfg, specs, tmp_path, lambda index, result: pooled.__setitem__(index, result), slots=4)
    steps = 10
    rerun = max(np.abs(a.trace["qpos"][:steps] - b.trace["qpos"][:steps]).max() for a, b in zip(lockstep, again))
    pool = max(np.abs(pooled[i].trace["qpos"][:steps] - lockstep[i].trace["qpos"][:steps]).max() for i in range(len(specs)))
    assert sorted(pooled) == list(range(len(specs)))
    assert all(np.isfinite(r.trace["qpos"]).all() for r in pooled.values())
    # measured on an H100: 0.033 rad pooled against 0.030 between two lockstep runs (10 steps, 10 episodes)
    assert pool < 10 * max(rerun, 1e-4), (pool, rerun)
