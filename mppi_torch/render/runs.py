"""Reading an mppi-run directory: its config.yaml (the resolved RunConfig) and its
``trace_seed<S>.npz`` or ``trace_<Method>_seed<S>.npz`` episode traces."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..config import RunConfig


class RunDirError(ValueError):
    """Bad input from the user: a missing run directory, no trace, an unknown episode."""


def load_run_config(run_dir: Path) -> "RunConfig":
    """The RunConfig a run directory's config.yaml resolves to."""
    from omegaconf import OmegaConf

    from ..config import RunConfig

    path = Path(run_dir) / "config.yaml"
    if not path.is_file():
        raise RunDirError(f"{run_dir} has no config.yaml (not an mppi-run directory?)")
    loaded = OmegaConf.load(path)
    task = loaded.get("task")
    if task is not None and "scene" in task and "terrain" not in task:
        # written before terrain was config: task.scene named a paper scene, whose terrain its YAML holds
        from ..config import paper_terrain

        task.terrain = OmegaConf.structured(paper_terrain(task.pop("scene")))
    if "robot" not in loaded:  # written before robots were config: every run was the Go1's
        from ..config import robot_config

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
