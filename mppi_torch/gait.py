"""Periodic gait references: joint targets from foot trajectories and analytic leg IK.

Leg kinematics (one leg, coordinates relative to the abduction joint, trunk frame)::

    p_foot = Rx(q_hip) @ ([0, s*l, 0] + Ry(q_thigh) @ ([0, 0, -L1] + Ry(q_calf) @ [0, 0, -L2]))

with ``s`` = +1 for left legs and -1 for right legs, ``l`` = hip_lateral,
``L1`` = thigh_length, ``L2`` = calf_length of the leg's :class:`LegKinematics` (a robot's,
:class:`mppi_torch.robots.Robot`). ``Ry(t) @ [0, 0, -L] = [-L sin t, 0, -L cos t]``.

Gait tables have one row per control step (``dt``) and 24 columns: 12 joint angles then 12
joint rates, both in the robot's joint order (its legs as its model declares them, each leg
hip, thigh, calf).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

LEG_NAMES: tuple[str, ...] = ("FL", "FR", "RL", "RR")  # front/rear x left/right: a quadruped's legs
JOINT_KINDS: tuple[str, ...] = ("hip", "thigh", "calf")  # abduction, hip flexion, knee: each leg's joints

# Diagonal trot pairing: FR+RL in phase, FL+RR half a period later.
_PAIR_A = ("FR", "RL")


@dataclass(frozen=True)
class LegKinematics:
    """One leg as the IK sees it (module docstring): its name and lengths (m), and the thigh
    joint's lower limit (rad), which picks the IK's representative angle."""

    name: str
    hip_lateral: float
    thigh_length: float
    calf_length: float
    thigh_lower: float

    def __post_init__(self) -> None:
        if self.name not in LEG_NAMES:
            raise ValueError(f"leg name={self.name!r} is not valid; choose one of {LEG_NAMES}")
        for field_name in ("hip_lateral", "thigh_length", "calf_length"):
            if not getattr(self, field_name) > 0:
                raise ValueError(f"leg {self.name}: {field_name}={getattr(self, field_name)!r} must be > 0")

    @property
    def side(self) -> float:
        """+1 for a left leg, -1 for a right one."""
        return 1.0 if self.name[1] == "L" else -1.0

    @property
    def reach(self) -> float:
        """The longest distance from the thigh joint to the foot (m)."""
        return self.thigh_length + self.calf_length


def leg_fk(q_leg: np.ndarray, leg: LegKinematics) -> np.ndarray:
    """Foot-centre position for one leg.

    Args:
        q_leg: (..., 3) joint angles (hip, thigh, calf) in rad.
        leg: the leg's kinematics.

    Returns:
        (..., 3) foot centre relative to the abduction joint, trunk frame (m).
    """
    q = np.asarray(q_leg, dtype=np.float64)
    if q.shape[-1] != 3:
        raise ValueError(f"q_leg has shape {q.shape}; last axis must be 3 (hip, thigh, calf)")
    q0, q1, q2 = q[..., 0], q[..., 1], q[..., 2]
    L1, L2 = leg.thigh_length, leg.calf_length
    # Sagittal-plane foot position in the (rotated) hip frame.
    px = -L1 * np.sin(q1) - L2 * np.sin(q1 + q2)
    pz = -L1 * np.cos(q1) - L2 * np.cos(q1 + q2)
    py = leg.side * leg.hip_lateral
    c0, s0 = np.cos(q0), np.sin(q0)
    return np.stack([px, py * c0 - pz * s0, py * s0 + pz * c0], axis=-1)


def leg_ik(foot_pos: np.ndarray, leg: LegKinematics) -> np.ndarray:
    """Analytic inverse kinematics for one leg (knee-backward branch, calf < 0).

    Unreachable targets are projected onto the workspace boundary rather than
    rejected, so a planner never sees NaNs.

    Args:
        foot_pos: (..., 3) foot centre relative to the abduction joint, trunk frame (m).
        leg: the leg's kinematics.

    Returns:
        (..., 3) joint angles (hip, thigh, calf) in rad.
    """
    p = np.asarray(foot_pos, dtype=np.float64)
    if p.shape[-1] != 3:
        raise ValueError(f"foot_pos has shape {p.shape}; last axis must be 3 (x, y, z)")
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    lateral, L1, L2 = leg.hip_lateral, leg.thigh_length, leg.calf_length
    ly = leg.side * lateral

    # Abduction: the hip frame's (y, z) = (ly, pz) is rotated onto the target (y, z).
    pz = -np.sqrt(np.maximum(y * y + z * z - lateral**2, 0.0))
    q0 = np.arctan2(ly * z - pz * y, ly * y + pz * z)

    # Two-link planar chain in the thigh's x-z plane.
    d2 = x * x + pz * pz
    cos_knee = (d2 - L1**2 - L2**2) / (2.0 * L1 * L2)
    q2 = -np.arccos(np.clip(cos_knee, -1.0, 1.0))
    q1 = np.arctan2(-x, -pz) - np.arctan2(L2 * np.sin(q2), L1 + L2 * np.cos(q2))
    # The thigh range spans < 2*pi, so wrapping into [lower, lower + 2*pi) picks the
    # representative the joint can actually reach (e.g. 4 rad rather than -2.28).
    q1 = np.mod(q1 - leg.thigh_lower, 2.0 * np.pi) + leg.thigh_lower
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
    stand_height: float
    pair_phase_offset: float = 0.5
    dt: float = 0.01

    def __post_init__(self) -> None:
        if not self.period_s > 0:
            raise ValueError(f"period_s={self.period_s!r} must be > 0")
        if not 0.0 < self.duty_factor < 1.0:
            raise ValueError(f"duty_factor={self.duty_factor!r} must be in (0, 1)")
        if not self.swing_height >= 0:
            raise ValueError(f"swing_height={self.swing_height!r} must be >= 0")
        if not self.stand_height > 0:
            raise ValueError(f"stand_height={self.stand_height!r} must be > 0")
        if not self.dt > 0:
            raise ValueError(f"dt={self.dt!r} must be > 0")
        if self.period_steps < 2:
            raise ValueError(f"period_s={self.period_s!r} with dt={self.dt!r} gives fewer than 2 rows")

    @property
    def period_steps(self) -> int:
        """Rows in the gait table, P = round(period_s / dt)."""
        return int(round(self.period_s / self.dt))

    def replaced(self, overrides: Mapping[str, Any] | None) -> "GaitParams":
        """These parameters with some fields replaced (``{"dt": 0.02}``); ValueError naming an
        unknown field and the valid ones."""
        if not overrides:
            return self
        fields = {f.name for f in dataclasses.fields(GaitParams)} - {"name"}
        bad = sorted(set(overrides) - fields)
        if bad:
            raise ValueError(f"unknown gait override(s) {bad}; valid fields are {sorted(fields)}")
        return dataclasses.replace(self, **dict(overrides))


def check_reach(params: GaitParams, legs: Sequence[LegKinematics]) -> None:
    """ValueError unless every leg reaches the gait's stance height."""
    for leg in legs:
        if not params.stand_height < leg.reach:
            raise ValueError(f"gait {params.name!r}: stand_height={params.stand_height!r} must be below leg "
                             f"{leg.name}'s reach {leg.reach!r} (thigh + calf, m)")


