"""Robot models built with ``mujoco.MjSpec`` or read from an MJCF; :class:`Robot` is what a run uses of one."""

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
from mppi_torch.robots.physics import bake_contact_override, finish_scene
from mppi_torch.robots.robot import Robot, make_robot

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
    "Robot",
    "bake_contact_override",
    "build_go1",
    "finish_scene",
    "make_robot",
]
