"""What every robot of a scene shares, whoever built it: physics options, contact masks and servos.

A robot builder (:mod:`mppi_torch.robots.go1`, :mod:`mppi_torch.robots.go2`) or an MJCF file
(:mod:`mppi_torch.robots.mjcf`) provides the bodies, joints, position servos and keyframes;
:func:`finish_scene` then applies a scene's physics options to them the same way for all, so that
one robot built in code and the same robot read back from its MJCF compile to the same model.

Collision filtering (bitmasks, MuJoCo rule: collide iff
``(contype_a & conaffinity_b) or (contype_b & conaffinity_a)``):

* terrain (see :mod:`mppi_torch.scenes`): ``contype=1, conaffinity=2``
* robot, ``self_collision=False``: ``contype=2, conaffinity=1`` -> hits terrain
  (2 & 2, 1 & 1) but never itself (2 & 1 == 0)
* robot, ``self_collision=True``: ``contype=3, conaffinity=3`` -> hits terrain
  and itself (MuJoCo still drops parent/child pairs via its default
  ``filterparent`` flag).

Visual geoms (``contype = conaffinity = 0``) are left as they are.
"""

from __future__ import annotations

from typing import Callable, Iterator, Mapping, Sequence

import mujoco
import numpy as np

TRUNK = "trunk"  # the floating base body of every robot in a scene (plants push it, cameras follow it)
FOOT_SUFFIX = "_foot"  # each leg's foot geom and site are named "<leg>_foot" (FR_foot, ...)

OVERRIDE_MODES = ("flag", "geoms")
OVERRIDE_FRICTION = 1.0
OVERRIDE_MARGIN = 0.0

CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}
FOOT_CONDIMS = (1, 3, 4, 6)
ROBOT_COLLISIONS = ("all", "feet")


def validate_options(kp: float, kv: float, cone: str, impratio: float, timestep: float,
                     override_solref: Sequence[float], foot_condim: int, override_mode: str,
                     robot_collision: str = "all") -> None:
    """ValueError naming the bad option and the valid choices."""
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
    if robot_collision not in ROBOT_COLLISIONS:
        raise ValueError(f"robot_collision={robot_collision!r} is not valid; choose one of {ROBOT_COLLISIONS}")


def set_options(spec: mujoco.MjSpec, cone: str, impratio: float, timestep: float, contact_override: bool,
                override_mode: str, override_solref: Sequence[float]) -> None:
    """The scene's solver options: timestep, cone, impratio, Euler integration, and MuJoCo's contact
    override flag when ``contact_override`` is applied as a flag."""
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


def robot_geoms(body: mujoco.MjsBody) -> Iterator[mujoco.MjsGeom]:
    """All geoms of a body and its descendants."""
    yield from body.geoms
    for child in body.bodies:
        yield from robot_geoms(child)


def is_foot(geom: mujoco.MjsGeom) -> bool:
    return geom.name.endswith(FOOT_SUFFIX)


def set_position_servo(actuator: mujoco.MjsActuator, joint: str, kp: float, kv: float,
                       ctrlrange: Sequence[float], forcerange: Sequence[float]) -> None:
    """Make ``actuator`` a position servo of ``joint``: force = kp*ctrl - kp*q - kv*qdot, the
    target limited to ``ctrlrange`` (rad) and the force to ``forcerange`` (N m)."""
    actuator.trntype = mujoco.mjtTrn.mjTRN_JOINT
    actuator.target = joint
    actuator.gaintype = mujoco.mjtGain.mjGAIN_FIXED
    actuator.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    gain = np.zeros(10)
    gain[0] = kp
    actuator.gainprm = gain
    bias = np.zeros(10)
    bias[:3] = (0.0, -kp, -kv)
    actuator.biasprm = bias
    actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    actuator.ctrlrange = list(ctrlrange)
    actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    actuator.forcerange = list(forcerange)


