"""A user's own quadruped from its MJCF file, mapped onto the legs by a few names.

``robot=mjcf robot.path=FILE.xml robot.map=MAP.yaml``: the map names, for each leg (FL, FR, RL,
RR), the file's hip (abduction), thigh and calf joints, optionally the actuators driving them,
and its foot -- a site, a geom, or a body plus an offset in its frame, whichever the file has --
and adds what a file cannot say (standing height, gaits, knot noise, start keyframe, initial
nominal; see ``conf/robot/go2.yaml`` for the fields). Legs and actuators may come in any order.

What the loader changes, so that the model keeps the contract of :mod:`mppi_torch.robots.robot`:
the floating base body is named ``trunk`` and each foot's collision geom ``<leg>_foot`` (the
references to them follow), a site ``<leg>_foot`` marks each foot point, the file's actuators
become position servos (actuator i driving joint i) with the limits and gains the file gives them
(a torque motor's limit becomes the servo's force limit; its gains come from ``servo_gains``),
keyframes hold their pose, and the file's solver options give way to the task's and planner's.

What a map may hold is listed once, in :mod:`mppi_torch.robots.map_keys` (docs/robot-map.md explains
each key); a robot left without a stand_height reads it from a standing keyframe (`standing_height`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from mppi_torch.gait import JOINT_KINDS, LEG_NAMES
from mppi_torch.robots.map_keys import FOOT_KEYS, LEG_KEYS, MAP_KEYS, check_map_keys  # noqa: F401 (the map's keys)
from mppi_torch.robots.physics import FOOT_SUFFIX, TRUNK, set_position_servo

_SITE_SIZE = [0.005, 0.005, 0.005]

# the keyframes a standing height is read from when the map gives none (Menagerie's quadrupeds stand in 'home')
STANDING_KEYFRAMES = ("stand", "standing", "home")


@dataclass(frozen=True)
class FootMap:
    """Where one foot is: a site, a geom (its centre), or a body plus an offset (m) in its frame."""

    site: str | None = None
    geom: str | None = None
    body: str | None = None
    offset: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class LegMap:
    joints: tuple[str, str, str]  # hip (abduction), thigh, calf
    actuators: tuple[str, str, str] | None  # None: the actuator driving each joint
    foot: FootMap
    defaulted: bool = False  # left out of the map: the default names, which the file may not have


@dataclass(frozen=True)
class MjcfMap:
    """The names of a file's legs (every leg), its floating base (None: the free joint's body) and the
    servo gains for a file whose actuators are torque motors."""

    legs: dict[str, LegMap]
    trunk: str | None = None
    servo_gains: tuple[float, float] | None = None

    @classmethod
    def from_config(cls, cfg: Any) -> "MjcfMap":
        """From a robot config's ``legs``, ``trunk``, ``servo_gains`` (:class:`mppi_torch.config.RobotConfig`);
        a leg left out is named as the built-in robots name theirs: ``FL_hip_joint``, ..., foot site ``FL_foot``."""
        given = dict(cfg.legs or {})
        unknown = sorted(set(given) - set(LEG_NAMES))
        if unknown:
            raise ValueError(f"legs has {unknown}; the legs are {list(LEG_NAMES)}")
        legs = {}
        for leg in LEG_NAMES:
            if leg not in given:
                legs[leg] = LegMap(tuple(f"{leg}_{kind}_joint" for kind in JOINT_KINDS), None,
                                   FootMap(site=f"{leg}{FOOT_SUFFIX}"), defaulted=True)
                continue
            g = given[leg]
            joints = tuple(g.joints)
            if len(joints) != 3:
                raise ValueError(f"legs.{leg}.joints={list(joints)} must name 3 joints: hip (abduction), thigh, calf")
            actuators = tuple(g.actuators) if g.actuators else None
            if actuators is not None and len(actuators) != 3:
                raise ValueError(f"legs.{leg}.actuators={list(actuators)} must name 3 actuators (hip, thigh, calf)")
            f = g.foot
            chosen = [k for k in ("site", "geom", "body") if getattr(f, k)]
            if len(chosen) != 1:
                raise ValueError(f"legs.{leg}.foot gives {chosen or 'nothing'}; give one of site, geom, or body (with offset)")
            if f.body and (f.offset is None or len(f.offset) != 3):
                raise ValueError(f"legs.{leg}.foot.body={f.body!r} needs offset=[x, y, z] (m), the foot centre in its frame")
            if not f.body and f.offset is not None:
                raise ValueError(f"legs.{leg}.foot.offset is read with foot.body only")
            foot = FootMap(f.site, f.geom, f.body, tuple(float(v) for v in f.offset) if f.body else None)
            legs[leg] = LegMap(joints, actuators, foot)
        gains = tuple(float(v) for v in cfg.servo_gains) if cfg.servo_gains else None
        if gains is not None and (len(gains) != 2 or not gains[0] > 0 or not gains[1] >= 0):
            raise ValueError(f"servo_gains={list(cfg.servo_gains)} must be [kp > 0, kv >= 0]")
        return cls(legs, cfg.trunk, gains)

    def joint_names(self) -> dict[str, tuple[str, str, str]]:
        """leg -> the file's (hip, thigh, calf) joint names."""
        return {leg: m.joints for leg, m in self.legs.items()}


