"""Unitree Go1-class quadruped, built programmatically with ``mujoco.MjSpec``.

The model uses primitive collision geometry only (no meshes) and the public Go1
link lengths and inertial parameters. Generalised coordinates:

* ``qpos`` (19,): trunk position (3), trunk quaternion wxyz (4), 12 joint angles
* ``qvel`` (18,): trunk linear velocity (3), angular velocity (3), 12 joint rates
* ``ctrl`` (12,): joint position targets, order :data:`JOINT_NAMES`

Collision filtering (bitmasks, MuJoCo rule: collide iff
``(contype_a & conaffinity_b) or (contype_b & conaffinity_a)``):

* terrain (see :mod:`mppi_torch.scenes`): ``contype=1, conaffinity=2``
* robot, ``self_collision=False``: ``contype=2, conaffinity=1`` -> hits terrain
  (2 & 2, 1 & 1) but never itself (2 & 1 == 0)
* robot, ``self_collision=True``: ``contype=3, conaffinity=3`` -> hits terrain
  and itself (MuJoCo still drops parent/child pairs via its default
  ``filterparent`` flag).
"""

from __future__ import annotations

from typing import Literal, Sequence

import mujoco
import numpy as np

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

NQ = 19
NV = 18
NU = 12

OVERRIDE_MODES = ("flag", "geoms")
OVERRIDE_FRICTION = 1.0
OVERRIDE_MARGIN = 0.0

CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}
FOOT_CONDIMS = (1, 3, 4, 6)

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


def _set_robot_collision(geom: mujoco.MjsGeom, self_collision: bool) -> None:
    """Apply the robot's collision bitmasks (see module docstring)."""
    if self_collision:
        geom.contype, geom.conaffinity = 3, 3
    else:
        geom.contype, geom.conaffinity = 2, 1


def _add_link_geom(body: mujoco.MjsBody, self_collision: bool, **attrs) -> mujoco.MjsGeom:
    """Non-foot collision geom: frictional-only contacts (condim 1) keep them cheap."""
    geom = body.add_geom(**attrs)
    geom.condim = 1
    geom.friction = [0.6, 0.005, 0.0001]
    geom.margin = 0.001
    _set_robot_collision(geom, self_collision)
    return geom


def _set_inertial(
    body: mujoco.MjsBody,
    mass: float,
    pos: Sequence[float],
    diaginertia: Sequence[float],
    quat: Sequence[float] = (1.0, 0.0, 0.0, 0.0),
) -> None:
    body.explicitinertial = True
    body.mass = mass
    body.ipos = list(pos)
    body.iquat = list(quat)
    body.inertia = list(diaginertia)


def _add_joint(
    body: mujoco.MjsBody, name: str, axis: Sequence[float], rng: tuple[float, float],
    damping: float, angle_scale: float,
) -> None:
    joint = body.add_joint(
        name=name,
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=list(axis),
        range=[angle_scale * r for r in rng],
    )
    joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    # MuJoCo >= 4 stores damping as polynomial coefficients; only the linear term is used.
    joint.damping = [damping, 0.0, 0.0]
    joint.armature = 0.01
    joint.frictionloss = 0.2


