"""`mppi-render`: an episode's video and its trajectory plot, from a finished mppi-run directory.

A run directory holds ``config.yaml`` (the resolved RunConfig) and ``trace_seed<S>.npz`` or
``trace_<Method>_seed<S>.npz``. The video replays the recorded qpos (T, 19) through the plant
model (kinematics only) and renders it offscreen; the plot draws base height and forward position.

OpenGL: MUJOCO_GL is respected when set; otherwise EGL then OSMesa are each tried in a fresh
subprocess (a failed backend leaves PyOpenGL bound to its platform, so the process that tried it
could not fall back) and the first that renders is loaded here. mujoco.Renderer binds its backend
when ``mujoco`` is first imported, which this package does long before any rendering, so frames
are drawn with MuJoCo's own mjr_* calls on an explicitly chosen GL context instead.

Video: MP4 through ``imageio-ffmpeg`` when it is installed, else an animated GIF (Pillow).
"""

from __future__ import annotations

import argparse
import functools
import importlib
import json
import os
import subprocess
import sys
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable, Iterator, Sequence

import numpy as np

if TYPE_CHECKING:
    import mujoco
    from matplotlib.figure import Figure

    from .config import RunConfig

GL_BACKENDS: tuple[str, ...] = ("egl", "osmesa")  # tried in this order when MUJOCO_GL is unset
VIDEO_SUFFIXES: tuple[str, ...] = (".mp4", ".gif")
GL_INSTALL_HINT = (
    "install one, e.g. `apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri` (EGL) or `apt-get install libosmesa6` "
    "(OSMesa), or set MUJOCO_GL to a backend that works here"
)
_GL_MODULES = {"egl": "mujoco.egl", "osmesa": "mujoco.osmesa"}  # anything else: MuJoCo's glfw
# A whole mujoco.Renderer round trip: what a render needs from the backend, nothing less.
_PROBE = (
    "import mujoco\n"
    "m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size=\".1\"/></worldbody></mujoco>')\n"
    "r = mujoco.Renderer(m, 16, 16)\n"
    "d = mujoco.MjData(m); mujoco.mj_forward(m, d); r.update_scene(d)\n"
    "assert r.render().shape == (16, 16, 3)\n"
    "r.close()\n"
)


class RunDirError(ValueError):
    """Bad input from the user: a missing run directory, no trace, an unknown episode."""


# --- GL backend -----------------------------------------------------------------------------


def _probe_backend(name: str, timeout_s: float = 60.0) -> str | None:
    """None when a fresh Python can render with MUJOCO_GL=name, else the last line of its error."""
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    env["MUJOCO_GL"] = name
    try:
        proc = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return f"timed out after {timeout_s:.0f} s"
    if proc.returncode == 0:
        return None
    lines = [line for line in proc.stderr.strip().splitlines() if line.strip()]
    return lines[-1] if lines else f"exit code {proc.returncode}"


def _load_gl_context(name: str) -> type:
    """The GLContext class of backend `name` loaded into this process, checked with a 1x1 context."""
    module = _GL_MODULES.get(name, "mujoco.glfw")
    try:
        cls = importlib.import_module(module).GLContext
        probe = cls(1, 1)
        probe.make_current()
        probe.free()
    except Exception as err:  # ImportError, GL errors, mujoco.FatalError: all mean "not usable"
        raise RuntimeError(f"OpenGL backend MUJOCO_GL={name!r} failed in this process: {err}; {GL_INSTALL_HINT}") from err
    return cls


@functools.lru_cache(maxsize=1)
def gl_context_class() -> tuple[str, type]:
    """(backend name, GLContext class) for offscreen rendering; chosen once per process.

    Candidates: MUJOCO_GL when set, else GL_BACKENDS in order. Each is first tried in a fresh
    subprocess (with MUJOCO_GL=osmesa and no libOSMesa even ``import mujoco`` fails, and a failed
    backend cannot be unloaded), then the first that renders there is loaded here and
    os.environ["MUJOCO_GL"] is set to it. Call it before this process imports mujoco when you can:
    mujoco reads MUJOCO_GL at import. Raises RuntimeError naming each backend tried, its error,
    and how to install one.
    """
    requested = os.environ.get("MUJOCO_GL", "").strip().lower()
    candidates = (requested,) if requested else GL_BACKENDS
    errors = {}
    for name in candidates:
        error = _probe_backend(name)
        if error is None:
            os.environ["MUJOCO_GL"] = name
            return name, _load_gl_context(name)
        errors[name] = error
    tried = "; ".join(f"MUJOCO_GL={name}: {error}" for name, error in errors.items())
    raise RuntimeError(f"no OpenGL backend works (tried {tried}); {GL_INSTALL_HINT}")


