"""The long GPU episode: stairs with CubicSpline-k4 at N = 1024 (GPU only; skipped without CUDA).

In its own file, named to be collected after the short GPU tests, so that a GPU test run cut short
by a time limit has their results first.

MuJoCo Warp on CUDA is not run-to-run deterministic (float atomics), so this closed-loop episode is
a draw even with its fixed seed. It runs to the paper's 4000-step cap: the episode's failures at a
shorter cap were time-outs on the upper flights, not falls, so a failure here means the controller
did not reach the top in the paper's time.
"""

import pytest
import torch

pytestmark = [
    pytest.mark.gpu,
    pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device for the MuJoCo Warp backend"),
]


def test_stairs_with_cubic_k4_at_1024_samples_reaches_the_top():
    from mppi_torch.compose import compose_config
    from mppi_torch.episode import run_episodes

    cfg = compose_config(["backend=warp", "task=stairs", "sampler=cubic", "sampler.num_knots=4", "mppi.num_samples=1024",
                          "max_steps=4000"])  # the paper's cap; at most about 300 s at 70 ms per iteration
    (result,) = run_episodes(cfg, [0])
    assert result.metrics.success, result.metrics
    assert result.trace["qpos"][-1, 2] > 1.5  # on the landing (1.5 m) with the trunk above it
