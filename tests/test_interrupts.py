"""SIGINT (Ctrl-C) and SIGTERM (a scheduler's pre-emption) stop `mppi-run` cleanly: the episodes in
flight are saved where checkpoints are on, one line says what is kept and how to continue, the exit
code is 130 / 143, and the same command continues. Real processes, real signals, short episodes."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mppi_torch.interrupts import Interrupted, StopSignals

# long enough that the signal lands while the episode runs (it stops within a control step)
SHORT = ["max_steps=300", "mppi.num_samples=4", "mppi.horizon=10", "backend.nthread=1", "progress=false",
         "save_trace=false"]


def start(args, cwd: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "mppi_torch.app", *args], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def signal_once_running(proc: subprocess.Popen, run_dir: Path, signum: int) -> tuple[str, str]:
    """Send `signum` once the job has started (its config.yaml is written just before the episodes
    run); returns the process's stdout and stderr."""
    deadline = time.monotonic() + 300
    while not (run_dir / "config.yaml").exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before the signal: " + proc.communicate()[1]
    os.kill(proc.pid, signum)
    return proc.communicate(timeout=300)


def rerun(args, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mppi_torch.app", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600)


def assert_one_stop_line(stderr: str, signame: str) -> str:
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"mppi-run: stopped by {signame}; "), stderr
    return lines[0]


@pytest.mark.slow
def test_sigint_saves_a_single_run_in_flight_and_the_named_rerun_continues(tmp_path):
    run_dir = tmp_path / "run"
    args = [*SHORT, "checkpoint_every_s=1000", f"hydra.run.dir={run_dir}"]
    out, err = signal_once_running(proc := start(args, tmp_path), run_dir, signal.SIGINT)
    assert proc.returncode == 130, err
    line = assert_one_stop_line(err, "SIGINT")
    assert f"the episodes in flight are saved in {run_dir / 'checkpoint.pt'}" in line
    assert line.endswith(f"to continue, run the same command with hydra.run.dir={run_dir}")
    assert (run_dir / "checkpoint.pt").is_file() and not (run_dir / "results.json").exists()

    again = rerun(args, tmp_path)
    assert again.returncode == 0, again.stderr
    assert again.stdout.count("continues from its checkpoint at control step") == 1
    (row,) = json.loads((run_dir / "results.json").read_text())
    assert row["steps_run"] == 300 or row["success"]
    assert not (run_dir / "checkpoint.pt").exists()


@pytest.mark.slow
def test_sigterm_stops_a_sweep_in_its_first_job_and_the_same_command_finishes_it(tmp_path):
    sweep = tmp_path / "sweep"
    args = ["-m", "seed=0,1", *SHORT, "checkpoint_every_s=1000", f"hydra.sweep.dir={sweep}", "hydra.sweep.subdir=seed${seed}"]
    first = sweep / "seed0"
    out, err = signal_once_running(proc := start(args, tmp_path), first, signal.SIGTERM)
    assert proc.returncode == 143, err
    line = assert_one_stop_line(err, "SIGTERM")
    assert line.endswith("run the same command again to continue (finished runs are skipped)")
    assert (first / "checkpoint.pt").is_file() and not (sweep / "seed1").exists()

    again = rerun(args, tmp_path)
    assert again.returncode == 0, again.stderr
    assert again.stdout.count("continues from its checkpoint at control step") == 1
    assert sorted(json.loads(p.read_text())[0]["seed"] for p in sweep.glob("*/results.json")) == [0, 1]


@pytest.mark.slow
def test_without_checkpoints_a_stop_says_the_run_is_not_kept(tmp_path):
    run_dir = tmp_path / "run"
    out, err = signal_once_running(proc := start([*SHORT, "checkpoint_every_s=0", f"hydra.run.dir={run_dir}"], tmp_path),
                                   run_dir, signal.SIGTERM)
    assert proc.returncode == 143, err
    assert "control steps are not kept (checkpoint_every_s=0)" in assert_one_stop_line(err, "SIGTERM")
    assert not (run_dir / "checkpoint.pt").exists() and not (run_dir / "results.json").exists()


def test_a_stop_request_waits_for_the_step_and_a_second_signal_stops_at_once():
    before = signal.getsignal(signal.SIGTERM)
    with StopSignals() as stop:
        os.kill(os.getpid(), signal.SIGTERM)
        assert stop.requested and stop.signum == signal.SIGTERM  # the process goes on
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
        assert stop.forced == signal.SIGINT
    assert signal.getsignal(signal.SIGTERM) is before  # the previous handlers are back
    assert Interrupted(signal.SIGINT, 5, None).exit_code == 130 and Interrupted(signal.SIGTERM, 5, None).exit_code == 143