# --- frames -------------------------------------------------------------------------------


def _camera_of(model: "mujoco.MjModel", camera: str | int) -> "mujoco.MjvCamera":
    """A fixed MjvCamera for a model camera given by name or id (ValueError listing the names)."""
    import mujoco

    names = [model.camera(i).name for i in range(model.ncam)]
    cam_id = camera if isinstance(camera, int) else (names.index(camera) if camera in names else -1)
    if not 0 <= cam_id < model.ncam:
        raise ValueError(f"unknown camera {camera!r}; the model has {names}")
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
    cam.fixedcamid = cam_id
    return cam


def _add_geom(scene: "mujoco.MjvScene", kind: int, size: Sequence[float], pos: Sequence[float], rgba: Sequence[float]) -> None:
    """Append one decoration geom to the scene (dropped when the scene is full)."""
    import mujoco

    if scene.ngeom >= scene.maxgeom:
        return
    mujoco.mjv_initGeom(
        scene.geoms[scene.ngeom], kind, np.asarray(size, dtype=np.float64), np.asarray(pos, dtype=np.float64),
        np.eye(3).ravel(), np.asarray(rgba, dtype=np.float32),
    )
    scene.ngeom += 1


def _add_ground_grid(scene: "mujoco.MjvScene", centre_xy: np.ndarray, spacing: float = 0.5, extent: float = 4.0) -> None:
    """Thin lines on z = 0 around the robot: the flat floor is one colour, so without them a
    tracking camera would show no forward motion."""
    import mujoco

    box = mujoco.mjtGeom.mjGEOM_BOX
    rgba = (0.35, 0.38, 0.42, 1.0)
    cx, cy = (np.round(centre_xy / spacing) * spacing).tolist()
    offsets = np.arange(-extent, extent + 1e-9, spacing)
    for d in offsets:
        _add_geom(scene, box, (0.004, extent, 0.0005), (cx + d, cy, 0.0005), rgba)
        _add_geom(scene, box, (extent, 0.004, 0.0005), (cx, cy + d, 0.0005), rgba)


def _add_goals(scene: "mujoco.MjvScene", goals: np.ndarray) -> None:
    """A translucent green sphere at each waypoint position, goals (W, 3)."""
    import mujoco

    for goal in goals:
        _add_geom(scene, mujoco.mjtGeom.mjGEOM_SPHERE, (0.04, 0.04, 0.04), goal, (0.1, 0.8, 0.2, 0.5))


