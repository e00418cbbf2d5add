"""A planner that knows the plant's action delay (mppi.assumed_delay_steps), on a linear toy system."""

from collections import deque

import pytest
import torch

from mppi_torch.mppi import DELAY_SAMPLINGS, SAMPLE_AROUND, MPPIConfig, MPPIController
from mppi_torch.samplers import make_sampler


def controller(delay=0, horizon=20, nominal_mode="trajectory", delay_sampling="horizon", name="cubic", num_knots=4,
               num_samples=64, sample_around="knots", sigma=1.0):
    """CubicSpline-k4 (or `name`) MPPI for one action dimension, sigma 1, actions in [-5, 5]."""
    sampler = make_sampler(name, horizon, [sigma], [-5.0], [5.0], num_knots=num_knots)
    config = MPPIConfig(num_samples=num_samples, temperature=0.1, nominal_mode=nominal_mode, assumed_delay_steps=delay,
                        delay_sampling=delay_sampling, sample_around=sample_around)
    return MPPIController(sampler, config)


def integrator_costs(x0, controls, gain=0.3):
    """x_{t+1} = x_t + gain u_t from x0 (B,), cost sum_t x_t^2 over the horizon: controls (B, N, H, 1) -> (B, N)."""
    x = x0[:, None].expand(controls.shape[:2]).clone()
    cost = torch.zeros_like(x)
    for t in range(controls.shape[2]):
        x = x + gain * controls[:, :, t, 0]
        cost = cost + x**2
    return cost


@pytest.mark.parametrize("sample_around", SAMPLE_AROUND)
@pytest.mark.parametrize("delay_sampling", DELAY_SAMPLINGS)
def test_every_sample_keeps_the_pending_actions_and_the_returned_action_is_the_first_one_not_sent(delay_sampling,
                                                                                                  sample_around):
    d = 3
    ctrl = controller(delay=d, delay_sampling=delay_sampling, sample_around=sample_around)
    start = torch.linspace(-1.0, 1.0, 20, dtype=torch.float64).reshape(1, 20, 1).expand(2, 20, 1)
    ctrl.reset(start, batch_size=2)
    generator = torch.Generator().manual_seed(0)
    for _ in range(5):
        pending = ctrl.nominal_trajectory()[:, :d].clone()
        batch = ctrl.sample(generator)
        torch.testing.assert_close(batch.controls[:, :, :d], pending[:, None].expand(-1, 64, -1, -1))
        assert batch.controls[:, :, d:].std(dim=1).min() > 0  # the rest is still sampled
        action = ctrl.update(batch, torch.rand(2, 64, generator=generator, dtype=torch.float64))
        # one step later the queue has moved on by one: the old pending tail, then the action just sent
        torch.testing.assert_close(ctrl.nominal_trajectory()[:, : d - 1], pending[:, 1:])
        torch.testing.assert_close(ctrl.nominal_trajectory()[:, d - 1], action)


def closed_loop_cost(delay_planned: int, plant_delay: int, steps: int = 40, seed: int = 0, delay_sampling="horizon") -> float:
    """Drive the integrator from x = 1 to 0 through a plant that applies each action `plant_delay` steps late."""
    ctrl = controller(delay=delay_planned, delay_sampling=delay_sampling)
    ctrl.reset(torch.zeros(1, dtype=torch.float64), batch_size=1)
    generator = torch.Generator().manual_seed(seed)
    queue = deque([torch.zeros(1, 1, dtype=torch.float64)] * plant_delay)  # what the plant still has to apply
    x, total = torch.ones(1, dtype=torch.float64), 0.0
    for _ in range(steps):
        batch = ctrl.sample(generator)
        queue.append(ctrl.update(batch, integrator_costs(x, batch.controls)))
        x = x + 0.3 * queue.popleft()[:, 0]
        total += float(x[0] ** 2)
    return total


@pytest.mark.parametrize("delay_sampling", DELAY_SAMPLINGS)
def test_planning_around_the_delay_regulates_a_delayed_integrator_better_than_ignoring_it(delay_sampling):
    plant_delay, seeds = 6, range(5)
    ignoring = [closed_loop_cost(0, plant_delay, seed=s) for s in seeds]
    planning = [closed_loop_cost(plant_delay, plant_delay, seed=s, delay_sampling=delay_sampling) for s in seeds]
    undelayed = [closed_loop_cost(0, 0, seed=s) for s in seeds]
    # the planner that ignores the delay keeps pushing until the first action lands, and overshoots
    assert max(planning) < min(ignoring), (planning, ignoring)
    assert sum(planning) < 0.5 * sum(ignoring), (planning, ignoring)
    # the d steps in which nothing it chooses can act still cost it against an undelayed plant
    assert sum(planning) > sum(undelayed)


