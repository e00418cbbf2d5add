"""The value rules every field of a composed run config obeys, checked in one walk over it.

`check_values` walks a RunConfig as the dataclass tree it is -- its group schemas, their nested
schemas, the lists (waypoints, batch_samplers), the mappings (robot gaits, task noise_sigma, the
open ``params`` of a sampler, an optimizer or a terrain kind) -- and refuses, naming the key,

- a float that is not finite (NaN, +-inf), in any field, unless the field opts out with
  ``dataclasses.field(metadata={"finite": False})`` and says in its comment what inf or NaN means
  there (no field does today: 0 or null is how a setting says "off" or "the default");
- a number outside its field's range in `RANGES` (a tilt in (0, 90] degrees, a probability in
  [0, 1], a count >= 1), in one line with the key, the value and the range; an integer that does
  not fit an int64; a list of another length than `LENGTHS` gives its field.

Finiteness is a rule of the schema's types, so a field added later is covered without an entry
here. `RANGES` holds the ranges that are a field's own; a bound that depends on other fields
(2 <= K <= H, the control period against the timesteps) or whose message says more than a range
(N, lambda, sigma_scale, ...) stays with the other checks of `validate_run_config`, in the
sampler, optimizer and terrain classes, and in `mppi_torch.gait`, which all run after this walk.
A huge but finite value inside its range is valid (a temperature of 1e-320 or 1e300 runs).

Raises `ValueError`; `validate_run_config` reports it as a ConfigError.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import typing
from dataclasses import dataclass
from typing import Any, Mapping

INT64 = (-(2**63), 2**63 - 1)  # every integer setting fits the int64 of numpy and torch
INT32_MAX = 2**31 - 1  # MuJoCo's (and MuJoCo Warp's) integers are C ints
SEED_MAX = 2**63 - 1  # the largest seed torch.Generator.manual_seed and numpy's SeedSequence both take


@dataclass(frozen=True)
class Range:
    """A closed, open or half-open interval of valid values; None: unbounded on that side."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    unit: str = ""  # said after the range in messages: "(degrees)"

    def __contains__(self, value: float) -> bool:
        if self.low is not None and not (value > self.low if self.low_open else value >= self.low):
            return False
        return self.high is None or (value < self.high if self.high_open else value <= self.high)

    def text(self) -> str:
        """The range as messages say it: '>= 0', '> 0', 'in (0, 90]'."""
        low, high = (str(b) if b is None or isinstance(b, int) else f"{b:g}" for b in (self.low, self.high))
        if self.high is None:
            bound = "" if self.low is None else f"{'>' if self.low_open else '>='} {low}"
        elif self.low is None:
            bound = f"{'<' if self.high_open else '<='} {high}"
        else:
            bound = f"in {'(' if self.low_open else '['}{low}, {high}{')' if self.high_open else ']'}"
        return f"{bound} {self.unit}".strip()


POSITIVE = Range(0, None, low_open=True)
NON_NEGATIVE = Range(0, None)

# "Schema.field" -> its range: the field's value, or each number in it when it holds a list or a
# mapping (cost weights, gains, sigmas). Keyed by the schema class's name, so a SamplerConfig in
# batch_samplers gets the ranges of the run's sampler.
RANGES: Mapping[str, Range] = {
    "RunConfig.seed": Range(0, SEED_MAX),
    # the deprecated place of MPPI's temperature (optimizer.params.temperature), refused under its own name
    "MPPISettings.temperature": Range(0, None, low_open=True, unit="(MPPI's temperature lambda)"),
    "TaskConfig.fall_tilt_deg": Range(0, 90, low_open=True, unit="(degrees of trunk tilt)"),
    "TaskConfig.orientation_min_distance": Range(0, None, unit="(m)"),
    "CostWeightsConfig.position_l1": NON_NEGATIVE,
    "CostWeightsConfig.orientation": NON_NEGATIVE,
    "CostWeightsConfig.joint_position": NON_NEGATIVE,
    "CostWeightsConfig.base_linear_velocity": NON_NEGATIVE,
    "CostWeightsConfig.base_angular_velocity": NON_NEGATIVE,
    "CostWeightsConfig.joint_velocity": NON_NEGATIVE,
    "CostWeightsConfig.torque": NON_NEGATIVE,
    "CostWeightsConfig.torque_kp": NON_NEGATIVE,
    "CostWeightsConfig.torque_kd": NON_NEGATIVE,
    "ModelConfig.impratio": Range(0, None, low_open=True, unit="(the frictional-to-normal impedance ratio)"),
    "ModelConfig.terrain_friction": NON_NEGATIVE,
    # a second per physics or control step is already no simulation of a legged robot
    "ModelConfig.timestep": Range(None, 1, unit="(s)"),
    "TaskConfig.control_period": Range(None, 1, unit="(s)"),
    "ModelConfig.solver_iterations": Range(None, INT32_MAX),
    "ModelConfig.ls_iterations": Range(None, INT32_MAX),
    "BackendConfig.nconmax": Range(None, INT32_MAX),
    "BackendConfig.njmax": Range(None, INT32_MAX),
    "RobotConfig.stand_height": Range(0, None, low_open=True, unit="(m)"),
    "RobotConfig.servo_gains": NON_NEGATIVE,
    "RobotConfig.noise_sigma": NON_NEGATIVE,
    "GaitConfig.period_s": Range(0, 10, low_open=True, unit="(s, one cycle)"),
    "GaitConfig.duty_factor": Range(0, 1, low_open=True, high_open=True, unit="(the stance fraction)"),
    "GaitConfig.swing_height": Range(0, None, unit="(m)"),
    "GaitConfig.pair_phase_offset": Range(0, 1, unit="(cycles)"),
    "GaitConfig.stand_height": Range(0, None, low_open=True, unit="(m)"),
    "WaypointConfig.position": Range(unit="(m)"),
    "DisturbanceSettings.friction_scale": POSITIVE,
    "DisturbanceSettings.payload_mass": Range(0, None, unit="(kg)"),
}

