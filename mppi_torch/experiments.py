"""The jobs of an experiment's sweep, named as `mppi-run -m experiment=NAME` names them.

For running several sweeps in one process (bench/run_experiments_together.py), and for checking
or listing a sweep before paying for it: `experiment_jobs("robustness_batched")`, `sweep_jobs(argv)`;
`check_job_dirnames` refuses a sweep whose run directory names the file system cannot hold, and
`check_sweep_configs` one with a job whose config is invalid, before the first job runs.
"""

from __future__ import annotations

import copy
import itertools
import os
from pathlib import Path
from typing import Any, Iterator, Sequence

from omegaconf import OmegaConf

from .compose import CONF_DIR, config_groups, register_configs, to_run_config
from .config import ConfigError, RunConfig, check_device_present
from .memory import check_run_memory
from .rows import DIRNAME_EXCLUDED_KEYS
from .type_errors import type_error_line



def experiment_names() -> list[str]:
    """The experiments in conf/experiment/, e.g. ['paper', 'paper_batched', ...]."""
    return sorted(path.stem for path in (CONF_DIR / "experiment").glob("*.yaml"))


def _parsed(overrides: Sequence[str]) -> list:
    """Hydra's parse of `key=value` overrides; a syntax error is a ConfigError."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    try:
        return OverridesParser.create().parse_overrides(list(overrides))
    except HydraException as err:
        raise ConfigError(f"bad override in {list(overrides)}: {str(err).splitlines()[0]}") from None


def _choices(override) -> list[str]:
    """The values an override takes: one, or each of a sweep's (`0,8,16`, `range(0,3)`)."""
    from hydra.errors import HydraException

    if not override.is_sweep_override():
        return [override.get_value_element_as_str()]
    try:
        return list(override.sweep_string_iterator())
    except HydraException:  # glob() needs Hydra's config loader
        raise ConfigError(f"sweep override {override.input_line!r}: only comma lists and range() can be "
                          "expanded here") from None


def experiment_jobs(experiment: str, extra: Sequence[str] = ()) -> list[tuple[list[str], Path]]:
    """(overrides, output dir) of each job of the experiment's sweep (the Cartesian product of its
    `hydra.sweeper.params`), with `extra` overrides added to every job.

    An override in `extra` of a key the experiment sweeps, a sweep (`disturbance.friction_scale=0.05,0.1`)
    or one value (`disturbance.friction_scale=0.05`), replaces the experiment's sweep of it, as on
    `mppi-run -m`'s command line; jobs come in Hydra's order.
    """
    from hydra import compose, initialize_config_dir

    if experiment not in experiment_names():
        raise ConfigError(f"experiment={experiment!r} is not in conf/experiment/; choose from {experiment_names()}")
    extra_parsed = _parsed(extra)
    plain = [o.input_line for o in extra_parsed if not o.is_sweep_override()]
    register_configs()  # the composed config's defaults name the typed schema
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        cfg = compose("config", overrides=[f"experiment={experiment}", *plain], return_hydra_config=True)
    # the experiment's sweep, then the command line's, as Hydra's BasicSweeper reads them: a key given
    # on the command line, swept or not, replaces the experiment's sweep of it in the same place
    swept = [f"{key}={value}" for key, value in OmegaConf.to_container(cfg.hydra.sweeper.params).items()]
    params: dict[str, list[str]] = {}
    for override in [*_parsed(swept), *extra_parsed]:
        params[override.get_key_element()] = _choices(override)
    excluded = set(cfg.hydra.job.config.override_dirname.exclude_keys)
    sweep_dir = Path(str(cfg.hydra.sweep.dir))
    jobs = []
    for values in itertools.product(*params.values()):
        overrides = [f"{key}={value}" for key, value in zip(params, values)]
        jobs.append(([f"experiment={experiment}", *overrides], sweep_dir / _dirname(overrides, excluded)))
    return jobs