# --- renaming with the references that name the element ---------------------------------------

_OBJ = mujoco.mjtObj


def _rename(spec: mujoco.MjSpec, element: Any, new: str, kind: str) -> None:
    """Rename a body or geom and every reference to it (excludes, pairs, sensors, equalities, cameras,
    lights); ValueError if another element of its kind has that name."""
    old = element.name
    if old == new:
        return
    if getattr(spec, kind)(new) is not None:
        raise ValueError(f"the MJCF already has a {kind} named {new!r}, the name this toolkit gives its "
                         f"{'floating base' if kind == 'body' else 'feet'}; rename it in the file")
    objtypes = {"body": (_OBJ.mjOBJ_BODY, _OBJ.mjOBJ_XBODY), "geom": (_OBJ.mjOBJ_GEOM,)}[kind]
    element.name = new
    if kind == "body":
        for exclude in spec.excludes:
            exclude.bodyname1 = new if exclude.bodyname1 == old else exclude.bodyname1
            exclude.bodyname2 = new if exclude.bodyname2 == old else exclude.bodyname2
        for item in [*spec.cameras, *spec.lights]:
            if item.targetbody == old:
                item.targetbody = new
    else:
        for pair in spec.pairs:
            pair.geomname1 = new if pair.geomname1 == old else pair.geomname1
            pair.geomname2 = new if pair.geomname2 == old else pair.geomname2
    for sensor in spec.sensors:
        if sensor.objtype in objtypes and sensor.objname == old:
            sensor.objname = new
        if sensor.reftype in objtypes and sensor.refname == old:
            sensor.refname = new
    for equality in spec.equalities:
        if equality.objtype in objtypes:
            equality.name1 = new if equality.name1 == old else equality.name1
            equality.name2 = new if equality.name2 == old else equality.name2


# --- loading --------------------------------------------------------------------------------------


def _read_spec(path: Path) -> mujoco.MjSpec:
    if not path.is_file():
        raise ValueError(f"path={str(path)!r}: no such file")
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as err:
        raise ValueError(f"path={str(path)!r} is not an MJCF MuJoCo reads: {str(err).strip().splitlines()[0]}") from None
    if spec.compiler.degree:
        raise ValueError(f"path={str(path)!r} gives its angles in degrees (MJCF's default); the scenes here are in "
                         'radians: add <compiler angle="radian"/> to the file and write its angles in radians')
    if spec.worldbody.geoms:
        raise ValueError(f"path={str(path)!r} has geoms of its own in the world ({[g.name for g in spec.worldbody.geoms]}): "
                         "give the robot's file, not a scene (the task adds the ground and terrain)")
    # the task and planner presets set the solver options; the file's (iterations, cone, flags) give way
    fresh = mujoco.MjSpec().option
    for name in [n for n in dir(fresh) if not n.startswith("_")]:
        setattr(spec.option, name, getattr(fresh, name))
    return spec