# "Schema.field" -> the number of values a list field holds (what it gives one value each)
LENGTHS: Mapping[str, tuple[int, str]] = {
    "CostWeightsConfig.position_l1": (3, "x, y, z"),
    "CostWeightsConfig.base_linear_velocity": (3, "x, y, z in the body frame"),
    "CostWeightsConfig.base_angular_velocity": (3, "x, y, z in the body frame"),
    "ModelConfig.override_solref": (2, "timeconst, dampratio"),
    "RobotConfig.servo_gains": (2, "kp, kv"),
}


def check_values(cfg: Any, mapped_robot: Any = None) -> None:
    """Walk a RunConfig (or any schema dataclass) and raise ValueError at the first value that
    breaks the rules above, naming its key. mapped_robot: the robot with the fields its
    ``robot.map`` YAML fills (config.with_robot_map); its values are checked as well."""
    _walk(cfg, "", None, True)
    if mapped_robot is not None and mapped_robot is not getattr(cfg, "robot", None):
        try:
            _walk(mapped_robot, "robot", None, True)
        except ValueError as err:
            raise ValueError(f"{err} (from robot.map={cfg.robot.map})") from None


def field_range(schema: type, name: str) -> Range | None:
    """The range of a schema's field (None: any finite value)."""
    return RANGES.get(f"{schema.__name__}.{name}")


def _walk(value: Any, key: str, rng: Range | None, finite: bool) -> None:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            child = f"{key}.{f.name}" if key else f.name
            length = LENGTHS.get(f"{type(value).__name__}.{f.name}")
            item = getattr(value, f.name)
            if length is not None and isinstance(item, (list, tuple)) and len(item) != length[0]:
                raise ValueError(f"{child}={list(item)} must have {length[0]} values ({length[1]})")
            _walk(item, child, field_range(type(value), f.name), f.metadata.get("finite", True))
        _check_params_types(value, key)
    elif isinstance(value, Mapping):
        for name, item in value.items():
            _walk(item, f"{key}.{name}", rng, finite)
    elif isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            _walk(item, f"{key}[{i}]", rng, finite)
    elif isinstance(value, bool) or not isinstance(value, (int, float)):
        return  # strings, None (a field's "unset"), flags
    elif isinstance(value, float) and not math.isfinite(value) and finite:
        raise ValueError(f"{key}={value} must be a finite number{' ' + rng.text() if rng and rng.text() else ''}")
    elif isinstance(value, int) and not INT64[0] <= value <= INT64[1]:
        raise ValueError(f"{key}={value} must be an integer {(rng or Range(*INT64)).text()}")
    elif rng is not None and math.isfinite(value) and value not in rng:
        kind = "an integer" if isinstance(value, int) else "a number"
        raise ValueError(f"{key}={value} must be {kind} {rng.text()}")


def _check_params_types(node: Any, key: str) -> None:
    """The open ``params`` of a sampler or optimizer config against the scalar types its class's
    constructor declares (``elite_fraction: float``): a string for a number is refused here, by
    name, rather than by the comparison it breaks inside the class."""
    from .type_errors import override_text, type_phrase, value_fits

    params, target = getattr(node, "params", None), getattr(node, "_target_", None)
    if not params or not isinstance(target, str):
        return
    cls = _params_class(type(node).__name__, target)
    if cls is None:
        return
    try:
        hints = typing.get_type_hints(cls.__init__)
    except Exception:  # a plug-in's annotations that do not resolve: its own checks judge
        return
    defaults = {name: p.default for name, p in inspect.signature(cls.__init__).parameters.items()}
    for name, value in params.items():
        if name in hints and not value_fits(value, hints[name]):
            example = defaults.get(name, inspect.Parameter.empty)
            shown = "" if example in (inspect.Parameter.empty, None) else f", e.g. {key}.params.{name}={override_text(example)}"
            raise ValueError(f"{key}.params.{name}={override_text(value)} must be {type_phrase(hints[name])}{shown}")


def _params_class(schema: str, target: str) -> type | None:
    """The class a SamplerConfig's or OptimizerConfig's _target_ names; None for other schemas and
    unknown names (validate_run_config reports those)."""
    if schema == "SamplerConfig":
        from .samplers import sampler_class as resolve
    elif schema == "OptimizerConfig":
        from .optimizers import optimizer_class as resolve
    else:
        return None
    try:
        return resolve(target)
    except ValueError:
        return None
