"""The closed loop that pays for planning time: latency models, what the plant executes while a plan
is computed, and that a latency of 0 is the world that waits."""

import json

import numpy as np
import pytest
import torch

from mppi_torch.compose import compose_config
from mppi_torch.config import ConfigError
from mppi_torch.episode import run_episodes
from mppi_torch.realtime import Latency, RealtimeLoop, bench_latency_ms, latency_steps
from mppi_torch.rows import result_row

from conftest import killed_then_resumed

FAST = ["max_steps=24", "mppi.num_samples=8", "mppi.horizon=12", "backend.nthread=1"]


def _bench(tmp_path, points, **machine):
    path = tmp_path / "bench.json"
    path.write_text(json.dumps({"bench": "backends", **machine, "points": points}, indent=1))
    return path


def test_latency_rounds_up_to_whole_control_periods():
    assert [latency_steps(ms, 0.01) for ms in (0.0, 7.5, 10.0, 10.1, 44.0, 69.2)] == [0, 1, 1, 2, 5, 7]


def test_bench_latency_is_the_benchs_point_or_interpolated_in_log_n(tmp_path):
    points = [{"backend": "warp", "task": "stairs", "planner": "task", "variant": "default", "N": n, "iteration_ms": ms}
              for n, ms in ((30, 44.0), (1024, 69.2), (4096, 119.3))]
    path = _bench(tmp_path, points, gpu="NVIDIA H100 80GB HBM3")
    assert bench_latency_ms(path, "warp", "stairs", "task", 1024) == 69.2
    mid = bench_latency_ms(path, "warp", "stairs", "task", 2048)
    assert mid == pytest.approx(np.exp((np.log(69.2) + np.log(119.3)) / 2))
    with pytest.raises(ValueError, match=r"N=8 lies outside the N \[30, 1024, 4096\]"):
        bench_latency_ms(path, "warp", "stairs", "task", 8)
    with pytest.raises(ValueError, match=r"times no cpu iteration of task 'stairs' with planner 'task'"):
        bench_latency_ms(path, "cpu", "stairs", "task", 30)


def test_the_loop_executes_the_landed_plan_in_its_own_time_and_plans_when_one_lands():
    B, H, m, L = 1, 8, 1, 3
    initial = torch.full((B, H, m), -1.0)
    loop = RealtimeLoop(Latency("fixed", L, float("nan"), "3 steps"), "predicted", 0.01, initial)
    starts, pinned, shifts = [], [], []

    def plan(sent):  # plan k's trajectory holds 100 k + its step index
        k = len(starts)
        starts.append(step)
        pinned.append(sent)
        return 100.0 * k + torch.arange(H, dtype=torch.float32).reshape(1, H, 1), 1.0

    actions = []
    for step in range(12):
        action, ms = loop.action(step, plan, shifts.append)
        actions.append(float(action))
    assert starts == [0, 3, 6, 9] and pinned == [3, 3, 3, 3] and shifts == [3, 3, 3, 3]
    # until plan 0 lands at step 3 the plant executes the initial nominal; then plan k from its step 3 on
    assert actions == [-1.0, -1.0, -1.0, 3.0, 4.0, 5.0, 103.0, 104.0, 105.0, 203.0, 204.0, 205.0]


def test_a_latency_of_zero_steps_is_the_world_that_waits_step_for_step():
    off = run_episodes(compose_config(FAST), [0])[0]
    zero = run_episodes(compose_config(FAST + ["realtime.latency=fixed", "realtime.steps=0"]), [0])[0]
    for name in ("qpos", "ctrl", "actuator_force"):
        np.testing.assert_array_equal(off.trace[name], zero.trace[name], err_msg=name)
    assert zero.trace["planned"].all() and off.trace["planned"].all()