def foot_trajectory(params: GaitParams, leg_phase: np.ndarray, leg: LegKinematics) -> np.ndarray:
    """Foot-centre targets relative to the abduction joint.

    Args:
        params: gait parameters.
        leg_phase: (N,) phase of this leg in cycles, [0, 1); stance starts at 0.
        leg: the leg (its side and hip offset).

    Returns:
        (N, 3) foot positions (m), trunk frame.
    """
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
    y = np.full_like(x, leg.side * leg.hip_lateral)
    return np.stack([x, y, z], axis=-1)


def _leg_phase_offset(leg: str, params: GaitParams) -> float:
    return 0.0 if leg in _PAIR_A else params.pair_phase_offset


@functools.lru_cache(maxsize=64)
def _gait_table_cached(params: GaitParams, legs: tuple[LegKinematics, ...]) -> np.ndarray:
    check_reach(params, legs)
    P = params.period_steps
    base = np.arange(P, dtype=np.float64) / P
    q = np.empty((P, 3 * len(legs)))
    for i, leg in enumerate(legs):
        feet = foot_trajectory(params, base + _leg_phase_offset(leg.name, params), leg)
        q[:, 3 * i : 3 * i + 3] = leg_ik(feet, leg)
    # Periodic central differences: the table wraps, so row 0's neighbour is row P-1.
    qdot = (np.roll(q, -1, axis=0) - np.roll(q, 1, axis=0)) / (2.0 * params.dt)
    table = np.concatenate([q, qdot], axis=1)
    table.setflags(write=False)
    return table


def make_gait_table(params: GaitParams, legs: Sequence[LegKinematics]) -> np.ndarray:
    """Joint reference table for one gait cycle of a robot with these legs (in its joint order).

    Returns:
        (P, 24) float64, read-only (cached per ``params`` and legs): columns 0..11 joint
        angles, 12..23 joint rates, in the legs' order. Row k is time k*dt.
    """
    if len(legs) != 4 or sorted(leg.name for leg in legs) != sorted(LEG_NAMES):
        raise ValueError(f"legs {[leg.name for leg in legs]} must be the four legs {LEG_NAMES}, each once")
    return _gait_table_cached(params, tuple(legs))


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
    def from_params(cls, params: GaitParams, legs: Sequence[LegKinematics]) -> "GaitReference":
        return cls(make_gait_table(params, legs), params.dt)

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