class FrameRenderer:
    """Offscreen RGB frames of a model from one of its cameras (a context manager).

    Grows the model's offscreen buffer (``model.vis.global_.offwidth/offheight``) to the frame
    size, so pass a model this renderer may modify. Shadows are off by default: on a software
    GL (llvmpipe) they cost ~20x the rest of a frame.
    """

    def __init__(
        self, model: "mujoco.MjModel", width: int = 640, height: int = 480, camera: str | int = "tracking",
        *, shadows: bool = False, goals: np.ndarray | None = None, grid: bool = True,
    ) -> None:
        import mujoco

        from .robots.physics import TRUNK

        if int(width) != width or int(height) != height or width < 1 or height < 1:
            raise ValueError(f"frame size must be positive integers, got width={width!r} height={height!r}")
        self.model, self.width, self.height = model, int(width), int(height)
        self.camera = _camera_of(model, camera)
        self.goals = np.zeros((0, 3)) if goals is None else np.asarray(goals, dtype=np.float64).reshape(-1, 3)
        self.grid = grid
        self._trunk = model.body(TRUNK).id  # the grid follows it
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        _, context_cls = gl_context_class()
        self._gl = context_cls(self.width, self.height)
        self._gl.make_current()
        self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        self._scene = mujoco.MjvScene(model, maxgeom=10_000)
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = int(shadows)
        self._option = mujoco.MjvOption()
        self._viewport = mujoco.MjrRect(0, 0, self.width, self.height)

    def render(self, data: "mujoco.MjData") -> np.ndarray:
        """The camera's view of `data` (already forwarded) as (height, width, 3) uint8, top row first."""
        import mujoco

        self._gl.make_current()
        mujoco.mjv_updateScene(self.model, data, self._option, None, self.camera, mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        if self.grid:
            _add_ground_grid(self._scene, data.xpos[self._trunk, :2])
        _add_goals(self._scene, self.goals)
        mujoco.mjr_render(self._viewport, self._scene, self._context)
        rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(rgb, None, self._viewport, self._context)
        return np.flipud(rgb)  # OpenGL reads bottom row first

    def close(self) -> None:
        if self._gl is not None:
            self._context.free()
            self._gl.free()
            self._gl = None

    def __enter__(self) -> "FrameRenderer":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def replay_frames(renderer: FrameRenderer, qpos: np.ndarray, stride: int = 1) -> Iterator[np.ndarray]:
    """Frames of every stride-th row of qpos (T, nq), each set with mj_forward; non-finite rows
    (a diverged step) are skipped."""
    import mujoco

    if int(stride) != stride or stride < 1:
        raise ValueError(f"stride must be an integer >= 1, got {stride!r}")
    data = mujoco.MjData(renderer.model)
    for q in qpos[:: int(stride)]:
        if not np.all(np.isfinite(q)):
            continue
        data.qpos[:] = q
        mujoco.mj_forward(renderer.model, data)
        yield renderer.render(data)


# --- video files --------------------------------------------------------------------------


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


# --- run directories ----------------------------------------------------------------------


def load_run_config(run_dir: Path) -> "RunConfig":
    """The RunConfig a run directory's config.yaml resolves to."""
    from omegaconf import OmegaConf

    from .config import RunConfig

    path = Path(run_dir) / "config.yaml"
    if not path.is_file():
        raise RunDirError(f"{run_dir} has no config.yaml (not an mppi-run directory?)")
    loaded = OmegaConf.load(path)
    task = loaded.get("task")
    if task is not None and "scene" in task and "terrain" not in task:
        # written before terrain was config: task.scene named a paper scene, whose terrain its YAML holds
        from .config import paper_terrain

        task.terrain = OmegaConf.structured(paper_terrain(task.pop("scene")))
    if "robot" not in loaded:  # written before robots were config: every run was the Go1's
        from .config import robot_config

        loaded.robot = OmegaConf.structured(robot_config())
    return OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(RunConfig), loaded))


def find_traces(run_dir: Path) -> dict[str, Path]:
    """Episode name (the file stem less 'trace_', e.g. 'seed0', 'Normal_seed3') -> trace path, sorted."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise RunDirError(f"run directory {str(run_dir)!r} does not exist")
    traces = {p.stem.removeprefix("trace_"): p for p in sorted(run_dir.glob("trace_*.npz"))}
    if not traces:
        raise RunDirError(f"{run_dir} has no trace_*.npz (was it run with save_trace=false?)")
    return traces


def _pick_trace(run_dir: Path, episode: str | None) -> tuple[str, Path]:
    """(name, path) of the named episode ('seed0', 'trace_seed0' or 'trace_seed0.npz'), or the first."""
    traces = find_traces(run_dir)
    if episode is None:
        return next(iter(traces.items()))
    name = episode.removesuffix(".npz").removeprefix("trace_")
    if name not in traces:
        raise RunDirError(f"unknown episode {episode!r} in {run_dir}; choose one of {sorted(traces)}")
    return name, traces[name]


def load_trace(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as npz:
        return {key: npz[key] for key in npz.files}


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
    from .config import build_robot
    from .sim.models import build_model
    from .tasks.on_robot import task_for_robot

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


# --- trajectory plot ----------------------------------------------------------------------


@dataclass
class EpisodeCurve:
    label: str
    time_s: np.ndarray  # (T,)
    x: np.ndarray  # (T,) forward position of the trunk (m)
    z: np.ndarray  # (T,) base height (m)

    @classmethod
    def from_trace(cls, label: str, trace: dict[str, np.ndarray], dt: float) -> "EpisodeCurve":
        """From an episode's trace (its qpos (T, nq)); row t is the state after step t, at (t + 1) dt."""
        qpos = trace["qpos"]
        return cls(label, dt * np.arange(1, qpos.shape[0] + 1), qpos[:, 0], qpos[:, 2])


def _result_labels(run_dir: Path) -> dict[str, str]:
    """Trace name -> '<method> seed<S>' from results.json (empty when the run has none)."""
    path = run_dir / "results.json"
    if not path.is_file():
        return {}
    rows = [row for row in json.loads(path.read_text()) if "method" in row and "seed" in row]
    labels = {f"{row['method']}_seed{row['seed']}": f"{row['method']} seed{row['seed']}" for row in rows}
    if len(rows) == 1:  # a one-episode run names its trace by the seed alone
        labels[f"seed{rows[0]['seed']}"] = f"{rows[0]['method']} seed{rows[0]['seed']}"
    return labels