def _trunk(spec: mujoco.MjSpec, mapping: MjcfMap) -> mujoco.MjsBody:
    if mapping.trunk is not None:
        body = spec.body(mapping.trunk)
        if body is None:
            raise ValueError(f"trunk={mapping.trunk!r}: the MJCF has no such body; it has {[b.name for b in spec.bodies if b.name]}")
    else:
        free = [j for j in spec.joints if j.type == mujoco.mjtJoint.mjJNT_FREE]
        if len(free) != 1:
            raise ValueError(f"the MJCF has {len(free)} free joints; name the floating base body with trunk=NAME")
        body = free[0].parent
    joints = [j.type for j in body.joints]
    if not joints or joints[0] != mujoco.mjtJoint.mjJNT_FREE or body.parent.name != "world":
        raise ValueError(f"trunk={body.name!r} must be a body of the world whose first joint is a free joint")
    return body


def _joint(spec: mujoco.MjSpec, leg: str, name: str) -> mujoco.MjsJoint:
    joint = spec.joint(name)
    if joint is None:
        hinges = [j.name for j in spec.joints if j.type == mujoco.mjtJoint.mjJNT_HINGE]
        raise ValueError(f"legs.{leg}.joints: the MJCF has no joint {name!r}; its hinge joints are {hinges}")
    if joint.type != mujoco.mjtJoint.mjJNT_HINGE:
        raise ValueError(f"legs.{leg}.joints: joint {name!r} is not a hinge")
    return joint


def _check_default_names(spec: mujoco.MjSpec, leg: str, m: LegMap) -> None:
    """A leg the map leaves out must be in the file under the default names; else name it as missing."""
    missing = [f"joint {name!r}" for name in m.joints if spec.joint(name) is None]
    if spec.site(m.foot.site) is None:
        missing.append(f"site {m.foot.site!r}")
    if missing:
        raise ValueError(f"legs.{leg} is missing: the map leaves leg {leg} out, and the MJCF has no {', '.join(missing)} "
                         f"(the default names tried: joints {list(m.joints)}, foot site {m.foot.site!r}); map it as "
                         f"legs.{leg}: {{joints: [hip, thigh, calf], foot: {{site: ...}} or {{geom: ...}} or {{body: ..., offset: [x, y, z]}}}}")


def _servo(model: mujoco.MjModel, actuator: int, joint: int, gains: tuple[float, float] | None, where: str) -> tuple:
    """(kp, kv, ctrlrange, forcerange) of the servo replacing compiled `actuator` on `joint`."""
    name = model.actuator(actuator).name or f"#{actuator}"
    fixed = (model.actuator_gaintype[actuator] == mujoco.mjtGain.mjGAIN_FIXED
             and model.actuator_dyntype[actuator] == mujoco.mjtDyn.mjDYN_NONE)
    gain, bias = model.actuator_gainprm[actuator], model.actuator_biasprm[actuator]
    servo = fixed and model.actuator_biastype[actuator] == mujoco.mjtBias.mjBIAS_AFFINE and bias[1] == -gain[0]
    motor = fixed and model.actuator_biastype[actuator] == mujoco.mjtBias.mjBIAS_NONE
    ctrl_limited, force_limited = model.actuator_ctrllimited[actuator], model.actuator_forcelimited[actuator]
    if servo:
        ctrlrange = model.actuator_ctrlrange[actuator] if ctrl_limited else model.jnt_range[joint]
        if not force_limited:
            raise ValueError(f"{where}: actuator {name!r} has no force limit (forcerange); give it the motor's torque limit")
        kp, kv = gains if gains is not None else (float(gain[0]), float(-bias[2]))
        return kp, kv, list(ctrlrange), list(model.actuator_forcerange[actuator])
    if motor:
        if gains is None:
            raise ValueError(f"{where}: actuator {name!r} is a torque motor; give the servo gains as "
                             "servo_gains=[kp, kv] (N m/rad, N m s/rad)")
        if ctrl_limited:
            torque = model.actuator_gear[actuator, 0] * gain[0] * model.actuator_ctrlrange[actuator]
        elif force_limited:
            torque = model.actuator_forcerange[actuator]
        else:
            raise ValueError(f"{where}: motor {name!r} has no torque limit (ctrlrange or forcerange)")
        return gains[0], gains[1], list(model.jnt_range[joint]), sorted(float(v) for v in torque)
    raise ValueError(f"{where}: actuator {name!r} is neither a position servo nor a torque motor")


