"""Periodic gait references: joint targets from foot trajectories and analytic leg IK.

Leg kinematics (one leg, coordinates relative to the abduction joint, trunk frame)::

    p_foot = Rx(q_hip) @ ([0, s*l, 0] + Ry(q_thigh) @ ([0, 0, -L1] + Ry(q_calf) @ [0, 0, -L2]))

with ``s`` = +1 for left legs and -1 for right legs, ``l`` = HIP_LATERAL,
``L1`` = THIGH_LENGTH, ``L2`` = CALF_LENGTH. ``Ry(t) @ [0, 0, -L] = [-L sin t, 0, -L cos t]``.

Gait tables have one row per control step (``dt``) and 24 columns: 12 joint
angles then 12 joint rates, both in actuator order (FR, FL, RR, RL) x (hip, thigh, calf).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from mppi_torch.robots.go1 import CALF_LENGTH, CTRL_MIN, HIP_LATERAL, LEG_NAMES, THIGH_LENGTH

_THIGH_LOWER = CTRL_MIN[1]

# Diagonal trot pairing: FR+RL in phase, FL+RR half a period later.
_PAIR_A = ("FR", "RL")


def _check_side(side_sign: float) -> float:
    if side_sign not in (1, -1):
        raise ValueError(f"side_sign={side_sign!r} is not valid; choose +1 (left leg) or -1 (right leg)")
    return float(side_sign)


def leg_fk(q_leg: np.ndarray, side_sign: float) -> np.ndarray:
    """Foot-centre position for one leg.

    Args:
        q_leg: (..., 3) joint angles (hip, thigh, calf) in rad.
        side_sign: +1 for left legs, -1 for right legs.

    Returns:
        (..., 3) foot centre relative to the abduction joint, trunk frame (m).
    """
    s = _check_side(side_sign)
    q = np.asarray(q_leg, dtype=np.float64)
    if q.shape[-1] != 3:
        raise ValueError(f"q_leg has shape {q.shape}; last axis must be 3 (hip, thigh, calf)")
    q0, q1, q2 = q[..., 0], q[..., 1], q[..., 2]
    # Sagittal-plane foot position in the (rotated) hip frame.
    px = -THIGH_LENGTH * np.sin(q1) - CALF_LENGTH * np.sin(q1 + q2)
    pz = -THIGH_LENGTH * np.cos(q1) - CALF_LENGTH * np.cos(q1 + q2)
    py = s * HIP_LATERAL
    c0, s0 = np.cos(q0), np.sin(q0)
    return np.stack([px, py * c0 - pz * s0, py * s0 + pz * c0], axis=-1)


def leg_ik(foot_pos: np.ndarray, side_sign: float) -> np.ndarray:
    """Analytic inverse kinematics for one leg (knee-backward branch, calf < 0).

    Unreachable targets are projected onto the workspace boundary rather than
    rejected, so a planner never sees NaNs.

    Args:
        foot_pos: (..., 3) foot centre relative to the abduction joint, trunk frame (m).
        side_sign: +1 for left legs, -1 for right legs.

    Returns:
        (..., 3) joint angles (hip, thigh, calf) in rad.
    """
    s = _check_side(side_sign)
    p = np.asarray(foot_pos, dtype=np.float64)
    if p.shape[-1] != 3:
        raise ValueError(f"foot_pos has shape {p.shape}; last axis must be 3 (x, y, z)")
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    ly = s * HIP_LATERAL

    # Abduction: the hip frame's (y, z) = (ly, pz) is rotated onto the target (y, z).
    pz = -np.sqrt(np.maximum(y * y + z * z - HIP_LATERAL**2, 0.0))
    q0 = np.arctan2(ly * z - pz * y, ly * y + pz * z)

    # Two-link planar chain in the thigh's x-z plane.
    d2 = x * x + pz * pz
    cos_knee = (d2 - THIGH_LENGTH**2 - CALF_LENGTH**2) / (2.0 * THIGH_LENGTH * CALF_LENGTH)
    q2 = -np.arccos(np.clip(cos_knee, -1.0, 1.0))
    q1 = np.arctan2(-x, -pz) - np.arctan2(CALF_LENGTH * np.sin(q2), THIGH_LENGTH + CALF_LENGTH * np.cos(q2))
    # The thigh range spans < 2*pi, so wrapping into [lower, lower + 2*pi) picks the
    # representative the joint can actually reach (e.g. 4 rad rather than -2.28).
    q1 = np.mod(q1 - _THIGH_LOWER, 2.0 * np.pi) + _THIGH_LOWER
    return np.stack([q0, q1, q2], axis=-1)


@dataclass(frozen=True)
class GaitParams:
    """Diagonal-pair periodic gait.

    Attributes:
        name: gait identifier (config value).
        period_s: full gait cycle (s).
        duty_factor: stance fraction of the cycle, in (0, 1).
        swing_height: foot apex above the stance height (m).
        step_velocity: forward body speed the stance feet move backward at (m/s).
        stand_height: foot centre below the abduction joint during stance (m).
        pair_phase_offset: phase lag of the FL+RR pair relative to FR+RL (cycles).
        dt: table sample period (s).
    """

    name: str
    period_s: float
    duty_factor: float
    swing_height: float
    step_velocity: float
    stand_height: float = 0.27
    pair_phase_offset: float = 0.5
    dt: float = 0.01

    def __post_init__(self) -> None:
        if not self.period_s > 0:
            raise ValueError(f"period_s={self.period_s!r} must be > 0")
        if not 0.0 < self.duty_factor < 1.0:
            raise ValueError(f"duty_factor={self.duty_factor!r} must be in (0, 1)")
        if not self.swing_height >= 0:
            raise ValueError(f"swing_height={self.swing_height!r} must be >= 0")
        if not 0.0 < self.stand_height < THIGH_LENGTH + CALF_LENGTH:
            raise ValueError(
                f"stand_height={self.stand_height!r} must be in (0, {THIGH_LENGTH + CALF_LENGTH})"
            )
        if not self.dt > 0:
            raise ValueError(f"dt={self.dt!r} must be > 0")
        if self.period_steps < 2:
            raise ValueError(f"period_s={self.period_s!r} with dt={self.dt!r} gives fewer than 2 rows")

    @property
    def period_steps(self) -> int:
        """Rows in the gait table, P = round(period_s / dt)."""
        return int(round(self.period_s / self.dt))


GAITS: dict[str, GaitParams] = {
    g.name: g
    for g in (
        GaitParams("in_place", period_s=0.5, duty_factor=0.68, swing_height=0.10, step_velocity=0.0),
        GaitParams("walk_fast", period_s=0.5, duty_factor=0.68, swing_height=0.10, step_velocity=0.1),
        GaitParams("walk", period_s=0.74, duty_factor=0.70, swing_height=0.10, step_velocity=0.1),
        GaitParams("trot", period_s=0.74, duty_factor=0.70, swing_height=0.15, step_velocity=0.5),
    )
}


def get_gait(name: str, overrides: Mapping[str, Any] | None = None) -> GaitParams:
    """Look up a default gait by name, optionally replacing some fields.

    Raises:
        ValueError: unknown gait name or unknown override field.
    """
    if name not in GAITS:
        raise ValueError(f"unknown gait {name!r}; choose one of {sorted(GAITS)}")
    params = GAITS[name]
    if overrides:
        fields = {f.name for f in dataclasses.fields(GaitParams)} - {"name"}
        bad = sorted(set(overrides) - fields)
        if bad:
            raise ValueError(f"unknown gait override(s) {bad}; valid fields are {sorted(fields)}")
        params = dataclasses.replace(params, **dict(overrides))
    return params


def foot_trajectory(params: GaitParams, leg_phase: np.ndarray, side_sign: float) -> np.ndarray:
    """Foot-centre targets relative to the abduction joint.

    Args:
        params: gait parameters.
        leg_phase: (N,) phase of this leg in cycles, [0, 1); stance starts at 0.
        side_sign: +1 left, -1 right.

    Returns:
        (N, 3) foot positions (m), trunk frame.
    """
    s = _check_side(side_sign)
    phi = np.mod(np.asarray(leg_phase, dtype=np.float64), 1.0)
    duty = params.duty_factor
    # Stride uses the table's effective period P*dt so stance feet move at exactly step_velocity.
    stride = params.step_velocity * duty * params.period_steps * params.dt

    stance = phi < duty
    u = np.where(stance, phi / duty, 0.0)
    w = np.where(stance, 0.0, (phi - duty) / (1.0 - duty))
    # Cosine easing / bump: zero foot velocity at lift-off and touch-down.
    x_swing = -stride / 2 + stride * (1.0 - np.cos(np.pi * w)) / 2
    z_swing = params.swing_height * (1.0 - np.cos(2.0 * np.pi * w)) / 2
    x = np.where(stance, stride / 2 - stride * u, x_swing)
    z = -params.stand_height + np.where(stance, 0.0, z_swing)
    y = np.full_like(x, s * HIP_LATERAL)
    return np.stack([x, y, z], axis=-1)


def _leg_phase_offset(leg: str, params: GaitParams) -> float:
    return 0.0 if leg in _PAIR_A else params.pair_phase_offset


@functools.lru_cache(maxsize=64)
def _gait_table_cached(params: GaitParams) -> np.ndarray:
    P = params.period_steps
    base = np.arange(P, dtype=np.float64) / P
    q = np.empty((P, 12))
    for i, leg in enumerate(LEG_NAMES):
        side = 1.0 if leg[1] == "L" else -1.0
        feet = foot_trajectory(params, base + _leg_phase_offset(leg, params), side)
        q[:, 3 * i : 3 * i + 3] = leg_ik(feet, side)
    # Periodic central differences: the table wraps, so row 0's neighbour is row P-1.
    qdot = (np.roll(q, -1, axis=0) - np.roll(q, 1, axis=0)) / (2.0 * params.dt)
    table = np.concatenate([q, qdot], axis=1)
    table.setflags(write=False)
    return table


def make_gait_table(params: GaitParams) -> np.ndarray:
    """Joint reference table for one gait cycle.

    Returns:
        (P, 24) float64, read-only (cached per ``params``): columns 0..11 joint
        angles, 12..23 joint rates, actuator order. Row k is time k*dt.
    """
    return _gait_table_cached(params)


class GaitReference:
    """Cyclic lookup into a gait table; the caller owns the phase counter."""

    def __init__(self, table: np.ndarray, dt: float = 0.01) -> None:
        """Args: table (P, 24) as from :func:`make_gait_table`; dt row period (s)."""
        table = np.asarray(table, dtype=np.float64)
        if table.ndim != 2 or table.shape[1] != 24 or table.shape[0] < 1:
            raise ValueError(f"table has shape {table.shape}; expected (P, 24) with P >= 1")
        self.table = table
        self.dt = float(dt)

    @classmethod
    def from_params(cls, params: GaitParams) -> "GaitReference":
        return cls(make_gait_table(params), params.dt)

    @classmethod
    def from_name(cls, name: str, overrides: Mapping[str, Any] | None = None) -> "GaitReference":
        return cls.from_params(get_gait(name, overrides))

    @property
    def period_steps(self) -> int:
        """P, rows per cycle."""
        return self.table.shape[0]

    def window(self, phase: int, H: int, stride: int = 1) -> np.ndarray:
        """Rows ``(phase + stride * arange(H)) % P`` -> (H, 24): the references of H planning steps
        that each span ``stride`` control steps."""
        if H < 0:
            raise ValueError(f"H={H!r} must be >= 0")
        idx = (int(phase) + int(stride) * np.arange(H)) % self.period_steps
        return self.table[idx]

    def q(self, phase: int) -> np.ndarray:
        """(12,) joint angles at ``phase``."""
        return self.table[int(phase) % self.period_steps, :12]

    def qdot(self, phase: int) -> np.ndarray:
        """(12,) joint rates at ``phase``."""
        return self.table[int(phase) % self.period_steps, 12:]