def test_a_fixed_latency_plans_every_l_steps_and_repeats_exactly(tmp_path):
    cfg = compose_config(FAST + ["realtime.latency=fixed", "realtime.steps=4"])
    first, again = run_episodes(cfg, [0])[0], run_episodes(cfg, [0])[0]
    np.testing.assert_array_equal(first.trace["qpos"], again.trace["qpos"])
    assert np.flatnonzero(first.trace["planned"]).tolist() == [0, 4, 8, 12, 16, 20]
    assert first.metrics.ms_per_iter_mean == pytest.approx(first.trace["iter_ms"][[4, 8, 12, 16, 20]].mean())
    # the first four steps hold the initial nominal's first steps: the first plan has not landed
    start = compose_config(FAST + ["realtime.latency=fixed", "realtime.steps=4", "realtime.plan_from=start"])
    naive = run_episodes(start, [0])[0]
    np.testing.assert_array_equal(naive.trace["ctrl"][:4], first.trace["ctrl"][:4])
    assert not np.array_equal(naive.trace["ctrl"][4:], first.trace["ctrl"][4:])  # pinned or not changes the plan
    row = result_row(cfg, cfg.sampler, 0, 1, latency=first.latency)
    assert (row["method"], row["realtime"], row["latency_steps"], row["latency_source"]) == (
        "CubicSpline-k4 (realtime=4 steps)", "fixed", 4, "4 steps")
    # planning from the start state is another planner: its episodes never pool with the pinned ones
    assert result_row(start, start.sampler, 0, 1, latency=naive.latency)["method"] == (
        "CubicSpline-k4 (realtime=4 steps, plan_from=start)")


def test_a_bench_latency_is_the_runs_task_planner_and_n_on_the_benchs_machine(tmp_path):
    points = [{"backend": "warp", "task": "walk_straight", "planner": "task", "variant": "default", "N": n, "iteration_ms": ms}
              for n, ms in ((4, 31.0), (16, 33.0))]
    path = _bench(tmp_path, points, gpu="NVIDIA H100 80GB HBM3")
    cfg = compose_config(FAST + ["realtime.latency=bench", f"realtime.bench={path}", "realtime.bench_backend=warp",
                                 "realtime.machine=h100"])
    (result,) = run_episodes(cfg, [0])
    expected = np.exp(np.log(31.0) + (np.log(8) - np.log(4)) / (np.log(16) - np.log(4)) * (np.log(33.0) - np.log(31.0)))
    assert result.latency.steps == 4 and result.latency.ms == pytest.approx(expected)
    assert np.flatnonzero(result.trace["planned"]).tolist() == [0, 4, 8, 12, 16, 20]
    row = result_row(cfg, cfg.sampler, 0, 1, latency=result.latency)
    assert row["method"] == "CubicSpline-k4 (realtime=h100)" and row["latency_ms"] == pytest.approx(expected)
    unnamed = compose_config(FAST + ["realtime.latency=bench", f"realtime.bench={path}", "realtime.bench_backend=warp"])
    assert result_row(unnamed, unnamed.sampler, 0, 1)["latency_source"] == "NVIDIA H100 80GB HBM3"


def test_a_bench_latency_charges_each_sequential_round(tmp_path):
    """DIAL plans 2 rounds of N / 2 a control step: twice the bench's N / 2 point, not its N point."""
    from mppi_torch.episode import run_latency

    points = [{"backend": "cpu", "task": "walk_straight", "planner": "task", "variant": "default", "N": n, "iteration_ms": ms}
              for n, ms in ((8, 14.0), (16, 18.0))]
    path = _bench(tmp_path, points, cpu="a test CPU")
    bench = ["realtime.latency=bench", f"realtime.bench={path}", "mppi.num_samples=16"]
    assert run_latency(compose_config(bench)).ms == pytest.approx(18.0)
    dial = run_latency(compose_config(bench + ["optimizer=dial"]))
    assert dial.ms == pytest.approx(2 * 14.0) and dial.steps == 3
    with pytest.raises(ConfigError, match=r"batch_optimizers would share it"):
        compose_config(bench + ["+batch_optimizers=[{_target_:mppi_torch.optimizers.CEM}]"])


