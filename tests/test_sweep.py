"""Real Hydra multiruns on the CPU backend: rows per run, resume after a kill, crash rows."""

import json
import os
import re
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest
from conftest import SIGMA_X2, assert_one_line_cli_error

from mppi_torch.analysis import load_runs, summarize
from mppi_torch.rows import DIRNAME_EXCLUDED_KEYS, variant_label

TINY = ["max_steps=8", "mppi.num_samples=4", "mppi.horizon=10", "backend.nthread=1", "progress=false", "save_trace=false"]


def mppi_run(*args, cwd, timeout=600):
    return subprocess.run(
        [sys.executable, "-m", "mppi_torch.app", *args], cwd=cwd, capture_output=True, text=True, timeout=timeout
    )


def results(sweep: Path) -> dict[str, list]:
    return {p.parent.name: json.loads(p.read_text()) for p in sweep.glob("*/results.json")}


def test_multirun_writes_one_row_per_episode_in_override_named_dirs(tmp_path):
    sweep = tmp_path / "sweep"
    proc = mppi_run("-m", "sampler=normal,cubic", "seed=0,1", *TINY, f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    found = results(sweep)
    # named from the overrides that change the computation (progress, save_trace, backend.nthread left out)
    assert sorted(found) == [
        f"max_steps=8,mppi.horizon=10,mppi.num_samples=4,sampler={s},seed={seed}"
        for s in ("cubic", "normal") for seed in (0, 1)
    ]
    rows = [row for rows in found.values() for row in rows]
    assert sorted((r["method"], r["seed"]) for r in rows) == [
        ("CubicSpline-k4", 0), ("CubicSpline-k4", 1), ("Normal", 0), ("Normal", 1)
    ]
    assert all(r["steps_run"] == 8 for r in rows)


def test_the_longest_job_dirname_is_the_one_hydra_would_make():
    from mppi_torch.experiments import experiment_jobs, longest_job_dirname

    # the names of the multirun test above, the longest value of each key, excluded keys left out
    assert longest_job_dirname(["-m", "sampler=normal,cubic", "seed=0,12", *TINY]) == \
        "max_steps=8,mppi.horizon=10,mppi.num_samples=4,sampler=normal,seed=12"
    assert longest_job_dirname(["seed=0,1", "hydra.sweep.subdir=run_seed${seed}"]) == ""
    # a sweep only Hydra can expand is counted as written, not refused
    assert longest_job_dirname(["task=glob(*)", "seed=1"]) == "seed=1,task=glob(*)"
    names = [path.name for _, path in experiment_jobs("robustness", ["seed=0,1"])]
    assert longest_job_dirname(["experiment=robustness", "seed=0,1"]) == max(names, key=len)


def test_a_sweep_with_one_invalid_job_is_refused_before_any_job_runs(tmp_path):
    # the bad cell sorts last: without the check the first job would run and the sweep stop at the second
    sweep = tmp_path / "sweep"
    proc = mppi_run("-m", "sampler=cubic", "sampler.num_knots=4,12", *TINY, f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert_one_line_cli_error(proc, "mppi-run: invalid configuration: 1 of the sweep's 2 jobs are invalid",
                              "sampler.num_knots=12 max_steps=8 mppi.num_samples=4 mppi.horizon=10")
    assert "K=12 must satisfy 2 <= K <= H=10" in proc.stderr
    assert not sweep.exists()


@pytest.mark.skipif(__import__("torch").cuda.is_available(), reason="needs a machine without CUDA")
def test_a_gpu_sweep_on_a_machine_without_one_is_refused_before_any_job_runs(tmp_path):
    sweep = tmp_path / "sweep"
    proc = mppi_run("-m", "backend=warp", "seed=0,1", *TINY, f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert_one_line_cli_error(proc, "mppi-run: invalid configuration: 2 of the sweep's 2 jobs are invalid",
                              "backend.device='cuda' but this machine has no CUDA device")
    assert not sweep.exists()  # no job started, so no .hydra-only directory either
    planned = mppi_run("-m", "backend=warp", "seed=0,1", *TINY, f"hydra.sweep.dir={sweep}", "--plan", cwd=tmp_path)
    assert planned.returncode == 0 and planned.stdout.strip().endswith("2 to run"), planned.stderr


def test_plan_lists_each_jobs_state_without_running_any(tmp_path):
    sweep = tmp_path / "sweep"
    proc = mppi_run("-m", "sampler=cubic", "seed=0,1", *TINY, f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    name = "max_steps=8,mppi.horizon=10,mppi.num_samples=4,sampler=cubic,seed={}"
    (sweep / name.format(2)).mkdir()
    (sweep / name.format(2) / "results.json").write_text(json.dumps([{"failure_reason": "error", "error": "boom"}]))
    (sweep / name.format(3)).mkdir()
    (sweep / name.format(3) / "checkpoint.pt").write_bytes(b"")  # a run killed in flight
    before = sorted(p.name for p in sweep.iterdir())
    proc = mppi_run("-m", "sampler=cubic", "seed=0,1,2,3,4", *TINY, f"hydra.sweep.dir={sweep}", "--plan", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert [line.split("  ")[0].strip() for line in lines[:5]] == ["finished", "finished", "crashed", "in flight", "to run"]
    assert lines[4].endswith(str(sweep / name.format(4)))
    assert lines[-1] == f"5 jobs in {sweep}: 2 finished, 1 crashed, 1 in flight, 1 to run"
    assert sorted(p.name for p in sweep.iterdir()) == before  # nothing ran, nothing was written
    proc = mppi_run("-m", "sampler=cubic", "seed=0,1", *TINY, f"hydra.sweep.dir={sweep}", "resume=false", "--plan", cwd=tmp_path)
    assert proc.stdout.strip().splitlines()[-1] == f"2 jobs in {sweep}: 2 to run"
    assert_one_line_cli_error(mppi_run("seed=0", "--plan", cwd=tmp_path), "mppi-run: invalid configuration: --plan", "give it with -m")


def test_a_sweep_whose_run_dirs_would_be_named_too_long_is_refused_before_it_starts(tmp_path):
    sweep = tmp_path / "sweep"
    long = ["-m", "task=stairs", "seed=0,1", "disturbance.action_delay_steps=4", "mppi.assumed_delay_steps=4",
            "method=bezier_cp4", "mppi.sample_around=nominal", *SIGMA_X2, *TINY, f"hydra.sweep.dir={sweep}"]
    proc = mppi_run(*long, cwd=tmp_path)
    assert_one_line_cli_error(proc, "mppi-run: invalid configuration:", "over the 255 a file name may have here")
    assert re.search(r"would be named by its overrides in 3\d\d bytes", proc.stderr)
    assert "hydra.sweep.subdir=NAME_seed${seed}" in proc.stderr
    assert not sweep.exists()
    # the way out the message names: directories named by hand, still one per seed (and resumable)
    proc = mppi_run(*long, "hydra.sweep.subdir=sigma_x2_seed${seed}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert sorted(results(sweep)) == ["sigma_x2_seed0", "sigma_x2_seed1"]


def test_a_setting_no_column_records_goes_into_the_method_so_its_runs_stay_apart(tmp_path):
    sweep = tmp_path / "sweep"
    proc = mppi_run("-m", "task.noise_sigma.walk=[0.06,0.1,0.1],[0.1,0.1,0.1]", *TINY, f"hydra.sweep.dir={sweep}",
                    cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "repeated episode(s) counted once"
        df = load_runs(sweep)
    assert sorted(df["method"]) == [
        "CubicSpline-k4 [task.noise_sigma.walk=[0.06,0.1,0.1]]", "CubicSpline-k4 [task.noise_sigma.walk=[0.1,0.1,0.1]]"
    ]
    assert sorted(df["variant"]) == ["task.noise_sigma.walk=[0.06,0.1,0.1]", "task.noise_sigma.walk=[0.1,0.1,0.1]"]
    assert len(summarize(df)) == 2
    from mppi_torch.analysis import write_report

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # long names are wrapped: constrained layout does not give up
        assert write_report(sweep)["tables"].read_text().count("CubicSpline-k4 [task.noise_sigma.walk=") == 2


def test_a_variant_is_shown_one_override_per_line():
    from mppi_torch.analysis.plots import shown_method

    assert shown_method("Bezier-cp4") == "Bezier-cp4"
    assert shown_method("Linear-w10 [a.b=[1,2],c=3]") == "Linear-w10\n[a.b=[1,2],\nc=3]"


def test_variant_label_keeps_only_what_no_column_records():
    overrides = ["task=stairs", "method=linear_w10", "seed=3", "mppi.num_samples=64", "progress=false",
                 "disturbance.push_impulse=8", "+task.cost.torque=0.01", "sampler.params.boundary=natural",
                 "hydra.sweep.dir=/tmp/x", "hydra/launcher=joblib", "my_key=1"]
    expected = "sampler.params.boundary=natural,task.cost.torque=0.01"
    assert variant_label(overrides, ignore=["my_key", *DIRNAME_EXCLUDED_KEYS]) == expected
    assert variant_label(["task=walk_straight", "seed=0"]) == ""


def test_packed_job_gives_one_row_per_episode(tmp_path):
    out = tmp_path / "packed"
    proc = mppi_run(
        *TINY, "num_episodes=2", "batch_samplers=[{_target_: mppi_torch.samplers.NormalSampler, num_knots: null}, {_target_: mppi_torch.samplers.LinearInterpSampler, num_knots: 4}]",
        f"output_dir={out}", f"hydra.run.dir={tmp_path / 'h'}", cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    rows = json.loads((out / "results.json").read_text())
    assert sorted((r["method"], r["seed"], r["batch_size"]) for r in rows) == [
        ("LinearInterp-w4", 0, 4), ("LinearInterp-w4", 1, 4), ("Normal", 0, 4), ("Normal", 1, 4)
    ]
    from importlib.metadata import version

    assert {(r["mujoco_version"], r["torch_version"]) for r in rows} == {(version("mujoco"), version("torch"))}


def test_killed_sweep_resumes_and_loses_nothing(tmp_path):
    sweep = tmp_path / "sweep"
    args = ["-m", "seed=0,1,2,3", *TINY, "max_steps=40", f"hydra.sweep.dir={sweep}"]
    proc = subprocess.Popen([sys.executable, "-m", "mppi_torch.app", *args], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 300
    while len(results(sweep)) < 2 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = {name: (sweep / name / "results.json").stat().st_mtime_ns for name in results(sweep)}
    assert 2 <= len(finished) < 4, f"kill landed too late or too early: {sorted(finished)}"

    rerun = mppi_run(*args, cwd=tmp_path)
    assert rerun.returncode == 0, rerun.stderr
    assert rerun.stdout.count("is finished (results.json exists); skipping") == len(finished)
    after = results(sweep)
    assert len(after) == 4
    for name, mtime in finished.items():
        assert (sweep / name / "results.json").stat().st_mtime_ns == mtime, "a finished run was redone"
    assert sorted(rows[0]["seed"] for rows in after.values()) == [0, 1, 2, 3]


FAILING_SAMPLER = '''
from mppi_torch.samplers.builtin import CubicSplineSampler


class FailingSampler(CubicSplineSampler):
    """A spline that passes every check but fails to sample: a run that crashes once it runs."""

    name = "failing_spline"
    label_format = "Failing-k{K}"

    def sample(self, *args, **kwargs):
        raise RuntimeError("no_samples_here")
'''


def test_a_crashing_run_records_a_failure_row_and_the_sweep_goes_on(tmp_path):
    sweep = tmp_path / "sweep"
    (tmp_path / "failing_sampler.py").write_text(FAILING_SAMPLER)  # importable: mppi_run runs in tmp_path
    samplers = "sampler._target_=mppi_torch.samplers.CubicSplineSampler,failing_sampler.FailingSampler"
    proc = mppi_run("-m", samplers, *TINY, f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    found = results(sweep)
    assert len(found) == 2
    (bad,) = [rows[0] for name, rows in found.items() if "FailingSampler" in name]
    (good,) = [rows[0] for name, rows in found.items() if "FailingSampler" not in name]
    assert bad["failure_reason"] == "error" and not bad["success"] and "no_samples_here" in bad["error"]
    assert good["steps_run"] == 8 and "error" not in good
    assert "Traceback" not in proc.stderr

    # a rerun keeps the episode rows and retries the crash, which records its row again
    good_dir = next(sweep / name for name in found if "FailingSampler" not in name)
    mtime = (good_dir / "results.json").stat().st_mtime_ns
    rerun = mppi_run("-m", samplers, *TINY, f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert rerun.returncode == 0, rerun.stderr
    assert rerun.stdout.count("is finished (results.json exists); skipping") == 1
    assert rerun.stdout.count("crashed last time") == 1 and "no_samples_here" in rerun.stdout
    assert (good_dir / "results.json").stat().st_mtime_ns == mtime
    assert results(sweep) == found  # the retried crash wrote the same row again


def _tiny_experiment(tmp_path, experiment, *params):
    sweep = tmp_path / experiment
    proc = mppi_run("-m", f"experiment={experiment}", *TINY, "mppi.horizon=12", f"hydra.sweep.dir={sweep}",
                    "seed=0", *params, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    return sweep


def test_tiny_paper_experiment_and_its_report(tmp_path):
    from mppi_torch.analysis import write_report

    sweep = _tiny_experiment(tmp_path, "paper", "task=walk_straight", "method=normal,cubic_k8")
    rows = [r for rs in results(sweep).values() for r in rs]
    assert sorted(r["method"] for r in rows) == ["CubicSpline-k8", "Normal"]
    paths = write_report(sweep)
    assert (sweep / "report" / "tables.md").read_text().count("| Normal |") == 1
    assert paths["smoothness"]


@pytest.mark.study  # the experiment's sweep rerun small; test_tiny_paper_experiment_and_its_report runs the route by default
def test_tiny_sample_efficiency_experiment_reports_against_n(tmp_path):
    from mppi_torch.analysis import write_report

    sweep = _tiny_experiment(tmp_path, "sample_efficiency", "method=cubic_k4", "mppi.num_samples=4,8")
    assert sorted(rs[0]["N"] for rs in results(sweep).values()) == [4, 8]
    paths = write_report(sweep)
    assert [p.name for p in paths["N"]] == ["stairs_N.png", "stairs_N.svg"]
    # a bench file's one-controller times go on the same figure; a wrong file is named in the error
    bench = tmp_path / "bench.json"
    bench.write_text('{"backend": "warp"}\n' + json.dumps({"bench": "backends", "points": [
        {"backend": "warp", "variant": "default", "N": n, "iteration_ms": ms} for n, ms in ((4, 40.0), (8, 41.0))]}, indent=1))
    assert write_report(sweep, tmp_path / "r2", timing=bench)["N"][0].stat().st_size > 0
    with pytest.raises(ValueError, match="no warp/default points"):
        bench.write_text(json.dumps({"bench": "backends", "points": []}, indent=1))
        write_report(sweep, tmp_path / "r3", timing=bench)


@pytest.mark.study  # the experiment's sweep rerun small; test_tiny_paper_experiment_and_its_report runs the route by default
def test_tiny_robustness_experiment_reports_against_push_impulse(tmp_path):
    from mppi_torch.analysis import write_report

    sweep = _tiny_experiment(tmp_path, "robustness", "method=linear_w10", "disturbance.push_impulse=0,4", "disturbance.push_interval_steps=4",
                             "disturbance.push_duration_steps=2")
    assert sorted(rs[0]["push_impulse"] for rs in results(sweep).values()) == [0.0, 4.0]
    paths = write_report(sweep)
    assert paths["push_impulse"] and (sweep / "report" / "tables_push_impulse.md").exists()


@pytest.mark.parametrize("launcher,plugin", [("joblib", "hydra_plugins.hydra_joblib_launcher"),
                                             ("submitit_local", "hydra_plugins.hydra_submitit_launcher")])
def test_other_launchers_run_the_same_jobs(tmp_path, launcher, plugin):
    pytest.importorskip(plugin, reason=f"the {launcher} launcher is in the [cluster] extra")
    sweep = tmp_path / launcher
    extra = ["hydra.launcher.n_jobs=2"] if launcher == "joblib" else []
    proc = mppi_run("-m", f"hydra/launcher={launcher}", *extra, "seed=0,1", *TINY, f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert sorted(rs[0]["seed"] for rs in results(sweep).values()) == [0, 1]


def test_slurm_example_config_composes():
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher", reason="the submitit launcher is in the [cluster] extra")
    proc = subprocess.run(
        [sys.executable, "-m", "mppi_torch.app", "experiment=paper_batched", "hydra/launcher=gpu_slurm", "--cfg", "hydra"],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "SlurmLauncher" in proc.stdout and "gpus_per_node: 1" in proc.stdout


def _metrics_without_timing(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if not k.startswith("ms_per_iter")} for r in rows]


def test_streams_launcher_runs_jobs_side_by_side_with_the_basic_launchers_results(tmp_path):
    args = ["seed=0,1,2", "sampler=normal", *TINY]
    basic = tmp_path / "basic"
    proc = mppi_run("-m", *args, f"hydra.sweep.dir={basic}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    streams = tmp_path / "streams"
    proc = mppi_run("-m", "hydra/launcher=streams", "hydra.launcher.n_streams=2", *args, f"hydra.sweep.dir={streams}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "Launching 3 jobs on 2 streams" in proc.stderr + proc.stdout
    expected, got = results(basic), results(streams)
    assert sorted(got) == sorted(expected)
    for name in expected:
        assert _metrics_without_timing(got[name]) == _metrics_without_timing(expected[name])
    # a rerun of the finished sweep skips every job
    proc = mppi_run("-m", "hydra/launcher=streams", *args, f"hydra.sweep.dir={streams}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.count("skipping it") == 3


def test_batched_paper_experiment_on_warps_cpu_device_runs_its_jobs_in_threads(tmp_path):
    """The GPU grid's code path (Warp backend, lockstep batches, streams launcher) off CUDA: Warp's CPU
    device steps eagerly, and its jobs in threads must take turns (concurrent eager launches crash Warp)."""
    pytest.importorskip("warp")
    pytest.importorskip("mujoco_warp")
    sweep = tmp_path / "sweep"
    proc = mppi_run("-m", "experiment=paper_batched", "backend.device=cpu", "task=walk_straight,big_box", "num_episodes=1",
                    *TINY, "mppi.horizon=10", f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    found = results(sweep)
    assert len(found) == 2
    for rows in found.values():
        assert sorted(r["method"] for r in rows) == sorted(
            ["Normal", "CubicSpline-k4", "CubicSpline-k8", "Bezier-cp4", "LinearInterp-w10"])
        assert all(r["backend"] == "warp" and r["steps_run"] == 8 and r["failure_reason"] != "error" for r in rows)


def test_streams_launcher_rejects_a_bad_job_before_running_any(tmp_path):
    sweep = tmp_path / "bad"
    proc = mppi_run("-m", "hydra/launcher=streams", "mppi.num_samples=4,0", *[a for a in TINY if not a.startswith("mppi.num_samples")], f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert proc.returncode == 2
    assert "num_samples" in proc.stderr and "Traceback" not in proc.stderr
    assert not list(sweep.glob("*/results.json"))


def test_atomic_writes_leave_no_temp_file_and_respect_the_umask(tmp_path):
    from mppi_torch.io import write_json

    path = write_json(tmp_path / "r.json", {"a": 1})
    assert json.loads(path.read_text()) == {"a": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]
    mask = os.umask(0o022)
    os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask


def test_a_killed_run_continues_from_its_checkpoint(tmp_path):
    out, fresh = tmp_path / "killed", tmp_path / "fresh"
    args = [*TINY, "max_steps=400", "checkpoint_every_s=0.000001", f"hydra.run.dir={tmp_path / 'h'}"]
    proc = subprocess.Popen([sys.executable, "-m", "mppi_torch.app", *args, f"output_dir={out}"], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 300
    while not (out / "checkpoint.pt").exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert (out / "checkpoint.pt").exists() and not (out / "results.json").exists(), "kill landed too late"

    rerun = mppi_run(*args, f"output_dir={out}", cwd=tmp_path)
    assert rerun.returncode == 0, rerun.stderr
    assert rerun.stdout.count("continues from its checkpoint at control step") == 1
    assert not (out / "checkpoint.pt").exists()  # removed once results.json is written
    uninterrupted = mppi_run(*args, f"output_dir={fresh}", cwd=tmp_path)
    assert uninterrupted.returncode == 0, uninterrupted.stderr
    (resumed_row,), (fresh_row,) = (json.loads((d / "results.json").read_text()) for d in (out, fresh))
    for key in ("success", "steps_run", "steps_to_goal", "final_x", "final_z", "action_rate", "torque_rms"):
        assert resumed_row[key] == fresh_row[key], key
