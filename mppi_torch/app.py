"""`mppi-run`: the Hydra entry point (conf groups task/, sampler/, backend/, method/, experiment/).

With no arguments: walk_straight with CubicSpline-k4 on the CPU backend, one episode, progress (a
bar on a terminal), metrics printed and written (with the resolved config) into the run directory under
runs/. SIGINT and SIGTERM stop it cleanly (`mppi_torch.interrupts`, `jobs.execute`).
Composition lives in `mppi_torch.compose`, a job's run and its rows in `mppi_torch.jobs`.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import hydra
from omegaconf import DictConfig

from .compose import CONF_DIR, config_groups, register_configs, to_run_config
from .config import ConfigError, RunConfig, check_device_present, check_overrides
from .interrupts import STOP
from .memory import check_run_memory


def run_config_or_exit(cfg: DictConfig) -> RunConfig:
    """The validated RunConfig for a run on this machine, or exit 2 with the error (no traceback)."""
    try:
        run = to_run_config(cfg)
        check_device_present(run.backend.device)
        check_run_memory(run)
        return run
    except ConfigError as err:
        print(f"mppi-run: invalid configuration: {err}", file=sys.stderr)
        sys.exit(2)


@hydra.main(version_base=None, config_path=str(CONF_DIR), config_name="config")
def _hydra_main(cfg: DictConfig) -> None:
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    from .jobs import execute
    from .rows import variant_label

    run = run_config_or_exit(cfg)
    hydra_cfg = HydraConfig.get()
    variant = variant_label(hydra_cfg.overrides.task, hydra_cfg.job.config.override_dirname.exclude_keys)
    execute(run, Path(run.output_dir or hydra_cfg.runtime.output_dir), hydra_cfg.mode == RunMode.MULTIRUN, variant, STOP)


def _one_line_warning(message, category, filename, lineno, line=None) -> str:
    """A warning as one log line: what happened, not the source line that warned."""
    return f"mppi-run: {category.__name__}: {message}\n"


def main() -> None:
    """`mppi-run [-m] KEY=VALUE...`; `mppi-run -m ... --plan` lists a sweep's jobs and what a run of it
    would do with each (finished, crashed, in flight, to run) without running any."""
    register_configs()
    args = sys.argv[1:]
    multirun = bool({"-m", "--multirun"} & set(args))
    plan = "--plan" in args
    try:  # before Hydra, whose message for an unknown key does not list the known ones
        if plan and not multirun:
            raise ConfigError("--plan lists the jobs of a sweep: give it with -m (mppi-run -m KEY=V1,V2 ... --plan)")
        args = [a for a in args if a != "--plan"]
        check_overrides(args, config_groups())
        if multirun:
            from .experiments import check_job_dirnames, check_sweep_configs, sweep_plan

            check_job_dirnames(args)
            if plan:
                print(sweep_plan(args))
                return
            check_sweep_configs(args, devices_present=True)
        elif not any(a.startswith("-") for a in args):  # Hydra's flags (--cfg job, --help, ...) are Hydra's
            # composed here, so that an invalid run leaves no run directory and Hydra's errors are one line
            from .experiments import check_run_config

            check_run_config(args)
    except ConfigError as err:
        print(f"mppi-run: invalid configuration: {err}", file=sys.stderr)
        sys.exit(2)
    warnings.formatwarning = _one_line_warning
    try:
        with STOP:
            _hydra_main()
    except KeyboardInterrupt:  # a second signal while a control step was still running
        print("mppi-run: stopped at once by a second signal; what the last periodic checkpoint saved is kept",
              file=sys.stderr)
        sys.exit(128 + (STOP.forced or 2))


if __name__ == "__main__":
    main()
