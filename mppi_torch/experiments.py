"""The jobs of an experiment's sweep, named as `mppi-run -m experiment=NAME` names them.

For running several sweeps in one process (bench/run_experiments_together.py), and for checking
or listing a sweep before paying for it: `experiment_jobs("robustness_batched")`.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Sequence

from omegaconf import OmegaConf

from .app import CONF_DIR
from .config import ConfigError, register_schemas


def experiment_names() -> list[str]:
    """The experiments in conf/experiment/, e.g. ['paper', 'paper_batched', ...]."""
    return sorted(path.stem for path in (CONF_DIR / "experiment").glob("*.yaml"))


def experiment_jobs(experiment: str, extra: Sequence[str] = ()) -> list[tuple[list[str], Path]]:
    """(overrides, output dir) of each job of the experiment's sweep (the Cartesian product of its
    `hydra.sweeper.params`), with `extra` overrides added to every job."""
    from hydra import compose, initialize_config_dir

    if experiment not in experiment_names():
        raise ConfigError(f"experiment={experiment!r} is not in conf/experiment/; choose from {experiment_names()}")
    register_schemas()  # the composed config's defaults name the typed schema
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        cfg = compose("config", overrides=[f"experiment={experiment}", *extra], return_hydra_config=True)
    params = OmegaConf.to_container(cfg.hydra.sweeper.params)
    excluded = set(cfg.hydra.job.config.override_dirname.exclude_keys)
    sweep_dir = Path(str(cfg.hydra.sweep.dir))
    jobs = []
    for values in itertools.product(*(str(params[key]).split(",") for key in params)):
        overrides = [*extra, *(f"{key}={value}" for key, value in zip(params, values))]
        # Hydra's override_dirname: the sorted overrides whose keys change what a run computes
        name = ",".join(sorted(o for o in overrides if o.split("=")[0] not in excluded))
        jobs.append(([f"experiment={experiment}", *overrides], sweep_dir / name))
    return jobs
