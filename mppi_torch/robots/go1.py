"""Unitree Go1-class quadruped, built programmatically with ``mujoco.MjSpec``.

The model uses primitive collision geometry only (no meshes) and the public Go1
link lengths and inertial parameters. Generalised coordinates:

* ``qpos`` (19,): trunk position (3), trunk quaternion wxyz (4), 12 joint angles
* ``qvel`` (18,): trunk linear velocity (3), angular velocity (3), 12 joint rates
* ``ctrl`` (12,): joint position targets, order :data:`JOINT_NAMES`

Contact masks and the scene's options are applied by :func:`mppi_torch.robots.physics.finish_robot`.
"""

from __future__ import annotations

from typing import Literal, Sequence

import mujoco

from mppi_torch.robots.parts import (
    add_floating_trunk, add_foot, add_hinge, add_link_geom, angle_unit_scale, set_inertial,
)
from mppi_torch.robots.physics import (
    FOOT_SUFFIX,
    TRUNK,
    add_keyframe,
    add_leg_servos,
    finish_scene,
    validate_options,
)

LEG_NAMES: tuple[str, ...] = ("FR", "FL", "RR", "RL")
_JOINT_KINDS: tuple[str, ...] = ("hip", "thigh", "calf")
JOINT_NAMES: tuple[str, ...] = tuple(
    f"{leg}_{kind}_joint" for leg in LEG_NAMES for kind in _JOINT_KINDS
)

_HIP_RANGE = (-0.863, 0.863)
_THIGH_RANGE = (-0.686, 4.501)
_CALF_RANGE = (-2.818, -0.888)
_JOINT_RANGES = {"hip": _HIP_RANGE, "thigh": _THIGH_RANGE, "calf": _CALF_RANGE}
_FORCE_LIMITS = {"hip": 23.7, "thigh": 23.7, "calf": 35.55}

CTRL_MIN: tuple[float, ...] = (_HIP_RANGE[0], _THIGH_RANGE[0], _CALF_RANGE[0]) * 4
CTRL_MAX: tuple[float, ...] = (_HIP_RANGE[1], _THIGH_RANGE[1], _CALF_RANGE[1]) * 4

# Abduction-joint positions in the trunk frame, rows in LEG_NAMES order (4, 3).
HIP_OFFSETS: tuple[tuple[float, float, float], ...] = (
    (0.1881, -0.04675, 0.0),
    (0.1881, 0.04675, 0.0),
    (-0.1881, -0.04675, 0.0),
    (-0.1881, 0.04675, 0.0),
)
HIP_LATERAL = 0.08
THIGH_LENGTH = 0.213
CALF_LENGTH = 0.213
FOOT_RADIUS = 0.023
TRUNK_HEIGHT_HOME = 0.445  # body position in the spec; keyframes override it

# position-servo gains (N m/rad, N m s/rad): the reference study's
SERVO_KP = 55.0
SERVO_KV = 3.0

NQ = 19
NV = 18
NU = 12

_TRUNK_MASS = 5.204
_HIP_MASS = 0.68
_THIGH_MASS = 1.009
_CALF_MASS = 0.195862
TOTAL_MASS = _TRUNK_MASS + 4 * (_HIP_MASS + _THIGH_MASS + _CALF_MASS)

# Standing and sitting joint poses for one leg (hip, thigh, calf).
_HOME_LEG = (0.0, 0.9, -1.8)
_SIT_LEG = (0.073, 1.34, -2.83)  # calf slightly below its range; kept as published
_HOME_Z = 0.27
_SIT_Z = 0.08


def _is_left(leg: str) -> bool:
    return leg[1] == "L"


def _is_front(leg: str) -> bool:
    return leg[0] == "F"


_LINK = dict(friction=0.6, margin=0.001)  # the non-foot geoms' sliding friction and contact margin
_JOINT = dict(armature=0.01, frictionloss=0.2)


def _add_leg(trunk: mujoco.MjsBody, leg: str, hip_pos: Sequence[float], angle_scale: float) -> None:
    """Add hip -> thigh -> calf (+ foot) for one leg under ``trunk``.

    ``angle_scale`` converts our radians to the spec's compiler angle unit.
    """
    side = 1.0 if _is_left(leg) else -1.0
    fore = 1.0 if _is_front(leg) else -1.0

    hip = trunk.add_body(name=f"{leg}_hip", pos=list(hip_pos))
    set_inertial(
        hip,
        _HIP_MASS,
        (-fore * 0.0049166, -side * 0.00762615, -8.865e-05),
        (0.000734064, 0.000468438, 0.000398719),
    )
    add_hinge(hip, f"{leg}_hip_joint", (1.0, 0.0, 0.0), _HIP_RANGE, damping=1.0, angle_scale=angle_scale, **_JOINT)

    thigh = hip.add_body(name=f"{leg}_thigh", pos=[0.0, side * HIP_LATERAL, 0.0])
    set_inertial(
        thigh,
        _THIGH_MASS,
        (-0.00304722, -side * 0.019315, -0.0305004),
        (0.00478717, 0.00460903, 0.000709268),
    )
    add_hinge(thigh, f"{leg}_thigh_joint", (0.0, 1.0, 0.0), _THIGH_RANGE, damping=2.0, angle_scale=angle_scale, **_JOINT)
    add_link_geom(
        thigh,
        **_LINK,
        name=f"{leg}_thigh_collision",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        size=[0.015, 0.0, 0.0],
        fromto=[-0.02, 0.0, 0.0, -0.02, 0.0, -0.16],
    )

    calf = thigh.add_body(name=f"{leg}_calf", pos=[0.0, 0.0, -THIGH_LENGTH])
    set_inertial(
        calf,
        _CALF_MASS,
        (0.00429862, 0.000976676, -0.146197),
        (0.00149767, 0.00148468, 3.58427e-05),
    )
    add_hinge(calf, f"{leg}_calf_joint", (0.0, 1.0, 0.0), _CALF_RANGE, damping=2.0, angle_scale=angle_scale, **_JOINT)
    add_link_geom(
        calf,
        **_LINK,
        name=f"{leg}_calf_collision",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        size=[0.01, 0.0, 0.0],
        fromto=[0.02, 0.0, -0.13, 0.0, 0.0, -0.2],
    )

    add_foot(calf, f"{leg}{FOOT_SUFFIX}", FOOT_RADIUS, (0.0, 0.0, -CALF_LENGTH), friction=(0.8, 0.02, 0.01),
             margin=0.001, site_size=(0.005, 0.0, 0.0))