def episode_curves(run_dir: str | os.PathLike) -> list[EpisodeCurve]:
    """One curve per trace of a run directory; time of row t is (t + 1) dt (the state after step t)."""
    run_dir = Path(run_dir)
    traces = find_traces(run_dir)
    dt = load_run_config(run_dir).task.control_period
    labels = _result_labels(run_dir)
    return [EpisodeCurve.from_trace(labels.get(name, name), load_trace(path), dt) for name, path in traces.items()]


def trajectory_plot(run_dirs: str | os.PathLike | Sequence[str | os.PathLike], out: str | os.PathLike) -> Path:
    """PNG of base height and forward position x over time, one line per episode of the runs.

    Labels are '<method> seed<S>' from results.json; a label that two run directories share gets
    the directory name appended. Returns the path written.
    """
    dirs = [Path(run_dirs)] if isinstance(run_dirs, (str, os.PathLike)) else [Path(d) for d in run_dirs]
    if not dirs:
        raise RunDirError("trajectory_plot needs at least one run directory")
    per_dir = [(d, episode_curves(d)) for d in dirs]
    counts: dict[str, int] = {}
    for _, curves in per_dir:
        for c in curves:
            counts[c.label] = counts.get(c.label, 0) + 1
    unique = [c if counts[c.label] == 1 else replace(c, label=f"{c.label} ({d.name})")
              for d, curves in per_dir for c in curves]
    out = Path(out)
    if out.suffix.lower() != ".png":
        raise RunDirError(f"plot file {str(out)!r} must end in .png")
    fig = trajectory_figure(unique)
    from .io import atomic_write

    return atomic_write(out, lambda tmp: fig.savefig(tmp, format="png"))


def trajectory_figure(curves: Sequence[EpisodeCurve]) -> "Figure":
    """Base height and forward position x over time, one line per curve (for a notebook, or
    `trajectory_plot` to save)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 5), dpi=120, layout="constrained")
    FigureCanvasAgg(fig)  # Agg for this figure only; the user's pyplot backend is untouched
    ax_x, ax_z = fig.subplots(2, 1, sharex=True)
    for c in curves:
        ax_x.plot(c.time_s, c.x, label=c.label, linewidth=1.2)
        ax_z.plot(c.time_s, c.z, label=c.label, linewidth=1.2)
    ax_x.set_ylabel("forward position x (m)")
    ax_z.set_ylabel("base height z (m)")
    ax_z.set_xlabel("time (s)")
    for ax in (ax_x, ax_z):
        ax.grid(True, alpha=0.3)
    ax_x.legend(fontsize="small", loc="best")
    return fig


# --- CLI ------------------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mppi-render", description="Video and trajectory plot of an mppi-run directory.")
    p.add_argument("run_dir", help="an mppi-run output directory (config.yaml + trace_*.npz)")
    p.add_argument("--out", default=None, help="video file, .mp4 or .gif (default RUN_DIR/<episode>.mp4; .gif without imageio-ffmpeg)")
    p.add_argument("--episode", default=None, help="trace name, e.g. seed0 or Normal_seed0 (default: the first)")
    p.add_argument("--plot", default=None, help="also write the trajectory plot to this PNG")
    p.add_argument("--no-video", action="store_true", help="skip the video (with --plot: the plot only)")
    p.add_argument("--fps", type=float, default=None, help="frames per second (default real time)")
    p.add_argument("--stride", type=int, default=2, help="render every STRIDE-th control step (default 2)")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--camera", default="tracking", help="model camera name (default tracking)")
    p.add_argument("--shadows", action="store_true", help="render shadows (slow on software OpenGL)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: 0 on success, 2 on bad input, 1 when no OpenGL backend works."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.no_video and args.plot is None:
        parser.error("--no-video leaves nothing to write; add --plot FILE.png for the trajectory plot")
    try:
        if not args.no_video:
            path = render_episode(
                args.run_dir, episode=args.episode, out=args.out, fps=args.fps, width=args.width,
                height=args.height, stride=args.stride, camera=args.camera, shadows=args.shadows,
            )
            print(f"video written to {path}")
        if args.plot is not None:
            print(f"plot written to {trajectory_plot([args.run_dir], args.plot)}")
    except (FileNotFoundError, ValueError) as err:
        # a user error, not a bug: one line, no traceback
        print(f"mppi-render: error: {err}", file=sys.stderr)
        sys.exit(2)
    except RuntimeError as err:
        print(f"mppi-render: error: {err}", file=sys.stderr)
        sys.exit(1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
