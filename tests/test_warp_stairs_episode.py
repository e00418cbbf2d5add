"""The issue's long GPU episode: stairs with CubicSpline-k4 at N = 1024 (GPU only; skipped without CUDA).

In its own file, named to be collected after the short GPU tests, so that a device call that runs
out of time has their results first.

MuJoCo Warp on CUDA is not run-to-run deterministic (float atomics), so this closed-loop episode is
a draw even with its fixed seed: on an H200 in session 6 it passed once (about 900 steps) and
failed once (most likely at the 3000-step cap), docs/results/h200_session6.
"""

import pytest
import torch

pytestmark = [
    pytest.mark.gpu,
    pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device for the MuJoCo Warp backend"),
]


def test_stairs_with_cubic_k4_at_1024_samples_reaches_the_top():
    from mppi_torch.app import compose_config
    from mppi_torch.episode import run_episodes

    cfg = compose_config(["backend=warp", "task=stairs", "sampler=cubic", "sampler.num_knots=4", "mppi.num_samples=1024",
                          "max_steps=3000"])  # CPU k4 at N = 30 needs 1057 +- 535 steps; bounded to end in one call
    (result,) = run_episodes(cfg, [0])
    assert result.metrics.success, result.metrics
    assert result.trace["qpos"][-1, 2] > 1.5  # on the landing (1.5 m) with the trunk above it