def test_a_measured_latency_comes_from_each_plans_wall_time():
    cfg = compose_config(FAST + ["realtime.latency=measured"])
    (result,) = run_episodes(cfg, [0])
    planned = np.flatnonzero(result.trace["planned"])
    assert planned[0] == 0 and len(planned) >= 2
    assert result.latency.model == "measured" and result.latency.steps >= 1 and result.latency.ms > 0
    gaps = np.diff(planned)  # each plan starts when the last lands: its ms rounded up to control periods
    ms = result.trace["iter_ms"][planned[1:-1]]
    assert gaps[1:].tolist() == [max(1, latency_steps(v, 0.01)) for v in ms]


def test_a_killed_latency_charged_episode_resumes_bit_for_bit(tmp_path):
    cfg = compose_config(FAST + ["realtime.latency=fixed", "realtime.steps=3"])
    uninterrupted = run_episodes(cfg, [0, 1])
    resumed, saved = killed_then_resumed(cfg, [0, 1], 10, tmp_path / "checkpoint.pt")
    assert saved["step"] == 10 and saved["realtime"]["next_plan"] == 12  # the plan started at 9 lands at 12
    for r, u in zip(resumed, uninterrupted):
        np.testing.assert_array_equal(r.trace["qpos"], u.trace["qpos"])
        np.testing.assert_array_equal(r.trace["planned"], u.trace["planned"])


@pytest.mark.parametrize("overrides,needle", [
    (["realtime.latency=late"], "realtime.latency='late'; valid: ['off', 'fixed', 'bench', 'measured']"),
    (["realtime.latency=bench"], "realtime.latency=bench needs realtime.bench=PATH"),
    (["realtime.latency=fixed", "realtime.steps=-1"], "realtime.steps=-1 must be >= 0"),
    (["realtime.latency=fixed", "realtime.steps=1", "mppi.assumed_delay_steps=2"], "mppi.assumed_delay_steps=2 must be 0"),
    (["realtime.latency=fixed", "realtime.steps=1", "planner=dt20"], "needs the planner to step at the control period"),
    (["realtime.latency=fixed", "realtime.steps=1", "mppi.nominal_mode=knots"], "needs mppi.nominal_mode='trajectory'"),
    (["realtime.latency=bench", "realtime.bench=/nowhere/bench.json"], "realtime.bench: bench timing file"),
    (["realtime.plan_from=later"], "realtime.plan_from='later'; valid: ['predicted', 'start']"),
])
def test_bad_realtime_settings_are_one_line_config_errors(overrides, needle):
    with pytest.raises(ConfigError) as err:
        compose_config(overrides)
    assert needle in str(err.value) and "\n" not in str(err.value)


def test_a_fixed_latency_of_0_is_off_with_the_same_rows_and_label():
    """Not acting while a plan is in flight is a latency of 0: `fixed` with 0 steps is `off`, one loop."""
    from mppi_torch.compose import compose_config
    from mppi_torch.episode import run_episodes
    from mppi_torch.rows import result_row

    short = ["max_steps=12", "mppi.num_samples=8", "mppi.horizon=12", "sampler.num_knots=3", "backend.nthread=1"]
    rows = []
    for latency in ([], ["realtime.latency=fixed", "realtime.steps=0"]):
        cfg = compose_config(short + latency)
        (result,) = run_episodes(cfg, [0])
        row = {**result_row(cfg, result.sampler, result.seed, 1, "", result.optimizer, result.latency),
               **result.metrics.as_dict()}
        rows.append({k: v for k, v in row.items() if not k.startswith("ms_per_iter")})
    assert rows[0] == rows[1] and rows[0]["realtime"] == "off" and rows[0]["method"] == "CubicSpline-k3"
