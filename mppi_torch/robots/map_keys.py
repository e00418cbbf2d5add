"""The keys of an MJCF robot's map (``robot.map=MAP.yaml``, :mod:`mppi_torch.robots.mjcf`): every
one, in one place, with what it gives (docs/robot-map.md says more of each), and the check that
refuses any other in one line, with the closest valid key."""

from __future__ import annotations

import difflib
from typing import Any

MAP_KEYS: dict[str, str] = {
    "name": "the robot's name in the rows' robot column, the method label and the run folder (default: the MJCF file's stem)",
    "path": "the MJCF file, relative to the map's folder (or robot.path=FILE.xml on the command line)",
    "legs": "FL, FR, RL, RR -> {joints, actuators, foot}; a leg left out is looked for under the default names",
    "trunk": "the floating base body (default: the body of the file's one free joint)",
    "servo_gains": "[kp, kv] of the servos, needed when the file's actuators are torque motors",
    "stand_height": "m, the foot centre below the hip (abduction) joint while standing (default: from a standing keyframe)",
    "start_keyframe": "the file's keyframe an episode starts from (a crouch)",
    "initial_nominal": "one leg's hip, thigh, calf (rad; the hip mirrored on the right legs) or 12 values: the first nominal",
    "gaits": "gait name -> {period_s, duty_factor, swing_height, step_velocity, pair_phase_offset, stand_height}",
    "noise_sigma": "gait name -> the knot noise (rad) of hip, thigh, calf (or 12 values)",
}
LEG_KEYS: dict[str, str] = {
    "joints": "[hip (abduction), thigh, calf]: the file's hinge joints",
    "actuators": "[hip, thigh, calf]: the file's actuators driving them (default: the one actuator on each joint)",
    "foot": "one of {site}, {geom} or {body, offset}: where the foot is",
}
FOOT_KEYS: dict[str, str] = {
    "site": "a site at the foot centre",
    "geom": "the foot's collision geom (its centre is the foot point)",
    "body": "the body the foot is on (with offset)",
    "offset": "[x, y, z] m: the foot centre in the body's frame (with body)",
}


def _unknown_key(where: str, key: Any, valid: Any) -> ValueError:
    close = difflib.get_close_matches(str(key), list(valid), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return ValueError(f"{where} has an unknown key {key!r}{hint}; the keys are {list(valid)}")


def check_map_keys(data: Any, where: str, gait_keys: Any = ()) -> None:
    """Refuse a key a map may not hold (ValueError, one line with the closest valid key): the map's
    own (`MAP_KEYS`), a leg's (`LEG_KEYS`), a foot's (`FOOT_KEYS`), a gait's (`gait_keys`, the
    gait schema's fields). `where` names the map in the message."""
    if not isinstance(data, dict):
        raise ValueError(f"{where} must hold a mapping of the keys {list(MAP_KEYS)}, got {type(data).__name__}")
    for key in data:
        if key not in MAP_KEYS:
            raise _unknown_key(where, key, MAP_KEYS)
    for leg, given in (data.get("legs") or {}).items():
        for key in given or {}:
            if key not in LEG_KEYS:
                raise _unknown_key(f"{where} legs.{leg}", key, LEG_KEYS)
        for key in (given or {}).get("foot") or {}:
            if key not in FOOT_KEYS:
                raise _unknown_key(f"{where} legs.{leg}.foot", key, FOOT_KEYS)
    if gait_keys:
        for gait, given in (data.get("gaits") or {}).items():
            for key in given or {}:
                if key not in gait_keys:
                    raise _unknown_key(f"{where} gaits.{gait}", key, gait_keys)
