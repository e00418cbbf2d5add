"""Config composition: conf/ (and any config search path) with overrides -> a validated RunConfig.

Outside a Hydra app (notebooks, tests, the sweep checks) `compose_config` composes the same config
`mppi-run` would; `register_configs` puts the typed schemas into Hydra's ConfigStore first.
"""

from __future__ import annotations

from typing import Any, Sequence

from omegaconf import DictConfig, OmegaConf

from .config import CONF_DIR, ConfigError, RunConfig, SamplerConfig, check_overrides, validate_run_config
from .rows import DIRNAME_EXCLUDED_KEYS
from .type_errors import type_error_line


def register_configs() -> None:
    """Put the schemas into Hydra's ConfigStore (called by the app and by composing, not at import).

    ``run_schema`` types the whole run (its task, sampler, backend fields are the typed groups; a
    schema stored inside a group would be offered, and accepted, as one of the group's options).
    ``run_dirnames`` sets which override keys stay out of a sweep's run directory names, from the
    one list of them (`mppi_torch.rows.DIRNAME_EXCLUDED_KEYS`); conf/config.yaml's defaults name both.
    """
    from hydra.core.config_store import ConfigStore

    store = ConfigStore.instance()
    store.store(name="run_schema", node=RunConfig)
    store.store(name="run_dirnames", package="_global_",
                node={"hydra": {"job": {"config": {"override_dirname": {"exclude_keys": list(DIRNAME_EXCLUDED_KEYS)}}}}})


def to_run_config(cfg: DictConfig) -> RunConfig:
    """Typed, validated RunConfig from a composed Hydra config (raises ConfigError)."""
    run: RunConfig = OmegaConf.to_object(cfg)
    validate_run_config(run)
    return run


def config_groups() -> list[str]:
    """The config groups under conf/ (task, sampler, method, experiment, ...)."""
    return sorted(p.name for p in CONF_DIR.iterdir() if p.is_dir())


def compose_config(overrides: Sequence[str] = ()) -> RunConfig:
    """Compose conf/ with overrides outside a Hydra app (notebooks, tests) -> validated RunConfig.

    A ``hydra.searchpath=[pkg://their_pkg.conf]`` or ``[file:///their/conf]`` override adds the
    config groups found there (a plug-in's sampler, a task of one's own), as on `mppi-run`'s command line.
    """
    from hydra import compose, initialize_config_dir

    register_configs()
    check_overrides(overrides, config_groups())
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        try:
            composed = compose(config_name="config", overrides=list(overrides))
        except Exception as err:  # Hydra's own errors; a type error of the schema is said in one line
            line = type_error_line(err, RunConfig)
            if line is None:
                raise
            raise ConfigError(line) from None
        return to_run_config(composed)


def sampler_config(name: str, **values: Any) -> SamplerConfig:
    """The SamplerConfig of conf/sampler/NAME.yaml with `values` set on it, e.g.
    ``sampler_config("cubic", num_knots=8)`` for a batch of methods built in Python."""
    path = CONF_DIR / "sampler" / f"{name}.yaml"
    if not path.is_file():
        names = sorted(p.stem for p in (CONF_DIR / "sampler").glob("*.yaml"))
        raise ConfigError(f"no sampler config {name!r} in {CONF_DIR / 'sampler'}; choose one of {names}")
    merged = OmegaConf.merge(OmegaConf.structured(SamplerConfig), OmegaConf.load(path), values)
    return OmegaConf.to_object(merged)
