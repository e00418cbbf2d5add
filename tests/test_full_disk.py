"""A full disk loses no finished episode: a job's rows are written before its traces, a trace that
cannot be written is a warning in its row, and a sweep that meets a full disk stops in one line
naming the folder and its free space, exit 1, so that the same command continues once there is
space. The full disk is a real one: a small tmpfs (mounting it needs root; elsewhere the tests that
need it skip)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mppi_torch.io import free_bytes, is_disk_full
from mppi_torch.jobs import write_results
from mppi_torch.rows import column_names

# 100 steps: a trace of some 50 KB, more than the room `leave` keeps; every other file is one block
ARGS = ["max_steps=100", "mppi.num_samples=4", "mppi.horizon=10", "backend.nthread=1", "progress=false"]


def mppi_run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "mppi_torch.app", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600)


@pytest.fixture
def small_disk(tmp_path):
    """A 256 KiB tmpfs at tmp_path/disk, unmounted afterwards."""
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(disk)], capture_output=True, text=True)
    if mounted.returncode:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.strip()}")
    if os.statvfs(disk).f_frsize != 4096:
        subprocess.run(["umount", str(disk)], check=True)
        pytest.skip("the room left below is counted in 4 KiB blocks")
    yield disk
    subprocess.run(["umount", "-l", str(disk)], check=True)


def leave(disk: Path, blocks: int) -> None:
    """Fill the disk up to `blocks` free blocks of 4 KiB."""
    st = os.statvfs(disk)
    (disk / f"filler{len(list(disk.glob('filler*')))}").write_bytes(b"\0" * max(0, (st.f_bavail - blocks) * st.f_frsize))


def assert_one_disk_full_line(proc, folder: Path) -> str:
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"mppi-run: the disk is full: {folder} has "), proc.stderr
    return lines[0]


def test_a_trace_the_disk_refuses_is_a_warning_in_the_kept_row_and_the_sweep_stops_resumable(small_disk, tmp_path):
    sweep = small_disk / "sweep"
    args = ["-m", "seed=0,1", *ARGS, f"hydra.sweep.dir={sweep}", "hydra.sweep.subdir=seed${seed}"]
    leave(small_disk, 10)  # room for the small files of one job, not for its trace
    proc = mppi_run(*args, cwd=tmp_path)
    line = assert_one_disk_full_line(proc, sweep / "seed0")
    assert "free (writing trace_seed0.npz)" in line and f"episodes are kept in {sweep / 'seed0' / 'results.json'}" in line
    assert line.endswith("run the same command again to continue (finished runs are skipped)")
    (row,) = json.loads((sweep / "seed0" / "results.json").read_text())
    assert row["failure_reason"] != "error" and row["steps_run"] > 0 and row["seed"] == 0
    assert row["warning"] == "trace_seed0.npz not written: No space left on device"
    assert not (sweep / "seed0" / "trace_seed0.npz").exists() and not (sweep / "seed0" / "checkpoint.pt").exists()
    assert not (sweep / "seed1").exists()  # the sweep stopped there

    subprocess.run(["mount", "-o", "remount,size=4m", str(small_disk)], check=True)
    again = mppi_run(*args, cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert f"{sweep / 'seed0'} is finished" in again.stdout  # not computed again
    assert json.loads((sweep / "seed0" / "results.json").read_text()) == [row]
    (second,) = json.loads((sweep / "seed1" / "results.json").read_text())
    assert "warning" not in second and (sweep / "seed1" / "trace_seed1.npz").is_file()


def test_a_disk_full_before_the_first_job_is_one_line_naming_the_sweep_folder(small_disk, tmp_path):
    sweep = small_disk / "sweep"
    sweep.mkdir()
    leave(small_disk, 0)
    proc = mppi_run("-m", "seed=0,1", *ARGS, f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert f"{sweep} has {free_bytes(sweep)} B free" in assert_one_disk_full_line(proc, sweep)
    assert not list(sweep.glob("*/results.json"))


def test_a_trace_that_cannot_be_written_is_a_warning_in_its_row_not_a_lost_episode(tmp_path, capsys):
    rows = [{"seed": 0, "success": True}, {"seed": 1, "success": False}]
    (tmp_path / "trace_seed0.npz").mkdir()  # a folder where the trace goes: the rename onto it fails
    (tmp_path / "trace_seed0.npz" / "keep").write_text("")
    checkpoint = tmp_path / "checkpoint.pt"
    checkpoint.write_bytes(b"state")
    arrays = {"q": np.zeros((3, 19))}
    write_results(tmp_path, rows, [(rows[0], "trace_seed0.npz", arrays), (rows[1], "trace_seed1.npz", arrays)], checkpoint)
    written = json.loads((tmp_path / "results.json").read_text())
    assert [r["seed"] for r in written] == [0, 1] and not checkpoint.exists()
    assert written[0]["warning"].startswith("trace_seed0.npz not written: ") and "warning" not in written[1]
    assert np.load(tmp_path / "trace_seed1.npz")["q"].shape == (3, 19)
    assert "warning" in (tmp_path / "results.csv").read_text().splitlines()[0]
    assert "mppi-run: warning: " in capsys.readouterr().err
    assert "warning" in column_names("str")


def test_a_full_disk_is_told_from_other_write_errors():
    import errno

    assert is_disk_full(OSError(errno.ENOSPC, "No space left on device"))
    assert is_disk_full(OSError(errno.EDQUOT, "Disk quota exceeded"))
    assert not is_disk_full(PermissionError(errno.EACCES, "Permission denied"))
    try:
        try:
            raise OSError(errno.ENOSPC, "No space left on device")
        except OSError as err:
            raise RuntimeError("file write failed") from err
    except RuntimeError as wrapped:
        assert is_disk_full(wrapped)