def _leg_actuators(model: mujoco.MjModel, leg: str, m: LegMap) -> list[int]:
    """The compiled ids of the actuators driving the leg's three joints."""
    found = []
    for i, joint_name in enumerate(m.joints):
        joint = model.joint(joint_name).id
        drives = [a for a in range(model.nu) if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
                  and model.actuator_trnid[a, 0] == joint]
        if m.actuators is not None:
            names = [model.actuator(a).name for a in range(model.nu)]
            if m.actuators[i] not in names:
                raise ValueError(f"legs.{leg}.actuators: the MJCF has no actuator {m.actuators[i]!r}; it has {names}")
            actuator = names.index(m.actuators[i])
            if actuator not in drives:
                raise ValueError(f"legs.{leg}.actuators: actuator {m.actuators[i]!r} does not drive joint {joint_name!r}")
        elif len(drives) != 1:
            raise ValueError(f"legs.{leg}: {len(drives)} actuators drive joint {joint_name!r}; "
                             f"name the one to use in legs.{leg}.actuators")
        else:
            actuator = drives[0]
        found.append(actuator)
    return found


def _foot(spec: mujoco.MjSpec, model: mujoco.MjModel, leg: str, foot: FootMap) -> tuple[mujoco.MjsBody, np.ndarray, Any]:
    """(body, foot point in its frame, the foot geom if the map names one), the point as compiled
    (class defaults and fromto resolved)."""
    if foot.site:
        site = spec.site(foot.site)
        if site is None:
            raise ValueError(f"legs.{leg}.foot.site: the MJCF has no site {foot.site!r}; it has {[s.name for s in spec.sites]}")
        return site.parent, model.site(foot.site).pos.copy(), None
    if foot.geom:
        geom = spec.geom(foot.geom)
        if geom is None:
            raise ValueError(f"legs.{leg}.foot.geom: the MJCF has no geom {foot.geom!r}; "
                             f"its named geoms are {[g.name for g in spec.geoms if g.name]}")
        return geom.parent, model.geom(foot.geom).pos.copy(), geom
    body = spec.body(foot.body)
    if body is None:
        raise ValueError(f"legs.{leg}.foot.body: the MJCF has no body {foot.body!r}; it has {[b.name for b in spec.bodies if b.name]}")
    return body, np.array(foot.offset), None


def _nearest_collision_geom(model: mujoco.MjModel, spec_body: mujoco.MjsBody, point: np.ndarray, leg: str):
    """The collision geom of the body whose centre is nearest the foot point."""
    body = model.body(spec_body.name)
    ids = range(body.geomadr[0], body.geomadr[0] + body.geomnum[0])  # the body's geoms, in its spec order
    candidates = [(float(np.linalg.norm(model.geom_pos[i] - point)), k) for k, i in enumerate(ids)
                  if model.geom_contype[i] or model.geom_conaffinity[i]]
    if not candidates:
        raise ValueError(f"legs.{leg}.foot: body {spec_body.name!r} has no collision geom; name the foot's with foot.geom")
    return spec_body.geoms[min(candidates)[1]]


def _compile(spec: mujoco.MjSpec, path: Path) -> mujoco.MjModel:
    try:
        return spec.compile()
    except ValueError as err:
        raise ValueError(f"path={str(path)!r} does not compile: {str(err).strip().splitlines()[0]}") from None


