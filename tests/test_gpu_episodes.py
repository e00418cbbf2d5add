"""Closed-loop episodes on the MuJoCo Warp backend (GPU only; skipped without CUDA)."""

import pytest
import torch

pytestmark = [
    pytest.mark.gpu,
    pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device for the MuJoCo Warp backend"),
]


def _single_runs_on_own_streams(cfg, seeds):
    """One single-episode run per seed, all at once: a thread and a CUDA stream each (the streams launcher's way)."""
    from concurrent.futures import ThreadPoolExecutor

    from mppi_torch.episode import run_episodes
    from mppi_torch.sim.cuda_sections import own_stream

    def one(seed):
        with own_stream(cfg.backend.device):
            return run_episodes(cfg, [seed])[0]

    with ThreadPoolExecutor(max_workers=len(seeds)) as pool:
        return list(pool.map(one, seeds))


def test_batched_episodes_match_single_runs_on_gpu():
    from mppi_torch.compose import compose_config
    from mppi_torch.episode import run_episodes

    cfg = compose_config(["backend=warp", "task=walk_straight", "max_steps=700"])
    seeds = [0, 1, 2, 3]
    batched = run_episodes(cfg, seeds)
    single = _single_runs_on_own_streams(cfg, seeds)
    assert [r.metrics.success for r in batched] == [r.metrics.success for r in single]
    # float32 GPU reductions may pick other kernels for other batch sizes, so the steps may drift
    # by a few; the outcome is what must agree
    for b, s in zip(batched, single):
        assert b.metrics.failure_reason == s.metrics.failure_reason
