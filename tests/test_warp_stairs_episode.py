"""Stairs at N = 1024 on MuJoCo Warp: the approach to the first riser (GPU only; skipped without CUDA).

In its own file, named to be collected after the short GPU tests, so that a GPU test run cut short
by a time limit has their results first.

MuJoCo Warp on CUDA is not run-to-run deterministic (float atomics), and a closed-loop episode turns a
last-bit difference into another episode: whether one seed reaches the landing is a draw (seed 0 has
both succeeded and timed out at the paper's cap on H100s). So this test asserts what holds for every
draw, on every card, at a few hundred steps: the large batch (2 episodes x 1024 samples in one lockstep
call) runs without divergence, its rows and traces hold finite numbers, and CubicSpline-k4 walks the
flat approach to the stairs: the tracker passes the waypoint at the foot of the stairs (within 0.2 m of
(0.8, 0, 0.27)). On the CPU backend at the paper's N = 30 (seed 0) it does so at control step 112 and
reaches the landing at step 698; the cap of 400 steps leaves the approach 3.5 times that, and stops the
episode before the upper flights, where a draw decides it.
"""

import math

import numpy as np
import pytest
import torch

pytestmark = [
    pytest.mark.gpu,
    pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device for the MuJoCo Warp backend"),
]

APPROACH_CAP = 400  # control steps: 3.5 x the approach measured on the CPU backend, see the module docstring
APPROACH_WAYPOINT = 2  # stairs.yaml: the goal after (0.8, 0, 0.27), the waypoint at the foot of the stairs


def test_stairs_with_cubic_k4_at_1024_samples_walks_the_approach_without_divergence():
    from mppi_torch.compose import compose_config
    from mppi_torch.episode import run_episodes

    cfg = compose_config(["backend=warp", "task=stairs", "sampler=cubic", "sampler.num_knots=4", "mppi.num_samples=1024",
                          f"max_steps={APPROACH_CAP}"])  # about 30 s at 70 ms per iteration
    results = run_episodes(cfg, [0, 1])
    for result in results:
        metrics = result.metrics
        assert metrics.failure_reason not in ("diverged", "fell", "error"), metrics
        assert all(math.isfinite(v) for v in metrics.as_dict().values() if isinstance(v, float)), metrics
        for name in ("qpos", "qvel", "ctrl", "actuator_force"):
            assert np.isfinite(result.trace[name]).all(), name
        assert result.trace["goal_index"].max() >= APPROACH_WAYPOINT, metrics  # walked to the first riser