def _add_leg(
    trunk: mujoco.MjsBody, leg: str, hip_pos: Sequence[float], self_collision: bool,
    foot_condim: int, angle_scale: float,
) -> None:
    """Add hip -> thigh -> calf (+ foot) for one leg under ``trunk``.

    ``angle_scale`` converts our radians to the spec's compiler angle unit.
    """
    side = 1.0 if _is_left(leg) else -1.0
    fore = 1.0 if _is_front(leg) else -1.0

    hip = trunk.add_body(name=f"{leg}_hip", pos=list(hip_pos))
    _set_inertial(
        hip,
        _HIP_MASS,
        (-fore * 0.0049166, -side * 0.00762615, -8.865e-05),
        (0.000734064, 0.000468438, 0.000398719),
    )
    _add_joint(hip, f"{leg}_hip_joint", (1.0, 0.0, 0.0), _HIP_RANGE, damping=1.0, angle_scale=angle_scale)

    thigh = hip.add_body(name=f"{leg}_thigh", pos=[0.0, side * HIP_LATERAL, 0.0])
    _set_inertial(
        thigh,
        _THIGH_MASS,
        (-0.00304722, -side * 0.019315, -0.0305004),
        (0.00478717, 0.00460903, 0.000709268),
    )
    _add_joint(thigh, f"{leg}_thigh_joint", (0.0, 1.0, 0.0), _THIGH_RANGE, damping=2.0, angle_scale=angle_scale)
    _add_link_geom(
        thigh,
        self_collision,
        name=f"{leg}_thigh_collision",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        size=[0.015, 0.0, 0.0],
        fromto=[-0.02, 0.0, 0.0, -0.02, 0.0, -0.16],
    )

    calf = thigh.add_body(name=f"{leg}_calf", pos=[0.0, 0.0, -THIGH_LENGTH])
    _set_inertial(
        calf,
        _CALF_MASS,
        (0.00429862, 0.000976676, -0.146197),
        (0.00149767, 0.00148468, 3.58427e-05),
    )
    _add_joint(calf, f"{leg}_calf_joint", (0.0, 1.0, 0.0), _CALF_RANGE, damping=2.0, angle_scale=angle_scale)
    _add_link_geom(
        calf,
        self_collision,
        name=f"{leg}_calf_collision",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        size=[0.01, 0.0, 0.0],
        fromto=[0.02, 0.0, -0.13, 0.0, 0.0, -0.2],
    )

    foot = calf.add_geom(
        name=f"{leg}_foot",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[FOOT_RADIUS, 0.0, 0.0],
        pos=[0.0, 0.0, -CALF_LENGTH],
    )
    foot.friction = [0.8, 0.02, 0.01]
    foot.condim = foot_condim
    # priority 1 makes the foot's friction win over the terrain's in a contact.
    foot.priority = 1
    foot.margin = 0.001
    _set_robot_collision(foot, self_collision)
    calf.add_site(name=f"{leg}_foot", pos=[0.0, 0.0, -CALF_LENGTH], size=[0.005, 0.0, 0.0])


def _add_actuators(spec: mujoco.MjSpec, kp: float, kv: float) -> None:
    """Position servos as ``general`` actuators: force = kp*ctrl - kp*q - kv*qdot."""
    for leg in LEG_NAMES:
        for kind in _JOINT_KINDS:
            act = spec.add_actuator(
                name=f"{leg}_{kind}",
                trntype=mujoco.mjtTrn.mjTRN_JOINT,
                target=f"{leg}_{kind}_joint",
            )
            act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
            act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
            gain = np.zeros(10)
            gain[0] = kp
            act.gainprm = gain
            bias = np.zeros(10)
            bias[:3] = (0.0, -kp, -kv)
            act.biasprm = bias
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = list(_JOINT_RANGES[kind])
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            limit = _FORCE_LIMITS[kind]
            act.forcerange = [-limit, limit]


def _add_keyframe(spec: mujoco.MjSpec, name: str, z: float, leg_q: Sequence[float]) -> None:
    joints = list(leg_q) * 4
    spec.add_key(
        name=name,
        qpos=[0.0, 0.0, z, 1.0, 0.0, 0.0, 0.0, *joints],
        ctrl=joints,
    )


def bake_contact_override(
    spec: mujoco.MjSpec,
    solref: Sequence[float] = (0.02, 1.0),
    friction: float = OVERRIDE_FRICTION,
    margin: float = OVERRIDE_MARGIN,
) -> None:
    """Write override-style contact parameters into every geom already in ``spec``.

    Equivalent to ``mjENBL_OVERRIDE`` with ``o_friction = (f, f, 0.005, 1e-4, 1e-4)``,
    ``o_margin``, ``o_solref`` and default ``o_solimp``: with identical values on both
    geoms, MuJoCo's max/solmix mixing returns those values for every pair. Unlike the
    flag it is supported by MuJoCo Warp. Geoms added later are not affected; condim
    and priority are kept.
    """
    for geom in spec.geoms:
        geom.friction = [friction, 0.005, 0.0001]
        geom.margin = margin
        geom.gap = 0.0
        geom.solref = list(solref)
        geom.solimp = [0.9, 0.95, 0.001, 0.5, 2.0]
        if hasattr(geom, "solmix"):  # MuJoCo >= 4.1 has no solmix: equal values need no mixing weight
            geom.solmix = 1.0


