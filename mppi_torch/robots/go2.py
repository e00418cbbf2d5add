"""Unitree Go2 quadruped, built programmatically with ``mujoco.MjSpec``.

The numbers are public facts of the Go2, as MuJoCo Menagerie's ``unitree_go2/go2.xml`` (derived
from Unitree's URDF) gives them: link offsets and lengths, masses, centres of mass and principal
inertias, joint ranges (the front and rear thigh ranges differ), joint damping, armature and
friction loss, the motors' torque limits, the foot spheres and the standing keyframe. Unitree's
SDK stand example gives the servo gains (kp 60, kd 5) and the crouch the robot starts from.
What differs from the real robot and from Menagerie's model (``docs/design.md``): primitive
collision shapes only, as on the Go1 (the thigh's box, the calf's two cylinders as capsules, the
head's cylinder as a sphere, no hip geoms; Menagerie's front-left upper calf cylinder is 1 mm
thinner than the other three, all four here take the others'), position servos instead of torque motors, MuJoCo's default
contact softness at the feet instead of Menagerie's softened rubber, and the same layout as the
Go1's model: body ``trunk``, joints ``<leg>_<hip|thigh|calf>_joint`` in leg order FR, FL, RR, RL.
"""

from __future__ import annotations

from typing import Sequence

import mujoco

from mppi_torch.robots.parts import (
    add_floating_trunk, add_foot, add_hinge, add_link_geom, angle_unit_scale, set_inertial,
)
from mppi_torch.robots.physics import FOOT_SUFFIX, TRUNK, add_keyframe, add_leg_servos

LEG_NAMES: tuple[str, ...] = ("FR", "FL", "RR", "RL")
_JOINT_KINDS: tuple[str, ...] = ("hip", "thigh", "calf")

_HIP_RANGE = (-1.0472, 1.0472)
_FRONT_THIGH_RANGE = (-1.5708, 3.4907)
_REAR_THIGH_RANGE = (-0.5236, 4.5379)
_CALF_RANGE = (-2.7227, -0.83776)
_FORCE_LIMITS = {"hip": 23.7, "thigh": 23.7, "calf": 45.43}  # N m

# Abduction-joint positions in the trunk frame, rows in LEG_NAMES order (4, 3).
HIP_OFFSETS: tuple[tuple[float, float, float], ...] = (
    (0.1934, -0.0465, 0.0),
    (0.1934, 0.0465, 0.0),
    (-0.1934, -0.0465, 0.0),
    (-0.1934, 0.0465, 0.0),
)
HIP_LATERAL = 0.0955
THIGH_LENGTH = 0.213
FOOT_POS = (-0.002, 0.0, -0.213)  # foot centre in the calf frame
FOOT_RADIUS = 0.022
TRUNK_HEIGHT_HOME = 0.445  # body position in the spec; keyframes override it

SERVO_KP = 60.0
SERVO_KV = 5.0

_TRUNK_MASS = 6.921
_HIP_MASS = 0.678
_THIGH_MASS = 1.152
_CALF_MASS = 0.241352
TOTAL_MASS = _TRUNK_MASS + 4 * (_HIP_MASS + _THIGH_MASS + _CALF_MASS)

_HOME_LEG = (0.0, 0.9, -1.8)
_HOME_Z = 0.27
_SIT_LEG = (0.0, 1.36, -2.65)  # Unitree's crouch
_SIT_Z = 0.125  # the feet just on the ground

_LINK = dict(friction=0.6, margin=0.001)
_JOINT = dict(damping=2.0, armature=0.01, frictionloss=0.2)

# Mirrored inertial quaternions (wxyz) of the left and right links.
_THIGH_IQUAT = {1.0: (0.829533, 0.0847635, -0.0200632, 0.551623), -1.0: (0.551623, -0.0200632, 0.0847635, 0.829533)}
_CALF_IQUAT = {1.0: (0.710672, 0.00154099, -0.00450087, 0.703508), -1.0: (0.703508, -0.00450087, 0.00154099, 0.710672)}
_HIP_IQUAT = {
    ("F", 1.0): (0.497014, 0.499245, 0.505462, 0.498237),
    ("F", -1.0): (0.498237, 0.505462, 0.499245, 0.497014),
    ("R", 1.0): (0.505462, 0.498237, 0.497014, 0.499245),
    ("R", -1.0): (0.499245, 0.497014, 0.498237, 0.505462),
}
# The calf's two cylinders as capsules of the same radius, axis and end points: (radius, half-length
# of the straight part, centre in the calf frame, orientation).
_CALF_CAPSULES = (
    (0.013, 0.047, (0.01, 0.0, -0.06), (0.995004, 0.0, -0.0998334, 0.0)),
    (0.011, 0.0215, (0.02, 0.0, -0.148), (0.999688, 0.0, 0.0249974, 0.0)),
)


def _thigh_range(leg: str) -> tuple[float, float]:
    return _FRONT_THIGH_RANGE if leg[0] == "F" else _REAR_THIGH_RANGE


def _joint_range(leg: str, kind: str) -> tuple[float, float]:
    """A joint's range (rad): the thigh's differs between front and rear legs."""
    return {"hip": _HIP_RANGE, "thigh": _thigh_range(leg), "calf": _CALF_RANGE}[kind]