@pytest.mark.slow
def test_sigterm_stops_every_job_of_a_streams_sweep_and_the_rerun_continues(tmp_path):
    sweep = tmp_path / "sweep"
    # two jobs as threads of one process, long enough that both are in flight when the signal lands
    args = ["-m", "hydra/launcher=streams", "seed=0,1", "max_steps=3000", "mppi.num_samples=4", "mppi.horizon=10", "backend.nthread=1",
            "progress=false", "save_trace=false", "checkpoint_every_s=0.05", f"hydra.sweep.dir={sweep}"]
    proc = start(args, tmp_path)
    deadline = time.monotonic() + 300
    # both jobs in their loops: each has saved once (a loaded machine may take seconds to get a job there)
    while len(list(sweep.glob("*/checkpoint.pt"))) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "the sweep ended before the signal: " + proc.communicate()[1]
    os.kill(proc.pid, signal.SIGTERM)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 143, err
    assert "mppi-run: stopped by SIGTERM; " in err and "Traceback" not in err
    assert len(list(sweep.glob("*/checkpoint.pt"))) == 2 and not list(sweep.glob("*/results.json"))
    again = rerun(args, tmp_path)
    assert again.returncode == 0, again.stderr
    assert len(list(sweep.glob("*/results.json"))) == 2 and "continues from its checkpoint" in again.stdout


def test_sigusr2_is_a_stop_request_passed_on_to_the_handler_it_had_and_nested_entries_keep_it():
    seen = []
    before = signal.signal(signal.SIGUSR2, lambda signum, frame: seen.append(signum))  # a scheduler's handler
    try:
        with StopSignals() as stop:
            with stop:  # entered again (a job's task function inside the app): the handlers stay
                os.kill(os.getpid(), signal.SIGUSR2)
                assert stop.requested and stop.signum == signal.SIGUSR2 and not seen
                os.kill(os.getpid(), signal.SIGTERM)  # the scheduler's SIGTERM after its warning: no forced stop
                assert stop.forced is None
            stop.pass_on()
            assert seen == [signal.SIGUSR2]
        assert Interrupted(signal.SIGUSR2, 5, None).exit_code == 140
    finally:
        signal.signal(signal.SIGUSR2, before)


def _submitit_logs(sweep: Path, suffix: str) -> str:
    return "".join(p.read_text() for p in sorted(sweep.glob(f".submitit/*/*_log.{suffix}")))


@pytest.mark.slow
def test_sigusr2_under_submitit_saves_the_step_it_came_at_and_the_requeued_job_continues_there(tmp_path):
    """submitit ignores SIGTERM and requeues on SIGUSR2 (SLURM's warning, hydra.launcher.signal_delay_s):
    the checkpoint then holds the step of the warning, and the requeued job (the local executor
    requeues it as SLURM would) continues from there, to the row an uninterrupted job writes."""
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher", reason="the submitit launcher is in the [cluster] extra")
    from mppi_torch.claims import holder

    sweep = tmp_path / "sweep"
    args = ["-m", "hydra/launcher=submitit_local", "seed=0", *SHORT, "checkpoint_every_s=1000", f"hydra.sweep.dir={sweep}",
            "hydra.sweep.subdir=seed${seed}"]
    job = sweep / "seed0"
    proc = start(args, tmp_path)
    deadline = time.monotonic() + 300
    while not ((job / "claim.lock").exists() and (job / "config.yaml").exists()) and proc.poll() is None \
            and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "the sweep ended before the signal: " + proc.communicate()[1]
    worker = holder(job / "claim.lock").pid  # the job's process, which submitit started
    assert worker != proc.pid
    os.kill(worker, signal.SIGUSR2)
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err

    stopped = [line for line in _submitit_logs(sweep, "err").splitlines() if line.startswith("mppi-run: stopped by SIGUSR2; ")]
    assert len(stopped) == 1, _submitit_logs(sweep, "err")
    step = int(stopped[0].split("(before control step ")[1].split(")")[0])
    assert step > 0 and f"saved in {job / 'checkpoint.pt'}" in stopped[0]
    assert f"{job} continues from its checkpoint at control step {step}\n" in _submitit_logs(sweep, "out")
    (row,) = json.loads((job / "results.json").read_text())
    assert not (job / "checkpoint.pt").exists() and not (job / "claim.lock").exists()

    whole = tmp_path / "whole"
    again = rerun(["-m", "seed=0", *SHORT, f"hydra.sweep.dir={whole}", "hydra.sweep.subdir=seed${seed}"], tmp_path)
    assert again.returncode == 0, again.stderr
    (expected,) = json.loads((whole / "seed0" / "results.json").read_text())
    timing = ("ms_per_iter_mean", "ms_per_iter_std")
    assert {k: v for k, v in row.items() if k not in timing} == {k: v for k, v in expected.items() if k not in timing}
