"""`mppi-render`: an episode's video and its trajectory plot, from a finished mppi-run directory.

A run directory holds ``config.yaml`` (the resolved RunConfig) and ``trace_seed<S>.npz`` or
``trace_<Method>_seed<S>.npz``. The video replays the recorded qpos (T, 19) through the plant
model (kinematics only) and renders it offscreen; the plot draws base height and forward position.

The modules, each one job: ``gl`` (the OpenGL backend, chosen once per process), ``frames``
(offscreen frames of a model and a replayed trace), ``runs`` (a run directory's config and
traces), ``video`` (MP4 or GIF files of an episode), ``plot`` (the trajectory plot) and ``cli``
(the `mppi-render` command line). Their public names are importable from here.
"""

from .cli import main
from .frames import FrameRenderer, replay_frames
from .gl import GL_BACKENDS, GL_INSTALL_HINT, gl_context_class
from .plot import EpisodeCurve, episode_curves, trajectory_figure, trajectory_plot
from .runs import RunDirError, find_traces, load_run_config, load_trace
from .video import VIDEO_SUFFIXES, _video_path, mp4_available, render_episode, write_gif, write_mp4  # noqa: F401 (_video_path: tested)

__all__ = [
    "GL_BACKENDS", "GL_INSTALL_HINT", "VIDEO_SUFFIXES", "EpisodeCurve", "FrameRenderer", "RunDirError",
    "episode_curves", "find_traces", "gl_context_class", "load_run_config", "load_trace", "main",
    "mp4_available", "render_episode", "replay_frames", "trajectory_figure", "trajectory_plot",
    "write_gif", "write_mp4",
]
