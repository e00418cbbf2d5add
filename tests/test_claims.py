"""Claims (mppi_torch.claims): several workers of one sweep split it, no job run twice and none lost,
and a killed worker's claim is taken over. Real processes, real lock files."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

from mppi_torch.claims import STALE_AFTER_S, claim, holder
from mppi_torch.jobs import CLAIM_NAME

QUICK = ["max_steps=20", "mppi.num_samples=8", "mppi.horizon=10", "backend.nthread=1", "progress=false", "save_trace=false"]


def start(args, cwd: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "mppi_torch.app", *args], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def write_claim(path: Path, host: str, pid: int, age_s: float = 0.0) -> None:
    path.write_text(json.dumps({"host": host, "pid": pid, "token": "theirs"}))
    os.utime(path, (time.time() - age_s, time.time() - age_s))


def dead_pid() -> int:
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True, check=True)
    return int(proc.stdout)


def test_a_claim_is_exclusive_until_released(tmp_path):
    path = tmp_path / "job" / "claim.lock"
    first = claim(path)
    assert first is not None and path.is_file()
    found = holder(path)
    assert (found.host, found.pid) == (socket.gethostname(), os.getpid())
    assert claim(path) is None  # a live claimant: this process
    first.release()
    assert not path.exists()
    with claim(path) as again:
        assert again is not None and again.held()
    assert not path.exists()


def test_a_gone_claimant_is_taken_over_and_a_live_one_is_not(tmp_path):
    path = tmp_path / "claim.lock"
    write_claim(path, socket.gethostname(), dead_pid())  # this host, its process gone
    taken = claim(path, heartbeat=False)
    assert taken is not None and taken.held()
    taken.release()
    write_claim(path, "another-host", 12345, age_s=10)  # another host's recent heartbeat: alive as far as we know
    assert claim(path) is None
    write_claim(path, "another-host", 12345, age_s=STALE_AFTER_S + 1)  # its heartbeat stopped
    taken = claim(path, heartbeat=False)
    assert taken is not None and holder(path).host == socket.gethostname()
    write_claim(path, "another-host", 12345)  # a takeover of our claim: we no longer hold it
    assert not taken.held() and not taken.refresh()
    taken.release()
    assert holder(path).token == "theirs"  # and leaving does not remove theirs


def test_a_held_claims_heartbeat_touches_its_file(tmp_path):
    path = tmp_path / "claim.lock"
    held = claim(path, heartbeat_s=0.05)
    old = time.time() - 1000
    os.utime(path, (old, old))
    deadline = time.monotonic() + 60
    while path.stat().st_mtime == old and time.monotonic() < deadline:
        time.sleep(0.05)
    assert path.stat().st_mtime > old
    held.release()
    assert not path.exists()


def test_two_workers_split_one_sweep_and_run_no_job_twice(tmp_path):
    sweep = tmp_path / "sweep"
    args = ["-m", "seed=0,1,2,3", *QUICK, f"hydra.sweep.dir={sweep}", "hydra.sweep.subdir=seed${seed}"]
    workers = [start(args, tmp_path) for _ in range(2)]
    outputs = [w.communicate(timeout=600) for w in workers]
    for worker, (out, err) in zip(workers, outputs):
        assert worker.returncode == 0, err
    runs = {f"seed{s}": sweep / f"seed{s}" for s in range(4)}
    stdout = "".join(out for out, _ in outputs)
    for name, folder in runs.items():
        (row,) = json.loads((folder / "results.json").read_text())
        assert row["seed"] == int(name[4:]) and row["failure_reason"] != "error"
        assert stdout.count(f"results written to {folder}\n") == 1, stdout  # computed by one worker, once
        assert not (folder / CLAIM_NAME).exists()
    # each worker met every job: it ran it, or passed it by as finished or claimed by the other
    skipped = stdout.count("is finished (results.json exists); skipping it") + stdout.count("; skipping it\n")
    assert stdout.count("results written to") + stdout.count("skipping it") == 8 and skipped >= 4


def test_a_killed_workers_claim_is_taken_over_and_its_job_continues(tmp_path):
    sweep = tmp_path / "sweep"
    args = ["-m", "seed=0", "max_steps=400", "mppi.num_samples=4", "mppi.horizon=10", "backend.nthread=1",
            "progress=false", "save_trace=false", "checkpoint_every_s=0.2", f"hydra.sweep.dir={sweep}",
            "hydra.sweep.subdir=seed${seed}"]
    job = sweep / "seed0"
    first = start(args, tmp_path)
    deadline = time.monotonic() + 300
    while not (job / "checkpoint.pt").exists() and first.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert first.poll() is None, "the run ended before it was killed: " + first.communicate()[1]
    os.killpg(first.pid, signal.SIGKILL)
    first.communicate(timeout=60)
    assert holder(job / CLAIM_NAME).pid == first.pid  # left behind by the killed worker
    second = subprocess.run([sys.executable, "-m", "mppi_torch.app", *args], cwd=tmp_path, capture_output=True,
                            text=True, timeout=600)
    assert second.returncode == 0, second.stderr
    assert "continues from its checkpoint at control step" in second.stdout and "skipping it" not in second.stdout
    assert (job / "results.json").is_file() and not (job / CLAIM_NAME).exists()
