"""A run's robot schema (conf/robot/NAME.yaml, typed `RobotConfig`), the YAML of a robot by name,
a user's MJCF map merged in, and the `Robot` made from it.

The robot package reads a `RobotConfig` by its fields only, so this module may import it and not
the other way round.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional

from omegaconf import MISSING

from ..errors import ConfigError
from ..paths import CONF_DIR


@dataclass
class GaitConfig:
    """One gait's reference parameters (mppi_torch.gait.GaitParams), in a robot's YAML."""

    period_s: float = MISSING  # s, one cycle
    duty_factor: float = MISSING  # stance fraction of the cycle
    swing_height: float = MISSING  # m, foot apex above the stance height
    step_velocity: float = MISSING  # m/s the stance feet move back at
    pair_phase_offset: float = 0.5  # cycles between the FR+RL and FL+RR pairs
    stand_height: Optional[float] = None  # m; None: the robot's stand_height


@dataclass
class FootConfig:
    """Where an MJCF's foot is: one of a site, a geom (its centre), or a body plus an offset in its frame."""

    site: Optional[str] = None
    geom: Optional[str] = None
    body: Optional[str] = None
    offset: Optional[List[float]] = None  # m, with body


@dataclass
class LegConfig:
    """One leg of an MJCF: its joints (hip/abduction, thigh, calf), their actuators, its foot."""

    joints: List[str] = MISSING
    actuators: Optional[List[str]] = None  # None: the one actuator driving each joint
    foot: FootConfig = field(default_factory=FootConfig)


@dataclass
class RobotConfig:
    """The robot (conf/robot/NAME.yaml, mppi_torch.robots): a model and what a model cannot say.

    The control limits, servo gains and link lengths are read from the model; its YAML gives the
    standing height, the gaits, the knot noise, the start keyframe and the initial nominal. An
    MJCF robot (``model: mjcf``) reads ``path``; its ``legs`` (or those of the YAML ``map`` names,
    which fills the fields left unset here) map the file's joints and feet onto the legs.
    """

    name: str = MISSING  # the result rows' robot column
    model: str = MISSING  # "go1", "go2" (built in), "mjcf" (robot.path) or module.function (a builder)
    path: Optional[str] = None  # model mjcf: the MJCF file
    map: Optional[str] = None  # model mjcf: a YAML of these fields (legs, gaits, ...) for the file
    trunk: Optional[str] = None  # model mjcf: the floating base body (None: the free joint's)
    legs: Dict[str, LegConfig] = field(default_factory=dict)  # model mjcf: FL, FR, RL, RR (left out: FL_hip_joint, ...)
    servo_gains: Optional[List[float]] = None  # model mjcf: [kp, kv] of the servos (needed for torque motors)
    stand_height: Optional[float] = None  # m, foot below the abduction joints while standing
    start_keyframe: Optional[str] = None
    initial_nominal: Optional[List[float]] = None  # one leg's hip, thigh, calf (rad); the hip mirrored on the right
    gaits: Dict[str, GaitConfig] = field(default_factory=dict)
    noise_sigma: Dict[str, List[float]] = field(default_factory=dict)  # gait -> knot noise, hip, thigh, calf


DEFAULT_ROBOT = "go1"  # conf/robot/<name>.yaml of a run that names none (and of runs from before robots)


def robot_config(name: str = DEFAULT_ROBOT) -> RobotConfig:
    """The RobotConfig of conf/robot/NAME.yaml."""
    from omegaconf import OmegaConf

    path = CONF_DIR / "robot" / f"{name}.yaml"
    if not path.is_file():
        raise ConfigError(f"robot={name!r}; valid: {sorted(p.stem for p in path.parent.glob('*.yaml'))}")
    return OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(RobotConfig), OmegaConf.load(path)))


def with_robot_map(robot: RobotConfig) -> RobotConfig:
    """``robot`` with the fields it leaves unset filled from the YAML its ``map`` names (a relative
    ``path`` there is relative to that YAML); ``robot`` itself when it names none."""
    from omegaconf import OmegaConf

    if not robot.map:
        return robot
    path = Path(robot.map)
    if not path.is_file():
        raise ConfigError(f"robot.map={robot.map!r}: no such file")
    try:
        mapped = OmegaConf.merge(OmegaConf.structured(RobotConfig), OmegaConf.load(path))
    except Exception as err:  # omegaconf's validation errors: an unknown key, a wrong type
        raise ConfigError(f"robot.map={robot.map!r}: {str(err).splitlines()[0]}") from None
    if mapped.path and not Path(mapped.path).is_absolute():
        mapped.path = str(path.parent / mapped.path)
    given = OmegaConf.to_container(OmegaConf.structured(robot))
    given = {k: v for k, v in given.items() if v not in (None, {}, []) and k != "map"}
    merged = OmegaConf.to_object(OmegaConf.merge(mapped, given))
    merged.map = None
    return merged


def build_robot(robot: RobotConfig | None = None) -> Any:
    """The `mppi_torch.robots.Robot` of a robot config (default: conf/robot/go1.yaml's), made once;
    ConfigError naming the bad value (``robot.legs.FL.joints: ...``)."""
    from . import make_robot

    robot = with_robot_map(robot if robot is not None else robot_config())
    try:
        return make_robot(robot)
    except ValueError as err:
        raise ConfigError(f"robot.{err}") from None

