"""`mppi-run`: the Hydra entry point (conf groups task/, sampler/, backend/, method/, experiment/).

With no arguments: walk_straight with CubicSpline-k4 on the CPU backend, one episode, progress (a
bar on a terminal), metrics printed and written (with the resolved config) into the run directory under
runs/. SIGINT, SIGTERM and SIGUSR2 stop it cleanly (`mppi_torch.interrupts`, `jobs.execute`).
Composition lives in `mppi_torch.compose`, a job's run and its rows in `mppi_torch.jobs`.
"""

from __future__ import annotations

import os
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

    from .interrupts import STOP  # the module's own, also in a job process a launcher unpickled this function in
    from .jobs import execute
    from .rows import variant_label

    run = run_config_or_exit(cfg)
    hydra_cfg = HydraConfig.get()
    variant = variant_label(hydra_cfg.overrides.task, hydra_cfg.job.config.override_dirname.exclude_keys)
    # `main` has entered STOP already; a job process of submitit's launchers enters it here, over
    # submitit's own handlers, which it passes the warning signal on to (mppi_torch.interrupts)
    with STOP:
        execute(run, Path(run.output_dir or hydra_cfg.runtime.output_dir), hydra_cfg.mode == RunMode.MULTIRUN, variant, STOP)


def _folder_of(err: OSError) -> Path:
    """The folder of the file a failed write was to: the one the error names, else (Hydra writes to
    an open file, whose errors name none) that of the innermost open file its traceback holds."""
    import io

    if getattr(err, "filename", None):
        return Path(err.filename).absolute().parent
    found, tb = None, err.__traceback__
    while tb is not None:
        for value in list(tb.tb_frame.f_locals.values()):
            if isinstance(value, io.IOBase) and isinstance(getattr(value, "name", None), str):
                found = value.name
        tb = tb.tb_next
    return Path(found).absolute().parent if found else Path.cwd()


def _hydra_main_reporting_a_full_disk() -> None:
    """`_hydra_main` under Hydra's error report, except that a full disk met by Hydra's own writes
    (the sweep's multirun.yaml, a job's .hydra/) is one line naming the folder and its free space
    (exit 1), as `jobs.execute` reports one met by a job. Hydra lets the error out to be told apart."""
    from .io import disk_full_line, is_disk_full

    asked = os.environ.get("HYDRA_FULL_ERROR")
    os.environ["HYDRA_FULL_ERROR"] = "1"
    try:
        _hydra_main()
    except Exception as err:
        if is_disk_full(err):
            folder = _folder_of(err)
            print(f"mppi-run: {disk_full_line(folder, err)}; what was finished is kept; free some space, then run "
                  "the same command again", file=sys.stderr, flush=True)
            sys.exit(1)
        if asked is not None:
            raise
        from hydra._internal.utils import run_and_report

        os.environ.pop("HYDRA_FULL_ERROR")

        def report() -> None:
            raise err

        run_and_report(report)  # Hydra's own report of every other error, and its exit 1
    finally:
        if asked is None:
            os.environ.pop("HYDRA_FULL_ERROR", None)
        else:
            os.environ["HYDRA_FULL_ERROR"] = asked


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
            _hydra_main_reporting_a_full_disk()
    except KeyboardInterrupt:  # a second signal while a control step was still running
        print("mppi-run: stopped at once by a second signal; what the last periodic checkpoint saved is kept",
              file=sys.stderr)
        sys.exit(128 + (STOP.forced or 2))


if __name__ == "__main__":
    main()
