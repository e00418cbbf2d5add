"""Building blocks of a robot model in ``mujoco.MjSpec``: a floating trunk, inertials, hinge joints,
link and foot geoms."""

from __future__ import annotations

import math
from typing import Sequence

import mujoco


def angle_unit_scale(spec: mujoco.MjSpec) -> float:
    """The factor from radians to ``spec``'s compiler angle unit. MjSpec defaults to MJCF's
    angle="degree": joint ranges compile in that unit, while keyframes and ctrlrange are always radians."""
    return 180.0 / math.pi if spec.compiler.degree else 1.0


def add_floating_trunk(spec: mujoco.MjSpec, name: str, height: float, mass: float, com: Sequence[float],
                       diaginertia: Sequence[float], quat: Sequence[float], robot: str) -> mujoco.MjsBody:
    """The robot's root: body ``name`` at ``height`` (m) on a free joint "root", with its inertial
    (see :func:`set_inertial`).

    Raises:
        ValueError: ``spec`` already has a body ``name`` (one ``robot`` per spec).
    """
    if spec.body(name) is not None:
        raise ValueError(f"spec already contains a body named {name!r}; {robot} adds one robot per spec")
    trunk = spec.worldbody.add_body(name=name, pos=[0.0, 0.0, height])
    trunk.add_freejoint(name="root")
    set_inertial(trunk, mass, com, diaginertia, quat=quat)
    return trunk


def set_inertial(
    body: mujoco.MjsBody,
    mass: float,
    pos: Sequence[float],
    diaginertia: Sequence[float],
    quat: Sequence[float] = (1.0, 0.0, 0.0, 0.0),
) -> None:
    """The body's mass (kg), centre of mass (m) and principal inertia (kg m^2) in the frame ``quat``."""
    body.explicitinertial = True
    body.mass = mass
    body.ipos = list(pos)
    body.iquat = list(quat)
    body.inertia = list(diaginertia)


def add_hinge(
    body: mujoco.MjsBody, name: str, axis: Sequence[float], rng: Sequence[float], *,
    damping: float, armature: float, frictionloss: float, angle_scale: float,
) -> mujoco.MjsJoint:
    """A limited hinge joint; ``rng`` in radians, ``angle_scale`` converts them to the spec's unit."""
    joint = body.add_joint(
        name=name,
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=list(axis),
        range=[angle_scale * r for r in rng],
    )
    joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    # MuJoCo >= 4 stores damping as polynomial coefficients; only the linear term is used.
    joint.damping = [damping, 0.0, 0.0]
    joint.armature = armature
    joint.frictionloss = frictionloss
    return joint


def add_link_geom(body: mujoco.MjsBody, *, friction: float, margin: float, **attrs) -> mujoco.MjsGeom:
    """Non-foot collision geom: frictional-only contacts (condim 1) keep them cheap."""
    geom = body.add_geom(**attrs)
    geom.condim = 1
    geom.friction = [friction, 0.005, 0.0001]
    geom.margin = margin
    return geom


def add_foot(body: mujoco.MjsBody, name: str, radius: float, pos: Sequence[float], *,
             friction: Sequence[float], margin: float, site_size: Sequence[float]) -> mujoco.MjsGeom:
    """A sphere foot and a site at its centre, both ``name``; the foot's friction wins its contacts."""
    foot = body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[radius, 0.0, 0.0], pos=list(pos))
    foot.friction = list(friction)
    # priority 1 makes the foot's friction win over the terrain's in a contact.
    foot.priority = 1
    foot.margin = margin
    body.add_site(name=name, pos=list(pos), size=list(site_size))
    return foot