def _validate(kp: float, kv: float, cone: str, impratio: float, timestep: float,
              override_solref: Sequence[float], foot_condim: int, override_mode: str) -> None:
    if override_mode not in OVERRIDE_MODES:
        raise ValueError(f"override_mode={override_mode!r} is not valid; choose one of {OVERRIDE_MODES}")
    if cone not in CONES:
        raise ValueError(f"cone={cone!r} is not valid; choose one of {sorted(CONES)}")
    if foot_condim not in FOOT_CONDIMS:
        raise ValueError(f"foot_condim={foot_condim!r} is not valid; choose one of {FOOT_CONDIMS}")
    if not kp > 0:
        raise ValueError(f"kp={kp!r} must be > 0")
    if not kv >= 0:
        raise ValueError(f"kv={kv!r} must be >= 0")
    if not impratio > 0:
        raise ValueError(f"impratio={impratio!r} must be > 0")
    if not timestep > 0:
        raise ValueError(f"timestep={timestep!r} must be > 0")
    if len(override_solref) != 2:
        raise ValueError(f"override_solref={override_solref!r} must have 2 entries (timeconst, dampratio)")


ROBOT_COLLISIONS = ("all", "feet")


def _robot_geoms(body: mujoco.MjsBody):
    """All geoms of a body and its descendants."""
    yield from body.geoms
    for child in body.bodies:
        yield from _robot_geoms(child)


def build_go1(
    spec: mujoco.MjSpec | None = None,
    *,
    kp: float = 55.0,
    kv: float = 3.0,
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

    Returns:
        The same ``spec`` (or the new one). Compiles to nq=19, nv=18, nu=12;
        keyframes "home" and "sit".

    Raises:
        ValueError: invalid option, or ``spec`` already has a body "trunk".
    """
    _validate(kp, kv, cone, impratio, timestep, override_solref, foot_condim, override_mode)
    if spec is None:
        spec = mujoco.MjSpec()
        spec.modelname = "go1"
        spec.compiler.degree = False
    elif spec.body("trunk") is not None:
        raise ValueError("spec already contains a body named 'trunk'; build_go1 adds one robot per spec")

    # MjSpec defaults to MJCF's angle="degree"; joint ranges are compiled in that
    # unit while keyframes and ctrlrange are always radians.
    angle_scale = 180.0 / np.pi if spec.compiler.degree else 1.0

    opt = spec.option
    opt.timestep = timestep
    opt.cone = CONES[cone]
    opt.impratio = impratio
    opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
    if contact_override and override_mode == "flag":
        opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_OVERRIDE)
        opt.o_solref = list(override_solref)
        # Spelled out (these are MuJoCo's defaults) because the planner relies on them.
        opt.o_margin = OVERRIDE_MARGIN
        opt.o_friction = [OVERRIDE_FRICTION, OVERRIDE_FRICTION, 0.005, 0.0001, 0.0001]

    trunk = spec.worldbody.add_body(name="trunk", pos=[0.0, 0.0, TRUNK_HEIGHT_HOME])
    trunk.add_freejoint(name="root")
    _set_inertial(
        trunk,
        _TRUNK_MASS,
        (0.0223, 0.002, -0.0005),
        (0.0716565, 0.0630105, 0.0168101),
        quat=(-0.00342088, 0.705204, 0.000106698, 0.708996),
    )
    _add_link_geom(
        trunk, self_collision, name="trunk_collision",
        type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.125, 0.04, 0.057],
    )
    _add_link_geom(
        trunk, self_collision, name="head_collision",
        type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.005, 0.06, 0.05], pos=[0.25, 0.0, 0.0],
    )
    trunk.add_site(name="imu", pos=[0.0, 0.0, 0.0], size=[0.01, 0.0, 0.0])

    for leg, hip_pos in zip(LEG_NAMES, HIP_OFFSETS):
        _add_leg(trunk, leg, hip_pos, self_collision, foot_condim, angle_scale)

    if robot_collision not in ROBOT_COLLISIONS:
        raise ValueError(f"robot_collision={robot_collision!r} is not valid; choose one of {ROBOT_COLLISIONS}")
    if robot_collision == "feet":
        # a cheaper planning model: each geom-type pair in a model is its own collision kernel
        # on the GPU, and with only the feet colliding just sphere-plane / sphere-box remain
        for geom in _robot_geoms(trunk):
            if not geom.name.endswith("_foot"):
                geom.contype, geom.conaffinity = 0, 0

    if contact_override and override_mode == "geoms":
        bake_contact_override(spec, override_solref)

    _add_actuators(spec, kp, kv)
    _add_keyframe(spec, "home", _HOME_Z, _HOME_LEG)
    _add_keyframe(spec, "sit", _SIT_Z, _SIT_LEG)
    return spec
