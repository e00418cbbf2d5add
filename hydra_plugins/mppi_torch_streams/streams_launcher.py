"""`hydra/launcher=streams`: the jobs of a multirun as threads of one process, each on its own CUDA stream.

At the paper's N = 30 a MuJoCo Warp rollout is bound by kernel latency, not by the GPU's width, so
several jobs' graph replays can overlap when they come from one process on separate streams
(separate processes are time-sliced instead; the gain on an H100 is not measured yet). Setup and graph capture are serialised through
`mppi_torch.sim.cuda_sections.CUDA_SECTIONS`; the steady control steps run side by side.

    mppi-run -m experiment=paper_batched hydra/launcher=streams hydra.launcher.n_streams=3

Each job's ms per iteration then includes the contention of the others: quote speed from `bench/`.
Output directories, resume and failure rows are those of the basic launcher; all job configs are
validated before any job starts, so a bad override stops the sweep with its message, not mid-way.
"""


import copy
import logging
import os
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.core.utils import JobReturn, JobStatus, _save_config, configure_log, filter_overrides, setup_globals
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, open_dict, read_write

log = logging.getLogger(__name__)


@dataclass
class StreamsLauncherConf:
    _target_: str = "hydra_plugins.mppi_torch_streams.streams_launcher.StreamsLauncher"
    n_streams: int = 8  # jobs running at once (threads, one CUDA stream each)


ConfigStore.instance().store(group="hydra/launcher", name="streams", node=StreamsLauncherConf, provider="mppi_torch")


@dataclass
class _Job:
    idx: int
    overrides: list[str]
    config: DictConfig  # the sweep config, hydra node included
    task_cfg: DictConfig
    output_dir: Path
    run: Any  # mppi_torch.config.RunConfig


class StreamsLauncher(Launcher):
    def __init__(self, n_streams: int = 8) -> None:
        if int(n_streams) < 1:
            raise ValueError(f"hydra.launcher.n_streams must be >= 1, got {n_streams}")
        self.n_streams = int(n_streams)
        self.config: DictConfig | None = None
        self.hydra_context: HydraContext | None = None
        self.task_function: TaskFunction | None = None

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig) -> None:
        self.config, self.hydra_context, self.task_function = config, hydra_context, task_function

    def _prepare(self, idx: int, overrides: Sequence[str]) -> _Job:
        from mppi_torch.app import run_config_or_exit

        assert self.hydra_context is not None and self.config is not None
        sweep_config = self.hydra_context.config_loader.load_sweep_config(self.config, list(overrides))
        with open_dict(sweep_config):
            sweep_config.hydra.job.id = idx
            sweep_config.hydra.job.num = idx
        HydraConfig.instance().set_config(sweep_config)  # resolves ${hydra:...} in this job's paths
        output_dir = Path(os.path.abspath(os.path.join(str(sweep_config.hydra.sweep.dir), str(sweep_config.hydra.sweep.subdir))))
        with read_write(sweep_config.hydra.runtime), open_dict(sweep_config.hydra.runtime):
            sweep_config.hydra.runtime.output_dir = str(output_dir)
        task_cfg = copy.deepcopy(sweep_config)
        with read_write(task_cfg), open_dict(task_cfg):
            del task_cfg["hydra"]
        return _Job(idx, list(overrides), sweep_config, task_cfg, output_dir, run_config_or_exit(task_cfg))

    def _run(self, job: _Job) -> JobReturn:
        from mppi_torch.interrupts import STOP
        from mppi_torch.jobs import execute
        from mppi_torch.sim.cuda_sections import own_stream

        ret = JobReturn(overrides=job.overrides, cfg=job.task_cfg, hydra_cfg=job.config, working_dir=os.getcwd())
        ret.task_name = "mppi-run"
        job.output_dir.mkdir(parents=True, exist_ok=True)
        if job.config.hydra.output_subdir is not None:
            hydra_dir = job.output_dir / str(job.config.hydra.output_subdir)
            _save_config(job.task_cfg, "config.yaml", hydra_dir)
            _save_config(job.config.hydra.overrides.task, "overrides.yaml", hydra_dir)
        try:
            with own_stream(job.run.backend.device):
                # the process's SIGINT / SIGTERM / SIGUSR2: every job thread stops at its next control step, saving
                # its episodes where checkpoints are on, and the first to stop exits the sweep (130 / 143 / 140)
                ret.return_value = execute(job.run, job.output_dir, multirun=True, stop=STOP)
            ret.status = JobStatus.COMPLETED
        except Exception as err:  # execute records run failures itself; this is a bug in the launch
            ret.return_value = err
            ret.status = JobStatus.FAILED
        return ret

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        setup_globals()
        assert self.config is not None
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        Path(str(self.config.hydra.sweep.dir)).mkdir(parents=True, exist_ok=True)
        jobs = [self._prepare(initial_job_idx + i, overrides) for i, overrides in enumerate(job_overrides)]
        log.info(f"Launching {len(jobs)} jobs on {min(self.n_streams, len(jobs))} streams")
        for job in jobs:
            log.info(f"\t#{job.idx} : {' '.join(filter_overrides(job.overrides))}")
        sys.stdout.flush()
        with ThreadPoolExecutor(max_workers=self.n_streams, thread_name_prefix="mppi-stream") as pool:
            return list(pool.map(self._run, jobs))
