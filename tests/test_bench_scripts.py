"""The bench scripts run and print parseable JSON on stdout (smoke runs at toy sizes, no timings asserted)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parent.parent / "bench"


def bench_json(script: str, *args: str) -> dict:
    proc = subprocess.run([sys.executable, script, *args], cwd=BENCH, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout)  # stdout holds the JSON alone: no library or Warp log lines


def test_batched_episodes_bench_on_the_cpu_backend():
    result = bench_json("bench_batched_episodes.py", "--backend", "cpu", "--task", "walk_straight", "--seeds", "1",
                        "--max-steps", "2", "--samples", "4")
    assert result["episodes"] == 5 and result["outcome_agrees"] == "5/5"
    assert result["steps_run_batched"] == result["steps_run_sequential"] == 10


def test_streams_bench_on_warps_cpu_device():
    pytest.importorskip("warp")
    pytest.importorskip("mujoco_warp")
    result = bench_json("bench_streams.py", "--batch", "2", "--samples", "2", "--horizon", "3", "--repeats", "1")
    assert set(result["alone_ms"]) == {"walk_straight", "stairs", "big_box"}
    assert all(ms > 0 for ms in result["alone_ms"].values())


def test_samplers_bench_covers_the_paper_methods():
    result = bench_json("bench_samplers.py", "--samples", "4", "--horizon", "12", "--repeats", "2")
    assert [p["method"] for p in result["points"]] == ["Normal", "CubicSpline-k4", "CubicSpline-k8", "Bezier-cp4",
                                                        "LinearInterp-w10", "ZOH-k4"]
    # separate medians of a few repeats: no order between them is asserted (CI once saw sample+update
    # come out below sample alone on a loaded machine), only that both were measured
    assert all(p["sample_update_ms"] > 0 and p["sample_ms"] > 0 for p in result["points"])


def test_samplers_bench_times_every_optimizers_control_step():
    result = bench_json("bench_samplers.py", "--samples", "12", "--horizon", "12", "--repeats", "2",
                        "--optimizers", "mppi,predictive,cem,dial,adaptive_cov")
    assert {(p["optimizer"], p["iterations"]) for p in result["points"]} == {
        ("mppi", 1), ("predictive", 1), ("cem", 1), ("dial", 2), ("adaptive_cov", 1)}
    assert len(result["points"]) == 5 * 6 and all(p["sample_update_ms"] > 0 for p in result["points"])


def test_samplers_bench_without_cuda_says_so():
    if __import__("torch").cuda.is_available():
        pytest.skip("this machine has CUDA")
    proc = subprocess.run([sys.executable, "bench_samplers.py", "--device", "cuda"], cwd=BENCH, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode != 0 and "needs CUDA" in proc.stderr and "Traceback" not in proc.stderr


def test_backends_bench_records_which_engine_versions_ran():
    from importlib.metadata import version

    proc = subprocess.run([sys.executable, "bench_backends.py", "--backends", "cpu", "--task", "walk_straight",
                           "--samples", "4", "--horizon", "6", "--repeats", "1"],
                          cwd=BENCH, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    # one JSON line per point as it finishes, then the whole result (indented) at the end
    point = json.loads(proc.stdout.splitlines()[0])
    result = json.loads(proc.stdout[proc.stdout.index("\n{\n") + 1:])
    assert result["points"] == [point] and point["N"] == 4 and point["H"] == 6 and point["iteration_ms"] > 0
    assert result["mujoco_warp_version"] == version("mujoco-warp") and result["warp_version"] == version("warp-lang")


def test_step_launches_counts_a_real_step_on_warps_cpu_device():
    from importlib.metadata import version

    result = bench_json("step_launches.py", "--task", "walk_straight", "--samples", "2", "--horizon", "3")
    assert result["mujoco_warp_version"] == version("mujoco-warp") and result["nv"] == 18
    # a second Newton iteration launches the iteration's kernels once more, and nothing else
    assert result["per_newton_iteration"] == sum(result["per_iteration_kernels"].values()) >= 1
    assert result["launches_at_2_iterations"] == result["launches_at_1_iteration"] + result["per_newton_iteration"]
    assert result["outside_the_solver"] + 16 * result["per_newton_iteration"] == result["gpu_step_estimate"]


def test_cpu_floor_bench_sets_the_iteration_beside_a_clean_process_rollout_of_the_same_controls():
    result = bench_json("bench_cpu_floor.py", "--samples", "4", "--horizon", "6", "--steps", "2", "--warmup", "1",
                        "--rounds", "1", "--nthread", "2", "--torch-threads", "policy,2")
    policy, two = result["points"]
    assert (policy["torch_threads_used"], two["torch_threads_used"]) == (1, 2)
    assert policy["torch_threads_in_loop"] == [1] and two["torch_threads_in_loop"] == [2]
    for point in (policy, two):
        # the clean process recorded the backend's states bit for bit: the same work was timed
        assert point["same_states"] and point["steps"] == 2 and point["N"] == 4
        assert point["bare_rollout_ms"] > 0 and point["floor_ms"] > point["bare_rollout_ms"] and point["ratio"] > 0
    assert two["same_controls_as_policy"] and two["iteration_over_policy"] > 0
    assert result["mujoco_version"] and result["machine"]["usable_cpus"] >= 1


def test_contact_load_counts_the_rollouts_of_the_closed_loop_and_of_the_fixed_state_iterations():
    result = bench_json("contact_load.py", "--samples", "4", "--horizon", "6", "--episode-steps", "8", "--every", "4",
                        "--iterations", "2")
    assert result["closed_loop"]["iterations_counted"] == 1 and result["closed_loop"]["steps_run"] == 8
    assert set(result["closed_loop"]["plant_over_the_same_horizons"]) == {"foot_contacts", "other_contacts"}
    for source in ("closed_loop", "fixed_state_warm", "fixed_state_reset"):
        counts = result[source]["sampled_rollouts"]
        assert set(counts) == {"foot_contacts", "other_contacts", "solver_iterations"}
        # the robot stands or sits on its feet: some foot is down at every step, and the solver runs
        assert counts["foot_contacts"]["mean"] > 0 and counts["solver_iterations"]["mean"] >= 1
        assert len(counts["foot_contacts"]["by_horizon_quarter"]) == 4


def test_cpu_repeatability_bench_names_the_first_difference_between_kernel_choices(tmp_path):
    result = bench_json("cpu_repeatability.py", "--task", "walk_straight", "--max-steps", "3",
                        "--variants", "native,torch_default", "--out", str(tmp_path), "--reference", str(tmp_path))
    native, default = result["variants"]["native"], result["variants"]["torch_default"]
    assert native["steps_run"] == default["steps_run"] == 3 and default["torch_cpu_capability"] == "DEFAULT"
    assert native["first_difference_from_reference"] is None  # compared with the file it has just written
    # ATEN_CPU_CAPABILITY picks torch's kernels only: a first difference, if any, is in what torch computes
    # (on an AVX2 CPU the softmax's weights), never in numpy's references or before MuJoCo got other controls
    first = default["first_difference_from_native"]
    assert first is None or first["quantity"] not in ("references", "rollout_states", "plant")


def test_first_difference_is_the_earliest_step_then_the_earliest_quantity_of_the_iteration():
    sys.path.insert(0, str(BENCH))
    try:
        from cpu_repeatability import first_difference
    finally:
        sys.path.remove(str(BENCH))
    a = [{"costs": "1", "weights": "2"}, {"costs": "3", "weights": "4"}]
    assert first_difference(a, a) is None
    assert first_difference(a, [a[0], {"costs": "3", "weights": "5"}]) == {"step": 1, "quantity": "weights"}
    assert first_difference(a, [{"costs": "0", "weights": "0"}, a[1]]) == {"step": 0, "quantity": "costs"}
    assert first_difference(a, a[:1]) == {"step": 1, "quantity": "episode length"}