def add_go1(spec: mujoco.MjSpec) -> mujoco.MjSpec:
    """Add the Go1's bodies, joints, servos (gains SERVO_KP, SERVO_KV) and keyframes "home" and
    "sit" to ``spec``, no scene options (:func:`mppi_torch.robots.physics.finish_scene` sets them).

    Raises:
        ValueError: ``spec`` already has a body "trunk".
    """
    trunk = add_floating_trunk(spec, TRUNK, TRUNK_HEIGHT_HOME, _TRUNK_MASS, (0.0223, 0.002, -0.0005),
                               (0.0716565, 0.0630105, 0.0168101), (-0.00342088, 0.705204, 0.000106698, 0.708996),
                               robot="add_go1")
    add_link_geom(trunk, **_LINK, name="trunk_collision", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.125, 0.04, 0.057])
    add_link_geom(
        trunk, **_LINK, name="head_collision", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.005, 0.06, 0.05], pos=[0.25, 0.0, 0.0],
    )
    trunk.add_site(name="imu", pos=[0.0, 0.0, 0.0], size=[0.01, 0.0, 0.0])
    for leg, hip_pos in zip(LEG_NAMES, HIP_OFFSETS):
        _add_leg(trunk, leg, hip_pos, angle_unit_scale(spec))
    # Position servos as ``general`` actuators: force = kp*ctrl - kp*q - kv*qdot.
    add_leg_servos(spec, LEG_NAMES, _JOINT_KINDS, lambda leg, kind: _JOINT_RANGES[kind], _FORCE_LIMITS,
                   SERVO_KP, SERVO_KV)
    add_keyframe(spec, "home", _HOME_Z, _HOME_LEG)
    add_keyframe(spec, "sit", _SIT_Z, _SIT_LEG)
    return spec


def build_go1(
    spec: mujoco.MjSpec | None = None,
    *,
    kp: float = SERVO_KP,
    kv: float = SERVO_KV,
    cone: Literal["pyramidal", "elliptic"] = "pyramidal",
    impratio: float = 100.0,
    timestep: float = 0.01,
    contact_override: bool = False,
    override_solref: Sequence[float] = (0.02, 1.0),
    override_mode: Literal["flag", "geoms"] = "flag",
    self_collision: bool = False,
    foot_condim: int = 3,
    robot_collision: Literal["all", "feet"] = "all",
) -> mujoco.MjSpec:
    """Add the Go1 robot, its actuators, keyframes and physics options to ``spec``.

    Args:
        spec: spec to extend in place; a fresh ``MjSpec`` if None.
        kp, kv: position-servo stiffness (N m/rad) and damping (N m s/rad).
        cone: friction cone, "pyramidal" or "elliptic".
        impratio: frictional-to-normal impedance ratio.
        timestep: physics step (s).
        contact_override: enable MuJoCo's global contact override
            (friction 1, margin 0, solref ``override_solref``).
        override_solref: (timeconst, dampratio) used when ``contact_override``.
        override_mode: how ``contact_override`` is applied: "flag" sets
            ``mjENBL_OVERRIDE`` (MuJoCo CPU only; MuJoCo Warp rejects it), "geoms"
            bakes the same values into every geom of the spec, terrain added
            before this call included (see :func:`bake_contact_override`).
        self_collision: let robot geoms collide with each other.
        foot_condim: contact dimensionality of the foot spheres (1, 3, 4 or 6).
        robot_collision: "all", or "feet" (only the feet collide: a cheaper planning model).

    Returns:
        The same ``spec`` (or the new one). Compiles to nq=19, nv=18, nu=12;
        keyframes "home" and "sit".

    Raises:
        ValueError: invalid option, or ``spec`` already has a body "trunk".
    """
    validate_options(kp, kv, cone, impratio, timestep, override_solref, foot_condim, override_mode, robot_collision)
    if spec is None:
        spec = mujoco.MjSpec()
        spec.modelname = "go1"
        spec.compiler.degree = False
    add_go1(spec)
    return finish_scene(spec, kp=kp, kv=kv, cone=cone, impratio=impratio, timestep=timestep,
                        contact_override=contact_override, override_solref=override_solref, override_mode=override_mode,
                        self_collision=self_collision, foot_condim=foot_condim, robot_collision=robot_collision)