@pytest.mark.parametrize("delay_sampling", DELAY_SAMPLINGS)
def test_bezier_sends_the_nominal_step_d_around_the_nominal_and_a_blend_of_its_points_around_its_knots(delay_sampling):
    # a noiseless update with a parabola for nominal: around its knots the plan is re-read through the
    # Bernstein curve through points of the parabola, which at an inner step such as d is not the
    # parabola (it reproduces only straight lines from their points); around the nominal it is
    d, horizon = 8, 20
    parabola = torch.linspace(0.0, 1.9, horizon, dtype=torch.float64).pow(2).reshape(1, horizon, 1)
    sent = {}
    for sample_around in SAMPLE_AROUND:
        ctrl = controller(delay=d, horizon=horizon, delay_sampling=delay_sampling, name="bezier", num_samples=4,
                          sample_around=sample_around, sigma=0.0)
        ctrl.reset(parabola, batch_size=1)
        sent[sample_around] = float(ctrl.update(ctrl.sample(torch.Generator().manual_seed(0)), torch.zeros(1, 4))[0, 0])
    assert sent["nominal"] == pytest.approx(float(parabola[0, d, 0]))
    window = horizon - (d - 1 if delay_sampling == "after_sent" else 0)  # where the curve starts and how long it runs
    step = d - (horizon - window)
    t = step / (window - 1)
    knots = [float(parabola[0, horizon - window + round(i * (window - 1) / 3), 0]) for i in range(4)]
    bernstein = [(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t**2 * (1 - t), t**3]
    assert sent["knots"] == pytest.approx(sum(b * k for b, k in zip(bernstein, knots)))
    assert sent["knots"] != pytest.approx(sent["nominal"], abs=1e-3)


@pytest.mark.parametrize("name,num_knots", [("cubic", 4), ("bezier", 4), ("linear", 5), ("normal", None)])
def test_after_sent_samples_continue_from_the_last_action_sent_where_horizon_samples_jump(name, num_knots):
    d, horizon, samples = 5, 20, 4096
    start = torch.zeros(1, horizon, 1, dtype=torch.float64)
    jumps = {}
    for delay_sampling in DELAY_SAMPLINGS:
        ctrl = controller(delay=d, horizon=horizon, delay_sampling=delay_sampling, name=name, num_knots=num_knots,
                          num_samples=samples)
        ctrl.reset(start, batch_size=1)
        controls = ctrl.sample(torch.Generator().manual_seed(1)).controls
        jumps[delay_sampling] = float((controls[..., d, 0] - controls[..., d - 1, 0]).abs().mean())
        free = controls[..., d:, 0].std(dim=1)
        assert free.min() > 0.02, free  # every step after the sent ones is still explored
    if name == "normal":  # a knot per step: a free step's noise is its own either way
        assert jumps["after_sent"] == pytest.approx(jumps["horizon"], rel=0.1), jumps
    else:  # the held knot at step d-1 leaves step d a fraction of a knot's noise (cubic the most, its
        # not-a-knot spline reaching across knots: 0.45 against 0.83 here; linear 0.20 against 0.79)
        assert jumps["after_sent"] < 0.6 * jumps["horizon"], jumps


def test_after_sent_draws_its_knots_over_the_steps_from_the_last_action_sent_on():
    ctrl = controller(delay=5, horizon=20, delay_sampling="after_sent")
    window = ctrl.window_sampler
    assert (type(window), window.horizon, window.num_knots, window.hold_first_knot) == (type(ctrl.sampler), 16, 4, True)
    assert ctrl.noise_sampler is window
    assert controller(delay=5, horizon=20).window_sampler is None  # 'horizon': the sampler itself draws


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"delay": 20}, r"assumed_delay_steps=20 must be below the horizon H=20"),
        ({"delay": 2, "delay_sampling": "after"}, r"delay_sampling='after'; valid: \['horizon', 'after_sent'\]"),
        ({"delay": 18, "delay_sampling": "after_sent"},
         r"delay_sampling='after_sent' with assumed_delay_steps=18 leaves the 3 steps .* CubicSpline-k4's knots"),
        ({"delay": -1}, r"assumed_delay_steps=-1 must be an integer >= 0"),
        ({"delay": 2, "nominal_mode": "knots"}, r"assumed_delay_steps=2 needs nominal_mode='trajectory', got 'knots'"),
    ],
)
def test_bad_delays_are_rejected_with_the_value(kwargs, match):
    with pytest.raises(ValueError, match=match):
        controller(**kwargs)


def test_after_sent_names_the_setting_when_the_window_is_too_short_for_the_knots():
    cubic = make_sampler("cubic", 10, [1.0], [-5.0], [5.0], num_knots=8)
    with pytest.raises(ValueError, match=r"delay_sampling='after_sent' with assumed_delay_steps=5 leaves the 6 steps .* num_knots K"):
        MPPIController(cubic, MPPIConfig(assumed_delay_steps=5, delay_sampling="after_sent"))