def _add_leg(trunk: mujoco.MjsBody, leg: str, hip_pos: Sequence[float], angle_scale: float) -> None:
    """Hip -> thigh -> calf (+ foot) of one leg under ``trunk``."""
    side = 1.0 if leg[1] == "L" else -1.0
    fore = 1.0 if leg[0] == "F" else -1.0

    hip = trunk.add_body(name=f"{leg}_hip", pos=list(hip_pos))
    set_inertial(hip, _HIP_MASS, (-fore * 0.0054, side * 0.00194, -0.000105), (0.00088403, 0.000596003, 0.000479967),
                 quat=_HIP_IQUAT[leg[0], side])
    add_hinge(hip, f"{leg}_hip_joint", (1.0, 0.0, 0.0), _HIP_RANGE, angle_scale=angle_scale, **_JOINT)

    thigh = hip.add_body(name=f"{leg}_thigh", pos=[0.0, side * HIP_LATERAL, 0.0])
    set_inertial(thigh, _THIGH_MASS, (-0.00374, -side * 0.0223, -0.0327), (0.00594973, 0.00584149, 0.000878787),
                 quat=_THIGH_IQUAT[side])
    add_hinge(thigh, f"{leg}_thigh_joint", (0.0, 1.0, 0.0), _thigh_range(leg), angle_scale=angle_scale, **_JOINT)
    add_link_geom(thigh, **_LINK, name=f"{leg}_thigh_collision", type=mujoco.mjtGeom.mjGEOM_BOX,
                  size=[0.017, 0.01225, 0.1065], pos=[0.0, 0.0, -0.1065])

    calf = thigh.add_body(name=f"{leg}_calf", pos=[0.0, 0.0, -THIGH_LENGTH])
    set_inertial(calf, _CALF_MASS, (0.00629595, -side * 0.000622121, -0.141417), (0.0014901, 0.00146356, 5.31397e-05),
                 quat=_CALF_IQUAT[side])
    add_hinge(calf, f"{leg}_calf_joint", (0.0, 1.0, 0.0), _CALF_RANGE, angle_scale=angle_scale, **_JOINT)
    for i, (radius, half, pos, quat) in enumerate(_CALF_CAPSULES):
        add_link_geom(calf, **_LINK, name=f"{leg}_calf_collision{i}", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                      size=[radius, half, 0.0], pos=list(pos), quat=list(quat))
    add_foot(calf, f"{leg}{FOOT_SUFFIX}", FOOT_RADIUS, FOOT_POS, friction=(0.8, 0.02, 0.01), margin=0.001,
             site_size=(0.005, 0.005, 0.005))


def add_go2(spec: mujoco.MjSpec) -> mujoco.MjSpec:
    """Add the Go2's bodies, joints, servos (gains SERVO_KP, SERVO_KV) and keyframes "home" and
    "sit" to ``spec``, no scene options (:func:`mppi_torch.robots.physics.finish_scene` sets them).

    Raises:
        ValueError: ``spec`` already has a body "trunk".
    """
    trunk = add_floating_trunk(spec, TRUNK, TRUNK_HEIGHT_HOME, _TRUNK_MASS, (0.021112, 0.0, -0.005366),
                               (0.107027, 0.0980771, 0.0244531), (-0.000543471, 0.713435, -0.00173769, 0.700719),
                               robot="add_go2")
    add_link_geom(trunk, **_LINK, name="trunk_collision", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1881, 0.04675, 0.057])
    add_link_geom(trunk, **_LINK, name="head_collision", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.05, 0.0, 0.0],
                  pos=[0.285, 0.0, 0.01])
    add_link_geom(trunk, **_LINK, name="chin_collision", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.047, 0.0, 0.0],
                  pos=[0.293, 0.0, -0.06])
    trunk.add_site(name="imu", pos=[-0.02557, 0.0, 0.04232], size=[0.005, 0.005, 0.005])
    for leg, hip_pos in zip(LEG_NAMES, HIP_OFFSETS):
        _add_leg(trunk, leg, hip_pos, angle_unit_scale(spec))
    add_leg_servos(spec, LEG_NAMES, _JOINT_KINDS, _joint_range, _FORCE_LIMITS, SERVO_KP, SERVO_KV)
    add_keyframe(spec, "home", _HOME_Z, _HOME_LEG)
    add_keyframe(spec, "sit", _SIT_Z, _SIT_LEG)
    return spec


def build_go2(spec: mujoco.MjSpec | None = None, **physics) -> mujoco.MjSpec:
    """The Go2 with a scene's physics options (:func:`mppi_torch.robots.physics.finish_scene`'s
    keywords; kp, kv default to SERVO_KP, SERVO_KV) in ``spec``, or in a fresh radian spec."""
    from mppi_torch.robots.physics import finish_scene

    if spec is None:
        spec = mujoco.MjSpec()
        spec.modelname = "go2"
        spec.compiler.degree = False
    add_go2(spec)
    return finish_scene(spec, **{"kp": SERVO_KP, "kv": SERVO_KV, **physics})