def _dirname(overrides: Sequence[str], excluded: set[str]) -> str:
    """Hydra's override_dirname of a job: its `key=value` overrides sorted and comma-joined, but those
    whose keys change nothing a run computes (excluded) and Hydra's own (hydra.*, not task overrides)."""
    return ",".join(sorted(o for o in overrides
                           if (key := o.split("=", 1)[0]) not in excluded and not key.startswith("hydra")))


def longest_job_dirname(overrides: Sequence[str]) -> str:
    """The longest run directory name a `mppi-run -m` sweep with these command-line overrides gives
    its jobs (conf/config.yaml's hydra.sweep.subdir: Hydra's override_dirname, the sorted
    `key=value` overrides but the excluded keys, comma-joined); with `experiment=NAME`, over the
    jobs of `experiment_jobs`. '' when a `hydra.sweep.subdir` override names the directories."""
    plain = [o for o in overrides if not o.startswith("-")]
    parsed = _parsed(plain)
    if any(o.get_key_element() == "hydra.sweep.subdir" for o in parsed):
        return ""
    experiment = next((o for o in parsed if o.get_key_element() == "experiment"), None)
    if experiment is not None and not experiment.is_sweep_override():
        others = [o.input_line for o in parsed if o is not experiment]
        names = [path.name for _, path in experiment_jobs(experiment.get_value_element_as_str(), others)]
        return max(names, key=lambda name: len(name.encode()), default="")
    # the longest value of each key makes the longest name: no need to expand the product
    return _dirname([_longest_part(o) for o in parsed], set(DIRNAME_EXCLUDED_KEYS))


def _longest_part(override) -> str:
    """The longest `key=value` an override puts into a job's directory name; for a sweep this
    module cannot expand (glob(), which needs Hydra's config loader), its text as given."""
    try:
        values = _choices(override)
    except ConfigError:
        return override.input_line
    return max((f"{override.get_key_element()}={v}" for v in values), key=lambda part: len(part.encode()))


