"""Episode video and trajectory plot of a real (very short) mppi-run directory."""

import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_one_line_cli_error, console_command

from mppi_torch import render
from mppi_torch.compose import compose_config
from mppi_torch.jobs import run_job

RENDER_CLI = console_command("mppi-render", "mppi_torch.render")

STEPS = 8


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    """A real walk_straight run of STEPS control steps (CPU backend, N = 4)."""
    out = tmp_path_factory.mktemp("run")
    run_job(compose_config([f"max_steps={STEPS}", "mppi.num_samples=4", "progress=false"]), out)
    return out


@pytest.fixture(scope="module")
def gl() -> str:
    try:
        name, _ = render.gl_context_class()
    except RuntimeError as err:
        pytest.skip(f"no OpenGL backend: {err}")
    return name


def test_render_episode_writes_a_video(run_dir, gl, tmp_path):
    path = render.render_episode(run_dir, out=tmp_path / "ep.gif", width=160, height=120, stride=2)
    assert path == tmp_path / "ep.gif" and path.stat().st_size > 0
    from PIL import Image

    with Image.open(path) as gif:
        assert gif.n_frames == STEPS // 2 and gif.size == (160, 120)
        assert gif.info["duration"] == 20  # real time: dt 0.01 s x stride 2
        frame = np.asarray(gif.convert("RGB"))
    assert frame.std() > 10  # not a blank image
    assert not list(tmp_path.glob(".*partial*"))  # the temp file is gone


def test_default_output_is_mp4_or_gif_in_the_run_dir(run_dir, gl):
    path = render.render_episode(run_dir, width=64, height=48, stride=4)
    assert path.parent == run_dir and path.stem == "seed0" and path.stat().st_size > 0
    assert path.suffix == (".mp4" if render.mp4_available() else ".gif")


def test_mp4_when_imageio_ffmpeg_is_installed(run_dir, gl, tmp_path):
    if not render.mp4_available():
        pytest.skip("imageio-ffmpeg is not installed: videos are GIFs")
    path = render.render_episode(run_dir, out=tmp_path / "ep.mp4", width=160, height=120)
    assert path.suffix == ".mp4" and path.stat().st_size > 0


def test_tracking_camera_follows_the_robot(gl):
    """TRACKCOM keeps a fixed offset to the trunk: the same pose 2 m further on looks the same
    (2 m is a multiple of the grid spacing, and no goal markers are drawn)."""
    import mujoco

    from mppi_torch.config import ModelConfig
    from mppi_torch.sim.models import build_model

    model = build_model("flat", ModelConfig(cone="elliptic"))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    with render.FrameRenderer(model, 160, 120) as renderer:
        mujoco.mj_forward(model, data)
        here = renderer.render(data).astype(float)
        data.qpos[0] += 2.0
        mujoco.mj_forward(model, data)
        there = renderer.render(data).astype(float)
    assert here.std() > 10
    assert np.abs(here - there).mean() < 0.5  # measured ~1e-4; a fixed camera would lose the robot


def test_unknown_camera_lists_the_cameras(run_dir, gl):
    with pytest.raises(ValueError, match=r"'top'.*tracking"):
        render.render_episode(run_dir, camera="top", width=32, height=24)


def test_trajectory_plot_is_written(run_dir, tmp_path):
    path = render.trajectory_plot([run_dir], tmp_path / "traj.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 1000
    (curve,) = render.episode_curves(run_dir)
    assert curve.label == "CubicSpline-k4 seed0" and curve.time_s.shape == curve.x.shape == (STEPS,)


def test_gif_writer_without_gl(tmp_path):
    frames = [np.full((12, 16, 3), v, dtype=np.uint8) for v in (0, 120, 255)]
    path = render.write_gif(tmp_path / "a.gif", iter(frames), fps=25)
    from PIL import Image

    with Image.open(path) as gif:
        assert gif.n_frames == 3 and gif.info["duration"] == 40


def test_mp4_request_falls_back_to_gif_without_encoder(tmp_path):
    assert render._video_path(tmp_path / "v.mp4", want_mp4=False) == tmp_path / "v.gif"
    assert render._video_path(tmp_path / "v.mp4", want_mp4=True) == tmp_path / "v.mp4"
    with pytest.raises(ValueError, match=r"\.mp4.*\.gif"):
        render._video_path(tmp_path / "v.avi", want_mp4=True)


def test_no_gl_error_names_backends_and_install(monkeypatch):
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.setattr(render.gl, "_probe_backend", lambda name: f"{name} is broken")
    render.gl_context_class.cache_clear()
    try:
        with pytest.raises(RuntimeError, match=r"MUJOCO_GL=egl: egl is broken.*MUJOCO_GL=osmesa.*apt-get install"):
            render.gl_context_class()
    finally:
        render.gl_context_class.cache_clear()


@pytest.mark.parametrize("make_empty", [False, True])
def test_cli_bad_dir_one_line_error_exit_2(tmp_path, make_empty):
    target = tmp_path / "nothing_here"
    if make_empty:
        target.mkdir()
    proc = subprocess.run([*RENDER_CLI, str(target)], capture_output=True, text=True)
    assert_one_line_cli_error(proc, "mppi-render: error:", "nothing_here")


def test_cli_unknown_episode_lists_choices(run_dir):
    proc = subprocess.run([*RENDER_CLI, str(run_dir), "--episode", "seed9"], capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "seed9" in proc.stderr and "seed0" in proc.stderr


def test_cli_plot_only(run_dir, tmp_path):
    out = tmp_path / "p.png"
    proc = subprocess.run([*RENDER_CLI, str(run_dir), "--no-video", "--plot", str(out)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert out.stat().st_size > 0


def test_cli_no_video_without_a_plot_is_refused(run_dir):
    proc = subprocess.run([*RENDER_CLI, str(run_dir), "--no-video"], capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "--no-video leaves nothing to write; add --plot FILE.png" in proc.stderr
