"""Config composition: conf/ (and any config search path) with overrides -> a validated RunConfig.

Outside a Hydra app (notebooks, tests, the sweep checks) `compose_config` composes the same config
`mppi-run` would; `register_configs` puts the typed schemas into Hydra's ConfigStore first.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from omegaconf import DictConfig, OmegaConf

from .config import CONF_DIR, ConfigError, RobotConfig, RunConfig, SamplerConfig, check_overrides, validate_run_config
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
    """Typed, validated RunConfig from a composed Hydra config (raises ConfigError); a user's MJCF
    robot comes resolved (`resolve_robot`), so the run folder's config.yaml records its whole map."""
    run: RunConfig = OmegaConf.to_object(cfg)
    run.robot = resolve_robot(run.robot)
    validate_run_config(run)
    return run


def _file_name(path: Path) -> str:
    """A robot's name from its MJCF file: the stem, or the file's name where the stem names a robot of
    conf/robot/ (Menagerie's go2.xml is not the built-in Go2, and its rows must not pool with it)."""
    return path.name if (CONF_DIR / "robot" / f"{path.stem}.yaml").is_file() else path.stem


def resolve_robot(robot: RobotConfig) -> RobotConfig:
    """A robot read from an MJCF file as a run records it: its map's keys checked (an unknown one is
    refused with the closest valid key, `robots.map_keys.check_map_keys`) and merged in
    (`config.with_robot_map`); named by the map's ``name``, else by the MJCF file's stem, where it
    has conf/robot/mjcf.yaml's placeholder name (`_file_name`); its legs as mapped, those left out
    under their default names; its stand_height read from a standing keyframe
    where the map gives none (`robots.mjcf.standing_height`). Any other robot as it is."""
    import dataclasses
    from pathlib import Path

    from .config import FootConfig, GaitConfig, LegConfig, with_robot_map
    from .robots.map_keys import check_map_keys
    from .robots.mjcf import MjcfMap, load_mjcf, standing_height
    from .robots.robot import MJCF

    if robot.model != MJCF:
        return robot
    given: dict = {}
    if robot.map and Path(robot.map).is_file():
        try:
            given = OmegaConf.to_container(OmegaConf.load(robot.map)) or {}
        except Exception as err:  # YAML's own errors
            raise ConfigError(f"robot.map={robot.map!r}: {str(err).splitlines()[0]}") from None
        try:
            check_map_keys(given, f"robot.map={robot.map!r}", [f.name for f in dataclasses.fields(GaitConfig)])
        except ValueError as err:
            raise ConfigError(str(err)) from None
    if robot.name == MJCF:  # conf/robot/mjcf.yaml's placeholder: the map names the robot, else its file
        file = robot.path or given.get("path")
        robot = dataclasses.replace(robot, name=str(given.get("name") or (_file_name(Path(file)) if file else MJCF)))
    robot = with_robot_map(robot)
    if not robot.path:
        return robot  # building it says what is missing
    try:
        mapping = MjcfMap.from_config(robot)
        spec = load_mjcf(Path(robot.path), mapping)  # a leg left out and not in the file is named here
        height = robot.stand_height if robot.stand_height is not None else standing_height(spec, mapping)[0]
    except ValueError as err:
        raise ConfigError(f"robot.{err}") from None
    legs = {leg: LegConfig(list(m.joints), list(m.actuators) if m.actuators else None,
                           FootConfig(m.foot.site, m.foot.geom, m.foot.body, list(m.foot.offset) if m.foot.offset else None))
            for leg, m in mapping.legs.items()}
    return dataclasses.replace(robot, legs=legs, stand_height=height)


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