def check_job_dirnames(overrides: Sequence[str], sweep_root: str | os.PathLike = ".") -> None:
    """ConfigError when a sweep's longest run directory name is over the file system's limit on a
    name (NAME_MAX, 255 bytes on Linux): Hydra would fail creating it, with a stack trace, after the
    sweep has started."""
    name = longest_job_dirname(overrides)
    try:
        limit = os.pathconf(sweep_root, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        limit = 255
    if len(name.encode()) > limit:
        raise ConfigError(
            f"a run directory of this sweep would be named by its overrides in {len(name.encode())} bytes, over the "
            f"{limit} a file name may have here ({name[:80]}...). Put the settings every job shares into a file "
            "(conf/experiment/NAME.yaml, run as experiment=NAME), or name the directories yourself, with what "
            "tells the jobs apart, e.g. 'hydra.sweep.subdir=NAME_seed${seed}'"
        )


def sweep_jobs(overrides: Sequence[str]) -> list[list[str]] | None:
    """The overrides of each job of `mppi-run -m OVERRIDES`, in Hydra's order (the Cartesian product
    of the sweeps; with `experiment=NAME`, of `experiment_jobs`), Hydra's own (hydra.*, hydra/...)
    left out. None when a sweep cannot be expanded without Hydra's config loader (glob())."""
    plain = [o for o in overrides if not o.startswith("-")]
    parsed = [o for o in _parsed(plain) if not o.get_key_element().startswith("hydra")]
    experiment = next((o for o in parsed if o.get_key_element() == "experiment"), None)
    try:
        if experiment is not None:
            others = [o.input_line for o in parsed if o is not experiment]
            return [job for name in _choices(experiment) for job, _ in experiment_jobs(name, others)]
        return [list(job) for job in itertools.product(
            *([f"{o.get_key_element()}={v}" for v in _choices(o)] for o in parsed))]
    except ConfigError as err:
        if "can be expanded" in str(err):
            return None
        raise


def sweep_run_configs(overrides: Sequence[str], compositions: dict | None = None,
                      ) -> Iterator[tuple[list[str], "RunConfig | ConfigError", Path | None]]:
    """(job overrides, its validated RunConfig or the ConfigError that says why it is invalid, its
    run directory) for each job of `mppi-run -m OVERRIDES` (`sweep_jobs`; nothing when a sweep
    cannot be expanded here). The directory is Hydra's hydra.sweep.dir/subdir for the job, relative
    to the working directory as Hydra makes it; None for a job whose config does not compose.

    Jobs that differ only in plain `key=value` overrides share one composition of their config
    groups; the values are applied to a copy as Hydra applies them after composing, which keeps a
    75-job sweep to a second or two (a whole composition per job takes ~0.15 s). compositions: a
    dict to keep them in across calls (checking many sweeps of one set of config files), else one
    per call.
    """
    from hydra import compose, initialize_config_dir
    from hydra.errors import HydraException
    from omegaconf import open_dict
    from omegaconf.errors import OmegaConfBaseException

    hydra_overrides = [o for o in overrides if not o.startswith("-") and o.split("=", 1)[0].lstrip("+~").startswith("hydra")]
    jobs = sweep_jobs(overrides) or []
    groups = set(config_groups())
    register_configs()
    composed: dict[tuple[tuple[str, ...], tuple[str, ...]], Any] = {} if compositions is None else compositions
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        for job in jobs:
            chosen = tuple(o for o in job if _is_group_choice(o, groups))
            values = [o for o in job if o not in chosen]
            key = (chosen, tuple(hydra_overrides))
            try:
                if key not in composed:
                    composed[key] = compose("config", overrides=[*chosen, *hydra_overrides], return_hydra_config=True)
                cfg = _with_values(composed[key], values)
                if cfg is None:  # this Hydra does not offer the step: compose the job whole
                    cfg = compose("config", overrides=[*job, *hydra_overrides], return_hydra_config=True)
                with open_dict(cfg):  # as Hydra sets it when it launches the job
                    cfg.hydra.job.override_dirname = _dirname(job, set(cfg.hydra.job.config.override_dirname.exclude_keys))
                run_dir = Path(str(cfg.hydra.sweep.dir)) / str(cfg.hydra.sweep.subdir)  # may name ${seed}, ${sweep_name}
                with open_dict(cfg):
                    del cfg["hydra"]
                yield job, to_run_config(cfg), run_dir
            except (ConfigError, HydraException, OmegaConfBaseException, ValueError) as err:
                if not isinstance(err, ConfigError):  # Hydra's and OmegaConf's: one line, a type error said as ours
                    err = ConfigError(type_error_line(err, RunConfig) or _one_line(err))
                yield job, err, None


def check_sweep_configs(overrides: Sequence[str], devices_present: bool = False) -> int:
    """Validate the config of every job of `mppi-run -m OVERRIDES` before any runs, so a sweep with an
    invalid job (K > H in one cell, a typo in one value) is refused at its start with that job's
    overrides and the error, instead of stopping hours in, when Hydra reaches the job.
    devices_present: also refuse a job whose backend.device this machine lacks (`mppi-run` does;
    planning a GPU sweep on a machine without one does not).
    Returns the number of jobs checked (0 when the sweep cannot be expanded here: each job is then
    checked when it starts). Raises ConfigError naming the first invalid job and how many there are.
    """
    return len(_valid_sweep_jobs(overrides, devices_present))


def check_run_config(overrides: Sequence[str]) -> None:
    """Compose and validate the config of a single `mppi-run OVERRIDES` before Hydra starts the run:
    ConfigError (one line) for an override Hydra refuses (an unknown group option, a value that will
    not convert), an invalid value, a backend.device this machine lacks, or a sweep without -m."""
    swept = [o.input_line for o in _parsed([o for o in overrides if not o.startswith("-")]) if o.is_sweep_override()]
    if swept:
        raise ConfigError(f"{' '.join(swept)} sweeps several values: run a sweep with -m (mppi-run -m ...)")
    for _, result, _ in sweep_run_configs(overrides):
        error = result if isinstance(result, ConfigError) else _device_error(result)
        if error is not None:
            raise error


def _valid_sweep_jobs(overrides: Sequence[str], devices_present: bool) -> list[tuple[list[str], "RunConfig", Path]]:
    """sweep_run_configs' (job, RunConfig, run dir) of every job, or check_sweep_configs' ConfigError."""
    checked = list(sweep_run_configs(overrides))
    if devices_present:
        checked = [(job, _device_error(result) or result, run_dir) for job, result, run_dir in checked]
    bad = [(job, result) for job, result, _ in checked if isinstance(result, ConfigError)]
    if bad:
        job, error = bad[0]
        raise ConfigError(f"{len(bad)} of the sweep's {len(checked)} jobs are invalid, nothing was run; the first, "
                          f"{' '.join(job)}: {error}")
    return checked


def _device_error(result: "RunConfig | ConfigError") -> ConfigError | None:
    """The ConfigError of a valid job whose backend.device is not on this machine, or whose buffers
    are more than its memory (`mppi_torch.memory`), else None."""
    if isinstance(result, ConfigError):
        return None
    try:
        check_device_present(result.backend.device)
        check_run_memory(result)
    except ConfigError as err:
        return err
    return None


def _one_line(err: BaseException) -> str:
    """An error's message on one line, with the reason Hydra chains to it and the options it lists,
    without its config search path."""
    text = " ".join(str(err).split()).split(" Config search path:")[0]
    cause = err.__cause__
    if cause is not None and str(cause).strip():
        text += ": " + " ".join(str(cause).split()).split(" full_key:")[0]
    return text or type(err).__name__


def _is_group_choice(override: str, groups: set[str]) -> bool:
    """True for `group=option` (task=stairs, method=cubic_k4, backend=warp): it picks a config file."""
    key = override.split("=", 1)[0].lstrip("+~")
    return key in groups or "/" in key or "@" in key


def _with_values(cfg, values: Sequence[str]):
    """A copy of a composed config with plain `key=value` overrides applied as Hydra applies them
    after composing (OmegaConf.update with merge); None when one adds or deletes a key (`+k=v`, `~k`),
    which the caller then leaves to a whole composition."""
    parsed = _parsed(values)
    if any(o.is_add() or o.is_delete() or o.is_force_add() for o in parsed):
        return None
    job_cfg = copy.deepcopy(cfg)  # the composition is shared by the jobs that choose the same groups
    for override in parsed:
        OmegaConf.update(job_cfg, override.key_or_group, override.value(), merge=True)
    return job_cfg


JOB_STATES = ("finished", "crashed", "in flight", "to run")


def job_state(run_dir: Path, resume: bool = True) -> str:
    """What `mppi-run` does with a job's directory (see jobs.execute): one of JOB_STATES.

    finished: results.json with an episode (skipped); crashed: only crash rows (run again);
    in flight: a checkpoint of a killed run (continued from it); to run: nothing yet, or resume=false.
    """
    from .jobs import crash_error

    results = run_dir / "results.json"
    if resume and results.exists():
        return "finished" if crash_error(results) is None else "crashed"
    if resume and (run_dir / "checkpoint.pt").exists():
        return "in flight"
    return "to run"


def sweep_plan(overrides: Sequence[str]) -> str:
    """`mppi-run -m OVERRIDES --plan`: each job's state and directory, then the counts, without
    running anything; ConfigError as check_sweep_configs raises it."""
    jobs = _valid_sweep_jobs(overrides, devices_present=False)  # a GPU sweep is planned on any machine
    if not jobs:
        return "mppi-run --plan: this sweep's jobs cannot be listed here (a glob() sweep); Hydra expands it when it runs"
    states = [job_state(run_dir, run.resume) for _, run, run_dir in jobs]
    width = max(map(len, JOB_STATES))
    lines = [f"{state:<{width}}  {run_dir}" for state, (_, _, run_dir) in zip(states, jobs)]
    counts = ", ".join(f"{states.count(s)} {s}" for s in JOB_STATES if s in states)
    roots = sorted({str(run_dir.parent) for _, _, run_dir in jobs})
    lines.append(f"{len(jobs)} jobs in {', '.join(roots)}: {counts}")
    return "\n".join(lines)
