"""What a run leaves in a log (stderr not a terminal) and in its folder: no carriage-return bar
redraws, warnings in one line without their source line, and no empty app.log."""

import subprocess
import sys

from mppi_torch import jobs
from mppi_torch.compose import compose_config

TINY = ["max_steps=3", "mppi.num_samples=4", "mppi.horizon=10", "backend.nthread=1", "save_trace=false"]


def test_a_run_logged_to_a_file_has_plain_lines_and_leaves_no_app_log(tmp_path):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "checkpoint.pt").write_bytes(b"not a checkpoint")  # makes the run warn, then start afresh
    proc = subprocess.run([sys.executable, "-m", "mppi_torch.app", *TINY, "progress=true", f"hydra.run.dir={run_dir}"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "\r" not in proc.stderr + proc.stdout
    warning = [line for line in proc.stderr.splitlines() if "checkpoint" in line]
    assert len(warning) == 1 and warning[0].startswith("mppi-run: UserWarning: ignoring unreadable checkpoint"), proc.stderr
    assert "load_checkpoint(" not in proc.stderr  # the warning's source line is not printed
    assert (run_dir / "results.json").is_file() and not list(run_dir.rglob("*.log"))


def test_progress_off_a_terminal_is_a_line_at_a_time(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(jobs, "PROGRESS_LINE_EVERY_S", 0.0)  # a line every step instead of every minute
    cfg = compose_config([*TINY, "progress=true", "checkpoint_every_s=0"])
    jobs.run_job(cfg, tmp_path)
    err = capsys.readouterr().err
    assert "\r" not in err
    lines = [line for line in err.splitlines() if line.startswith("mppi-run: walk_straight CubicSpline-k4: control step")]
    # the episode times out at its last step, so the last line counts it ended
    assert lines == [f"mppi-run: walk_straight CubicSpline-k4: control step {s} of at most 3, {running} of 1 episodes running"
                     for s, running in ((1, 1), (2, 1), (3, 0))]
