"""Shared test helpers."""

import shutil
import sys
from pathlib import Path


# twice the default knot sigma of every gait, as the committed twice-the-sigma runs set it
SIGMA_X2 = ["task.noise_sigma.in_place=[0.12,0.2,0.2]", "task.noise_sigma.walk=[0.12,0.2,0.2]",
            "task.noise_sigma.walk_fast=[0.12,0.2,0.2]", "task.noise_sigma.trot=[0.12,0.4,0.4]"]


def assert_one_line_cli_error(proc, prefix: str, needle: str, code: int = 2) -> None:
    """A command-line tool rejected bad input cleanly: exit code, one stderr line, no traceback."""
    assert proc.returncode == code
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(prefix) and needle in lines[0], proc.stderr


def console_command(script: str, module: str) -> list[str]:
    """The installed console script beside this Python, else ``python -m module`` (an uninstalled checkout)."""
    found = shutil.which(script, path=str(Path(sys.executable).parent))
    return [found] if found else [sys.executable, "-m", module]


def batched_and_alone(cfg, specs) -> list[tuple]:
    """(result in one lockstep batch of `specs`, result of the same spec run alone) per spec."""
    from mppi_torch.episode import run_episodes

    return [(batched, run_episodes(cfg, [spec])[0]) for spec, batched in zip(specs, run_episodes(cfg, specs))]


def killed_then_resumed(cfg, episodes, kill_step: int, checkpoint) -> tuple[list, dict]:
    """Run `episodes` until control step `kill_step` raises out of the loop (a killed process, a
    checkpoint saved after every step), then again from that checkpoint: (the resumed results, the
    checkpoint's state as it was saved)."""
    import pytest

    from mppi_torch.checkpoint import job_fingerprint, load_checkpoint
    from mppi_torch.episode import EpisodeSpec, run_episodes

    episodes = [ep if isinstance(ep, EpisodeSpec) else EpisodeSpec(int(ep)) for ep in episodes]

    class Killed(Exception):
        pass

    def kill(step, active):
        if step == kill_step:
            raise Killed(step)

    with pytest.raises(Killed):
        run_episodes(cfg, episodes, progress=kill, checkpoint=checkpoint, checkpoint_every_s=1e-9)
    saved = load_checkpoint(checkpoint, job_fingerprint(cfg, episodes))
    return run_episodes(cfg, episodes, checkpoint=checkpoint), saved