def load_mjcf(path: Path, mapping: MjcfMap) -> mujoco.MjSpec:
    """The file's robot as a spec keeping the robot contract (module docstring); no scene options.

    Raises:
        ValueError: a missing file, joint, actuator, site, geom or body, naming it and what the file has.
    """
    path = Path(path)
    spec = _read_spec(path)
    trunk = _trunk(spec, mapping)
    for leg, m in mapping.legs.items():
        if m.defaulted:
            _check_default_names(spec, leg, m)
        for name in m.joints:
            _joint(spec, leg, name)
    mapped = {name for m in mapping.legs.values() for name in m.joints}
    extra = [j.name for j in spec.joints if j.type != mujoco.mjtJoint.mjJNT_FREE and j.name not in mapped]
    if len(mapped) != 12 or extra:
        raise ValueError(f"the legs map {len(mapped)} distinct joints and the MJCF has {extra or 'no'} other joints; "
                         "a quadruped here has the 12 leg joints and its free joint only")
    _rename(spec, trunk, TRUNK, "body")
    model = _compile(spec, path)  # read compiled: class defaults, autolimits and fromto resolved
    actuators = {leg: _leg_actuators(model, leg, m) for leg, m in mapping.legs.items()}
    if model.nu != 12 or len({a for acts in actuators.values() for a in acts}) != 12:
        raise ValueError(f"the MJCF has {model.nu} actuators; the 12 leg joints need one each and no others")
    servos = {}
    for leg, m in mapping.legs.items():
        for actuator, joint_name in zip(actuators[leg], m.joints):
            servos[joint_name] = _servo(model, actuator, model.joint(joint_name).id, mapping.servo_gains, f"legs.{leg}")
    feet = {leg: _foot(spec, model, leg, m.foot) for leg, m in mapping.legs.items()}

    order = [model.joint(i).name for i in range(1, model.njnt)]
    for actuator, joint in zip(spec.actuators, order):  # actuator i drives joint i from now on
        set_position_servo(actuator, joint, *servos[joint])
    for key, qpos in zip(spec.keys, model.key_qpos):
        key.ctrl = list(qpos[7:])  # the servos hold the keyframe's pose
    for leg, (body, point, geom) in feet.items():
        if geom is None:
            geom = _nearest_collision_geom(model, body, point, leg)
        elif not (model.geom(geom.name).contype[0] or model.geom(geom.name).conaffinity[0]):
            raise ValueError(f"legs.{leg}.foot.geom: geom {geom.name!r} does not collide (contype = conaffinity = 0)")
        _rename(spec, geom, f"{leg}{FOOT_SUFFIX}", "geom")
        site = spec.site(f"{leg}{FOOT_SUFFIX}")
        if site is None:
            body.add_site(name=f"{leg}{FOOT_SUFFIX}", pos=list(point), size=_SITE_SIZE)
        elif site.parent.name != body.name or not np.allclose(model.site(site.name).pos, point):
            raise ValueError(f"the MJCF has a site {site.name!r} away from leg {leg}'s foot; rename it in the file")
    return spec


def standing_height(spec: mujoco.MjSpec, mapping: MjcfMap) -> tuple[float, str]:
    """(stand_height, keyframe): the foot centre below the hip (abduction) joint, m, averaged over the
    legs, in the file's first standing keyframe (`STANDING_KEYFRAMES`), for a map that gives none.

    spec: as `load_mjcf` returns it (the feet marked by their ``<leg>_foot`` sites).
    Raises:
        ValueError: the file has no standing keyframe, naming the ones it has.
    """
    model = spec.compile()
    names = [model.key(i).name for i in range(model.nkey)]
    standing = [name for name in STANDING_KEYFRAMES if name in names]
    if not standing:
        raise ValueError(f"stand_height is missing, and the MJCF has no standing keyframe to read it from "
                         f"(named one of {list(STANDING_KEYFRAMES)}; it has {[n for n in names if n]}): give stand_height (m, the foot "
                         "centre below the hip abduction joint while standing) in the map")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(standing[0]).id)
    mujoco.mj_kinematics(model, data)
    drops = [data.xanchor[model.joint(m.joints[0]).id][2] - data.site_xpos[model.site(f"{leg}{FOOT_SUFFIX}").id][2]
             for leg, m in mapping.legs.items()]
    return round(float(np.mean(drops)), 4), standing[0]
