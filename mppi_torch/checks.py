"""The value rules every field of a composed run config obeys, checked in one walk over it.

`check_values` walks a RunConfig as the dataclass tree it is -- its group schemas, their nested
schemas, the lists (waypoints, batch_samplers), the mappings (robot gaits, task noise_sigma, the
open ``params`` of a sampler, an optimizer or a terrain kind) -- and refuses, naming the key,

- a float that is not finite (NaN, +-inf), in any field, unless the field opts out with
  ``dataclasses.field(metadata={"finite": False})`` and says in its comment what inf or NaN means
  there (no field does today: 0 or null is how a setting says "off" or "the default");
- a number outside its field's range in `RANGES` (a tilt in (0, 90] degrees, a probability in
  [0, 1], a count >= 1), in one line with the key, the value and the range.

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
import math
from dataclasses import dataclass
from typing import Any, Mapping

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
    "RobotConfig.stand_height": Range(0, None, low_open=True, unit="(m)"),
    "RobotConfig.servo_gains": NON_NEGATIVE,
    "RobotConfig.noise_sigma": NON_NEGATIVE,
    "GaitConfig.period_s": Range(0, None, low_open=True, unit="(s)"),
    "GaitConfig.duty_factor": Range(0, 1, low_open=True, high_open=True, unit="(the stance fraction)"),
    "GaitConfig.swing_height": Range(0, None, unit="(m)"),
    "GaitConfig.pair_phase_offset": Range(0, 1, unit="(cycles)"),
    "GaitConfig.stand_height": Range(0, None, low_open=True, unit="(m)"),
    "WaypointConfig.position": Range(unit="(m)"),
    "DisturbanceSettings.friction_scale": POSITIVE,
    "DisturbanceSettings.payload_mass": Range(0, None, unit="(kg)"),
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
            _walk(getattr(value, f.name), child, field_range(type(value), f.name), f.metadata.get("finite", True))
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
    elif rng is not None and math.isfinite(value) and value not in rng:
        kind = "an integer" if isinstance(value, int) else "a number"
        raise ValueError(f"{key}={value} must be {kind} {rng.text()}")
