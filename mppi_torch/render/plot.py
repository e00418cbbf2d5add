"""The trajectory plot of run directories: base height and forward position over time, one line
per episode."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .runs import RunDirError, find_traces, load_run_config, load_trace

if TYPE_CHECKING:
    from matplotlib.figure import Figure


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
    from ..io import atomic_write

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
