import subprocess
import sys

import numpy as np
import pytest
import torch

from mppi_torch.compose import compose_config
from mppi_torch.episode import run_episodes
from mppi_torch.labels import sampler_label
from mppi_torch.samplers import make_sampler
from mppi_torch.samplers.zoh import ZOHSampler

SIGMA, LOW, HIGH = [0.1] * 3, [-10.0] * 3, [10.0] * 3


def test_zoh_holds_each_knot_over_its_segment():
    sampler = ZOHSampler(horizon=10, num_knots=4, sigma=SIGMA, u_min=LOW, u_max=HIGH)
    assert sampler.knot_index.tolist() == [0, 2, 5, 7]
    knots = torch.arange(4, dtype=torch.float64).reshape(1, 4, 1).expand(1, 4, 3)
    held = sampler.interpolate(knots)[0, :, 0].tolist()
    assert held == [0, 0, 1, 1, 1, 2, 2, 3, 3, 3]
    # the basis reproduces a trajectory held at its knots, so reading the knots back is exact
    torch.testing.assert_close(sampler.knots_of(sampler.interpolate(knots)), knots)


def test_zoh_is_built_by_name_and_noise_is_constant_within_a_segment():
    sampler = make_sampler("zoh", 40, SIGMA, LOW, HIGH, num_knots=4)
    batch = sampler.sample(torch.zeros(2, 4, 3, dtype=torch.float64), 8, torch.Generator().manual_seed(0))
    steps = batch.controls[..., 0]  # (B, N, H)
    for start in range(0, 40, 10):
        segment = steps[..., start:start + 10]
        torch.testing.assert_close(segment, segment[..., :1].expand_as(segment))
    assert sampler.label == "ZOH-k4"
    np.testing.assert_allclose(sampler.basis.sum(dim=1).numpy(), 1.0)  # one knot per step


@pytest.mark.parametrize("bad", [1, 41])
def test_zoh_refuses_a_knot_count_outside_2_to_h(bad):
    with pytest.raises(ValueError, match=f"num_knots K must be an integer with 2 <= K <= H=40, got {bad}"):
        make_sampler("zoh", 40, SIGMA, LOW, HIGH, num_knots=bad)


def test_sampler_zoh_runs_from_the_command_line_config():
    cfg = compose_config(["sampler=zoh", "sampler.num_knots=5", "max_steps=3", "mppi.num_samples=4", "progress=false"])
    assert sampler_label(cfg.sampler) == "ZOH-k5"
    result = run_episodes(cfg, [0])[0]
    assert result.metrics.steps_run == 3 and np.all(np.isfinite(result.trace["ctrl"]))


def test_zoh_is_known_by_name_in_a_fresh_interpreter():
    # built-in names do not wait for their module to be imported by someone else
    code = ("from mppi_torch.samplers import make_sampler; "
            "print(make_sampler('zoh', 40, [0.1], [-1.0], [1.0], num_knots=4).label)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "ZOH-k4"


def test_an_unknown_name_lists_the_built_ins_and_says_how_a_plugin_is_named():
    with pytest.raises(ValueError) as err:
        make_sampler("no_such_sampler", 40, SIGMA, LOW, HIGH, num_knots=4)
    message = str(err.value)
    assert message.startswith("unknown sampler 'no_such_sampler'; choose one of [")
    # other tests in the same pytest process may have registered samplers of their own: the built-ins are there
    assert all(f"'{name}'" in message for name in ("bezier", "cubic", "linear", "normal", "zoh"))
    assert message.endswith("or name a plug-in by its class path (their_pkg.module.StepSampler)")
