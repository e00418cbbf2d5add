"""Robot models built with ``mujoco.MjSpec``."""

from mppi_torch.robots.go1 import (
    CALF_LENGTH,
    CTRL_MAX,
    CTRL_MIN,
    FOOT_RADIUS,
    HIP_LATERAL,
    HIP_OFFSETS,
    JOINT_NAMES,
    LEG_NAMES,
    NQ,
    NU,
    NV,
    THIGH_LENGTH,
    TOTAL_MASS,
    build_go1,
)
from mppi_torch.robots.physics import bake_contact_override

__all__ = [
    "CALF_LENGTH",
    "CTRL_MAX",
    "CTRL_MIN",
    "FOOT_RADIUS",
    "HIP_LATERAL",
    "HIP_OFFSETS",
    "JOINT_NAMES",
    "LEG_NAMES",
    "NQ",
    "NU",
    "NV",
    "THIGH_LENGTH",
    "TOTAL_MASS",
    "bake_contact_override",
    "build_go1",
]
