"""An episode's video: the recorded qpos (T, 19) replayed through the plant model (kinematics
only), rendered offscreen and written as an MP4 through ``imageio-ffmpeg`` when it is installed,
else an animated GIF (Pillow)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from .frames import FrameRenderer, replay_frames
from .gl import gl_context_class
from .runs import RunDirError, _pick_trace, load_run_config, load_trace

VIDEO_SUFFIXES: tuple[str, ...] = (".mp4", ".gif")


def mp4_available() -> bool:
    """True when imageio-ffmpeg (which ships an ffmpeg binary) is importable."""
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return False
    return True


def write_mp4(path: Path, frames: Iterable[np.ndarray], fps: float) -> Path:
    """H.264 MP4 of (h, w, 3) uint8 frames, streamed to ffmpeg (needs imageio-ffmpeg)."""
    import imageio_ffmpeg

    writer = None
    try:
        for frame in frames:
            if writer is None:
                writer = imageio_ffmpeg.write_frames(
                    str(path), (frame.shape[1], frame.shape[0]), fps=fps, codec="libx264", pix_fmt_out="yuv420p",
                    macro_block_size=2, ffmpeg_log_level="error",
                )
                writer.send(None)  # the generator starts ffmpeg on its first send
            writer.send(np.ascontiguousarray(frame))
    finally:
        if writer is not None:
            writer.close()
    if writer is None:
        raise ValueError(f"no frames to write to {path}")
    return path


def write_gif(path: Path, frames: Iterable[np.ndarray], fps: float) -> Path:
    """Animated GIF of (h, w, 3) uint8 frames with Pillow; frames are kept palettised (1 byte per
    pixel) in memory until written, as Pillow's GIF writer needs them all."""
    from PIL import Image

    images = [Image.fromarray(frame).quantize(colors=128, method=Image.Quantize.MEDIANCUT) for frame in frames]
    if not images:
        raise ValueError(f"no frames to write to {path}")
    # GIF delays are in 10 ms units: 1/fps is rounded to them
    duration_ms = max(10, int(round(100.0 / fps)) * 10)
    images[0].save(path, save_all=True, append_images=images[1:], duration=duration_ms, loop=0, optimize=False)
    return path


def _video_path(out: Path, want_mp4: bool) -> Path:
    """`out` with the suffix the available encoder writes (.mp4 only with imageio-ffmpeg)."""
    if out.suffix.lower() not in VIDEO_SUFFIXES:
        raise RunDirError(f"video file {str(out)!r} must end in one of {VIDEO_SUFFIXES}")
    if out.suffix.lower() == ".mp4" and not want_mp4:
        return out.with_suffix(".gif")
    return out


def render_episode(
    run_dir: str | os.PathLike, *, episode: str | None = None, out: str | os.PathLike | None = None,
    fps: float | None = None, width: int = 640, height: int = 480, stride: int = 2, camera: str = "tracking",
    shadows: bool = False,
) -> Path:
    """Render one episode of a run directory to a video file; returns the path written.

    episode: trace name ('seed0', 'CubicSpline-k4_seed0'; default the first). out: default
    RUN_DIR/<episode>.mp4. An .mp4 is written only when imageio-ffmpeg is installed; otherwise
    the same path with .gif. fps: default real time, 1 / (dt * stride) with dt the plant timestep.
    Raises RunDirError (a ValueError) for bad input, RuntimeError when no OpenGL backend works.
    """
    run_dir = Path(run_dir)
    if int(stride) != stride or stride < 1:
        raise ValueError(f"stride must be an integer >= 1, got {stride!r}")
    name, trace_path = _pick_trace(run_dir, episode)
    cfg = load_run_config(run_dir)
    qpos = load_trace(trace_path)["qpos"]  # (T, 19)
    if qpos.shape[0] == 0:
        raise RunDirError(f"trace {trace_path} has no steps")
    target = _video_path(Path(out) if out is not None else run_dir / f"{name}.mp4", mp4_available())
    rate = fps if fps is not None else 1.0 / (cfg.task.control_period * stride)
    if not rate > 0:
        raise ValueError(f"fps must be > 0, got {fps!r}")
    gl_context_class()  # before build_model imports mujoco, which reads MUJOCO_GL at import
    from ..config import build_robot
    from ..sim.models import build_model
    from ..tasks.on_robot import task_for_robot

    robot = build_robot(cfg.robot)
    task = task_for_robot(cfg.task, robot)  # the goals where the robot's run had them
    model = build_model(task.terrain, task.plant_model, robot)
    goals = np.array([list(w.position) for w in task.waypoints], dtype=np.float64)  # (W, 3)
    target.parent.mkdir(parents=True, exist_ok=True)
    with FrameRenderer(model, width, height, camera, shadows=shadows, goals=goals) as renderer:
        frames = replay_frames(renderer, qpos, stride)
        writer = write_mp4 if target.suffix.lower() == ".mp4" else write_gif
        return _write_atomically(target, lambda tmp: writer(tmp, frames, rate))


def _write_atomically(target: Path, write: Any) -> Path:
    """write(tmp) into a hidden file beside target, then rename it onto target."""
    # the encoders pick the format from the suffix, so the temp file keeps it
    tmp = target.with_name(f".{target.stem}.partial{target.suffix}")
    try:
        write(tmp)
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
    return target
