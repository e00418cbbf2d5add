"""The torch thread policy: which count each backend's episodes run with, set for the loop and
restored after it, and that the count changes no bit of a real CPU episode."""

import numpy as np
import torch

from mppi_torch.compose import compose_config
from mppi_torch.episode import run_episodes
from mppi_torch.sim.threads import torch_intraop_threads, torch_threads_for


def test_the_policy_gives_the_cpu_backend_one_torch_thread_and_leaves_the_gpu_backends_pool():
    assert torch_threads_for("cpu", None) == 1
    assert torch_threads_for("warp", None) is None
    assert torch_threads_for("cpu", 0) is None  # 0: the process's own setting
    assert torch_threads_for("warp", 3) == 3


def test_the_count_holds_inside_the_block_and_is_restored_after_it():
    before = torch.get_num_threads()
    with torch_intraop_threads(1):
        assert torch.get_num_threads() == 1
    assert torch.get_num_threads() == before
    with torch_intraop_threads(None):
        assert torch.get_num_threads() == before


def test_an_episode_runs_at_the_policys_count_and_restores_the_callers():
    cfg = compose_config(["max_steps=3", "mppi.num_samples=4", "mppi.horizon=6", "sampler.num_knots=3", "backend.nthread=2"])
    seen = []
    with torch_intraop_threads(2):
        run_episodes(cfg, [0], progress=lambda step, active: seen.append(torch.get_num_threads()))
        assert torch.get_num_threads() == 2
    assert seen == [1, 1, 1]


def test_the_torch_thread_count_changes_no_bit_of_an_episode():
    # N = 256: the sampler's, the cost's and the update's tensors are large enough (N*H*m =
    # 122880 elements) for torch to split them over its threads
    base = ["max_steps=3", "mppi.num_samples=256", "mppi.horizon=40", "backend.nthread=2"]
    traces = [run_episodes(compose_config(base + [f"backend.torch_threads={n}"]), [0])[0].trace for n in (1, 2)]
    for key in ("qpos", "qvel", "ctrl", "actuator_force"):
        assert np.array_equal(traces[0][key], traces[1][key]), key