def add_leg_servos(spec: mujoco.MjSpec, legs: Sequence[str], joint_kinds: Sequence[str],
                   joint_range: Callable[[str, str], Sequence[float]], force_limits: Mapping[str, float],
                   kp: float, kv: float) -> None:
    """One position servo per leg joint (:func:`set_position_servo`), leg-major: actuator
    "<leg>_<kind>" on joint "<leg>_<kind>_joint", its target limited to ``joint_range(leg, kind)`` (rad)
    and its force to +-``force_limits[kind]`` (N m)."""
    for leg in legs:
        for kind in joint_kinds:
            limit = force_limits[kind]
            set_position_servo(spec.add_actuator(name=f"{leg}_{kind}"), f"{leg}_{kind}_joint", kp, kv,
                               joint_range(leg, kind), (-limit, limit))


def set_servo_gains(spec: mujoco.MjSpec, kp: float, kv: float) -> None:
    """Every actuator of ``spec`` (position servos, :func:`set_position_servo`) with gains kp, kv."""
    for actuator in spec.actuators:
        gain = np.array(actuator.gainprm)
        gain[0] = kp
        actuator.gainprm = gain
        bias = np.array(actuator.biasprm)
        bias[:3] = (0.0, -kp, -kv)
        actuator.biasprm = bias


def finish_scene(
    spec: mujoco.MjSpec,
    *,
    kp: float,
    kv: float,
    cone: str = "pyramidal",
    impratio: float = 100.0,
    timestep: float = 0.01,
    contact_override: bool = False,
    override_solref: Sequence[float] = (0.02, 1.0),
    override_mode: str = "flag",
    self_collision: bool = False,
    foot_condim: int = 3,
    robot_collision: str = "all",
) -> mujoco.MjSpec:
    """Apply a scene's physics options to ``spec`` and the robot under its body :data:`TRUNK`.

    The solver options (:func:`set_options`); the robot's collision geoms get the robot's masks
    (module docstring), its feet (geoms named ``*_foot``) ``foot_condim``; with
    ``robot_collision="feet"`` only the feet collide; with the contact override applied as geoms
    (``override_mode="geoms"``) it is baked into every geom of the spec, terrain included; every
    servo gets gains kp (N m/rad), kv (N m s/rad). Returns ``spec``.

    Raises:
        ValueError: an invalid option (naming it and the valid choices).
    """
    validate_options(kp, kv, cone, impratio, timestep, override_solref, foot_condim, override_mode, robot_collision)
    set_options(spec, cone, impratio, timestep, contact_override, override_mode, override_solref)
    trunk = spec.body(TRUNK)
    for geom in robot_geoms(trunk):
        if geom.contype == 0 and geom.conaffinity == 0:
            continue  # a visual geom
        if self_collision:
            geom.contype, geom.conaffinity = 3, 3
        else:
            geom.contype, geom.conaffinity = 2, 1
        if is_foot(geom):
            geom.condim = foot_condim
    if robot_collision == "feet":
        # a cheaper planning model: each geom-type pair in a model is its own collision kernel
        # on the GPU, and with only the feet colliding just sphere-plane / sphere-box remain
        for geom in robot_geoms(trunk):
            if not is_foot(geom):
                geom.contype, geom.conaffinity = 0, 0
    if contact_override and override_mode == "geoms":
        bake_contact_override(spec, override_solref)
    set_servo_gains(spec, kp, kv)
    return spec


def add_keyframe(spec: mujoco.MjSpec, name: str, z: float, leg_q: Sequence[float]) -> None:
    """A keyframe with the trunk upright at height ``z`` and every leg at ``leg_q`` (hip, thigh, calf),
    the servos holding that pose."""
    joints = list(leg_q) * 4
    spec.add_key(name=name, qpos=[0.0, 0.0, z, 1.0, 0.0, 0.0, 0.0, *joints], ctrl=joints)
