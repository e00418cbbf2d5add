"""A quadruped as the controller sees it: :class:`Robot`, made once from a robot config (``conf/robot/``).

A robot is one model -- a builder function such as :func:`mppi_torch.robots.go1.add_go1`, or an MJCF
file mapped onto the legs by :mod:`mppi_torch.robots.mjcf` -- plus one YAML that gives what a model
cannot say: its standing height, its gaits' parameters, the knot noise, the start keyframe and the
initial nominal. The rest -- the legs' order and lengths for the IK, the control limits, the servo
gains -- is read from the compiled model, so each number is written once, in the model.

Whoever builds it, the robot's model holds what scenes, plants and metrics rely on:

* a body ``trunk`` whose free joint is the model's first joint, then 12 hinge joints, each leg's
  hip (abduction), thigh and calf joint (legs FL, FR, RL, RR in any order, each leg's three in
  that order; the hip axis along x, the others along y, the links' frames aligned with the
  trunk's). A builder names them ``<leg>_hip_joint``, ...; an MJCF's map names the file's;
* 12 position servos, actuator i driving joint i, so ``ctrl`` and ``qpos[7:]`` share one order;
* per leg a foot geom and a foot site, both ``<leg>_foot``;
* the keyframes its YAML names.

Arrays of a robot (limits, nominal, gait tables) are in that joint order, the model's.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

import mujoco
import numpy as np

from mppi_torch.gait import JOINT_KINDS, LEG_NAMES, GaitParams, GaitReference, LegKinematics, check_reach
from mppi_torch.robots.physics import FOOT_SUFFIX, TRUNK

# a built-in model's builder: adds the robot (bodies, joints, servos, keyframes) to a radian MjSpec
BUILDERS: dict[str, str] = {"go1": "mppi_torch.robots.go1.add_go1", "go2": "mppi_torch.robots.go2.add_go2"}
MJCF = "mjcf"  # the model kind of a robot read from an MJCF file (robot.path)

# how far (m, rad) a model may be from the kinematics the IK assumes (a leg in one plane, aligned frames)
_GEOMETRY_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Robot:
    """A quadruped: its model and what the controller needs of it.

    Attributes:
        name: the robot's name (the result rows' ``robot`` column).
        new_spec: a fresh MjSpec holding the robot alone, without a scene's options (each call a new one).
        legs: (4,) the legs' kinematics in the model's joint order.
        ctrl_min, ctrl_max: (12,) the servos' control range (rad), joint order.
        kp, kv: the servos' gains in the model (N m/rad, N m s/rad); a task's model config may set others.
        stand_height: foot centre below the abduction joints while standing (m): the gaits' stance
            height and the trunk height tasks' waypoints follow.
        start_keyframe: the keyframe episodes start from.
        initial_nominal: (12,) the controllers' first nominal action (rad), joint order.
        gaits: gait name -> its parameters (stance height and all, dt 0.01 s).
        noise_sigma: gait name -> knot noise (3,) hip, thigh, calf (every leg) or (12,) joint order.
        keyframes: the model's keyframe names.
        joint_names: (12,) the model's leg joints, joint order.
    """

    name: str
    new_spec: Callable[[], mujoco.MjSpec]
    legs: tuple[LegKinematics, ...]
    ctrl_min: tuple[float, ...]
    ctrl_max: tuple[float, ...]
    kp: float
    kv: float
    stand_height: float
    start_keyframe: str
    initial_nominal: tuple[float, ...]
    gaits: Mapping[str, GaitParams]
    noise_sigma: Mapping[str, tuple[float, ...]]
    keyframes: tuple[str, ...]
    joint_names: tuple[str, ...]

    @property
    def action_dim(self) -> int:
        """m, the number of servos (12)."""
        return len(self.ctrl_min)

    @property
    def trunk_body(self) -> str:
        """The body every scene of this robot names its floating base (`physics.TRUNK`): the body
        the plants push and weigh, the cameras and the render grid follow."""
        return TRUNK

    @property
    def leg_names(self) -> tuple[str, ...]:
        """The legs in the model's joint order."""
        return tuple(leg.name for leg in self.legs)

    def gait(self, name: str, overrides: Mapping[str, Any] | None = None) -> GaitParams:
        """The robot's gait ``name``, some fields replaced by ``overrides``; ValueError naming an
        unknown gait or field and the valid ones."""
        if name not in self.gaits:
            raise ValueError(f"unknown gait {name!r} for robot {self.name!r}; choose one of {sorted(self.gaits)}")
        return self.gaits[name].replaced(overrides)

    def gait_reference(self, name: str, dt: float) -> GaitReference:
        """The joint references of gait ``name`` at one row per ``dt`` seconds."""
        return GaitReference.from_params(self.gait(name, {"dt": dt}), self.legs)


def _import_builder(path: str) -> Callable[[mujoco.MjSpec], Any]:
    module, _, name = path.rpartition(".")
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as err:
        raise ValueError(f"model={path!r} cannot be imported ({err}); valid: {sorted(BUILDERS)}, {MJCF!r} "
                         "or module.function") from None


JointNames = Mapping[str, tuple[str, str, str]]  # leg -> its (hip, thigh, calf) joints' names in the model


def _builder_joint_names() -> JointNames:
    return {leg: tuple(f"{leg}_{kind}_joint" for kind in JOINT_KINDS) for leg in LEG_NAMES}


def _spec_factory(cfg: Any) -> tuple[Callable[[], mujoco.MjSpec], JointNames]:
    """A function making the robot's bare spec (its builder on a fresh radian spec, or its mapped
    MJCF), and the names of the legs' joints in it."""
    if cfg.model == MJCF:
        from mppi_torch.robots.mjcf import MjcfMap, load_mjcf

        if not cfg.path:
            raise ValueError("path is missing: model 'mjcf' reads the robot from an MJCF file (robot.path=FILE.xml)")
        mapping = MjcfMap.from_config(cfg)
        return functools.partial(load_mjcf, Path(cfg.path), mapping), mapping.joint_names()
    if cfg.legs:
        raise ValueError(f"legs names an MJCF's joints and feet; model={cfg.model!r} builds its robot in code")
    if cfg.path:
        raise ValueError(f"path={cfg.path!r} is read by model 'mjcf' only; model={cfg.model!r} builds its robot in code")
    if cfg.model not in BUILDERS and "." not in cfg.model:
        raise ValueError(f"model={cfg.model!r}; valid: {sorted(BUILDERS)}, {MJCF!r} (robot.path) or module.function")
    builder = _import_builder(BUILDERS.get(cfg.model, cfg.model))

    def new_spec() -> mujoco.MjSpec:
        spec = mujoco.MjSpec()
        spec.modelname = cfg.name
        spec.compiler.degree = False  # everything in this package is in radians
        builder(spec)
        return spec

    return new_spec, _builder_joint_names()


def _offset(model: mujoco.MjModel, child_body: int, child_point: np.ndarray, parent_joint: int) -> np.ndarray:
    """(3,) a point of `child_body` (in its frame) from `parent_joint`'s anchor, in the parent body's frame
    (the child's frame is aligned with its parent's: checked before)."""
    return model.body_pos[child_body] + child_point - model.jnt_pos[parent_joint]


def _check_aligned(model: mujoco.MjModel, body: int, where: str) -> None:
    if not np.allclose(model.body_quat[body], [1.0, 0.0, 0.0, 0.0], atol=_GEOMETRY_TOLERANCE):
        raise ValueError(f"{where}: body {model.body(body).name!r} is rotated (quat {model.body_quat[body].tolist()}) "
                         "against its parent; the leg IK needs the leg's link frames aligned with the trunk's")


def _check_axis(model: mujoco.MjModel, joint: int, axis: tuple[float, float, float]) -> None:
    if not np.allclose(model.jnt_axis[joint], axis, atol=_GEOMETRY_TOLERANCE):
        raise ValueError(f"joint {model.joint(joint).name!r} turns about {model.jnt_axis[joint].tolist()}; the leg IK "
                         f"needs {list(axis)} (hip: x, thigh and calf: y, in the link's frame)")


def _read_leg(model: mujoco.MjModel, leg: str, joints: tuple[str, str, str]) -> LegKinematics:
    """One leg's kinematics from the compiled model (its joints named ``joints``)."""
    hip, thigh, calf = (model.joint(name).id for name in joints)
    for joint, axis in ((hip, (1.0, 0.0, 0.0)), (thigh, (0.0, 1.0, 0.0)), (calf, (0.0, 1.0, 0.0))):
        _check_axis(model, joint, axis)
    thigh_body, calf_body = model.jnt_bodyid[thigh], model.jnt_bodyid[calf]
    for body in (model.jnt_bodyid[hip], thigh_body, calf_body):
        _check_aligned(model, body, f"leg {leg}")
    for kind in (mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_GEOM):
        if mujoco.mj_name2id(model, kind, f"{leg}{FOOT_SUFFIX}") < 0:
            raise ValueError(f"leg {leg}: the model has no foot {kind.name[6:].lower()} named {leg}{FOOT_SUFFIX!r}")
    site = model.site(f"{leg}{FOOT_SUFFIX}")
    if site.bodyid[0] != calf_body:
        raise ValueError(f"leg {leg}: its foot site sits on body {model.body(site.bodyid[0]).name!r}, not on the "
                         f"calf joint's body {model.body(calf_body).name!r}")
    lateral = _offset(model, thigh_body, model.jnt_pos[thigh], hip)
    upper = _offset(model, calf_body, model.jnt_pos[calf], thigh)
    lower = site.pos - model.jnt_pos[calf]
    side = 1.0 if leg[1] == "L" else -1.0
    for what, vector, planar in (("thigh joint from the hip joint", lateral, (0, 2)),
                                 ("calf joint from the thigh joint", upper, (1,)),
                                 ("foot from the calf joint", lower, (1,))):
        if np.any(np.abs(vector[list(planar)]) > _GEOMETRY_TOLERANCE):
            raise ValueError(f"leg {leg}: the {what} is at {vector.tolist()} m; the leg IK needs the thigh offset along "
                             "y alone and the thigh and calf in their x-z plane")
    if not side * lateral[1] > 0:
        raise ValueError(f"leg {leg}: its thigh joint is at y = {lateral[1]:g} m from the hip joint, on the other side")
    return LegKinematics(
        name=leg,
        hip_lateral=float(abs(lateral[1])),
        # hypot(0, z) is |z| exactly: a link along z keeps its length to the last bit
        thigh_length=float(np.hypot(upper[0], upper[2])),
        calf_length=float(np.hypot(lower[0], lower[2])),
        thigh_lower=float(model.jnt_range[thigh, 0]),
    )


def _leg_order(model: mujoco.MjModel, joint_names: JointNames) -> tuple[str, ...]:
    """The legs in the model's joint order; ValueError unless its joints are the contract's."""
    trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, TRUNK)
    if trunk < 0 or model.njnt < 1 or model.jnt_type[0] != mujoco.mjtJoint.mjJNT_FREE or model.jnt_bodyid[0] != trunk:
        raise ValueError(f"the model's first joint must be the free joint of body {TRUNK!r}")
    names = [model.joint(i).name for i in range(1, model.njnt)]
    count = len(LEG_NAMES) * len(JOINT_KINDS)
    if len(names) != count or (model.nq, model.nv) != (7 + count, 6 + count):
        raise ValueError(f"the model has joints {names}; a quadruped here has a free joint and 12 hinges")
    leg_of = {name: leg for leg, joints in joint_names.items() for name in joints}
    missing = sorted(set(leg_of) - set(names))
    if missing:
        raise ValueError(f"the model has no joint(s) {missing}; its hinge joints are {names}")
    legs = tuple(leg_of[names[3 * i]] for i in range(4))
    want = [name for leg in legs for name in joint_names[leg]]
    if names != want:
        raise ValueError(f"the model's joints come as {names}; each leg's hip, thigh, calf must follow one another, "
                         f"as {want}")
    return legs


def _read_servos(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray, float, float]:
    """ctrl_min, ctrl_max (12,) and the one kp, kv of the model's position servos."""
    if model.nu != model.njnt - 1 or any(model.actuator_trnid[i, 0] != i + 1 for i in range(model.nu)):
        raise ValueError("the model's actuators must be one per leg joint, actuator i driving joint i + 1")
    kp, kv = model.actuator_gainprm[:, 0], -model.actuator_biasprm[:, 2]
    if not (np.all(kp == kp[0]) and np.all(kv == kv[0])):
        raise ValueError(f"the servos' gains differ (kp {kp.tolist()}, kv {kv.tolist()}); one kp and kv serve all joints")
    return model.actuator_ctrlrange[:, 0].copy(), model.actuator_ctrlrange[:, 1].copy(), float(kp[0]), float(kv[0])


def _per_joint(legs: tuple[LegKinematics, ...], values: Any, what: str) -> tuple[float, ...]:
    """(12,) joint order from one leg's (hip, thigh, calf), the hip mirrored (negated) on the right legs."""
    values = [float(v) for v in values]
    if len(values) != 3:
        raise ValueError(f"{what}={values} must have 3 values: one leg's hip, thigh, calf")
    return tuple(v for leg in legs for v in (leg.side * values[0], values[1], values[2]))


def _gaits(cfg: Any, legs: tuple[LegKinematics, ...]) -> dict[str, GaitParams]:
    gaits = {}
    for name, g in dict(cfg.gaits).items():
        stand = g.stand_height if g.stand_height is not None else cfg.stand_height
        try:
            params = GaitParams(name, period_s=g.period_s, duty_factor=g.duty_factor, swing_height=g.swing_height,
                                step_velocity=g.step_velocity, stand_height=stand, pair_phase_offset=g.pair_phase_offset)
            check_reach(params, legs)
        except ValueError as err:
            raise ValueError(f"gaits.{name}: {err}") from None
        gaits[name] = params
    if not gaits:
        raise ValueError("gaits is empty: a robot needs its gaits' parameters (in_place, walk, ...)")
    return gaits


def _noise_sigma(cfg: Any) -> dict[str, tuple[float, ...]]:
    sigma = {gait: tuple(float(v) for v in values) for gait, values in dict(cfg.noise_sigma).items()}
    for gait, values in sigma.items():
        if len(values) not in (3, 12) or not all(v >= 0 for v in values):
            raise ValueError(f"noise_sigma.{gait}={list(values)} must be 3 (hip, thigh, calf) or 12 values >= 0")
    missing = sorted(set(cfg.gaits) - set(sigma))
    if missing:
        raise ValueError(f"noise_sigma has no entry for gait(s) {missing} (has {sorted(sigma)})")
    return sigma


def _key(cfg: Any) -> str:
    """What makes two robot configs the same robot: the config and, for an MJCF, the file's bytes."""
    text = repr(cfg)
    if getattr(cfg, "model", None) == MJCF and cfg.path and Path(cfg.path).is_file():
        text += hashlib.sha256(Path(cfg.path).read_bytes()).hexdigest()
    return text


_ROBOTS: dict[str, Robot] = {}


def make_robot(cfg: Any) -> Robot:
    """The robot of a robot config (:class:`mppi_torch.config.RobotConfig`), made once per config.

    Raises:
        ValueError: a bad config or model, naming the bad value (a missing joint, site, keyframe, ...)
            and the valid choices.
    """
    key = _key(cfg)
    if key not in _ROBOTS:
        _ROBOTS[key] = _make_robot(cfg)
    return _ROBOTS[key]


def _make_robot(cfg: Any) -> Robot:
    for field_name in ("stand_height", "start_keyframe", "initial_nominal"):
        if getattr(cfg, field_name) is None:
            raise ValueError(f"{field_name} is missing: the robot's YAML gives it (robot.map's for an MJCF)")
    new_spec, joint_names = _spec_factory(cfg)
    spec = new_spec()  # an MJCF's mapping errors name the missing part themselves
    try:
        model = spec.compile()
    except ValueError as err:  # MuJoCo's compiler errors name the element
        raise ValueError(f"model={cfg.model!r} does not compile: {str(err).strip().splitlines()[0]}") from None
    legs = tuple(_read_leg(model, leg, joint_names[leg]) for leg in _leg_order(model, joint_names))
    ctrl_min, ctrl_max, kp, kv = _read_servos(model)
    keyframes = tuple(model.key(i).name for i in range(model.nkey))
    if cfg.start_keyframe not in keyframes:
        raise ValueError(f"start_keyframe={cfg.start_keyframe!r} is not a keyframe of the model; it has {list(keyframes)}")
    if not 0 < cfg.stand_height < min(leg.reach for leg in legs):
        raise ValueError(f"stand_height={cfg.stand_height!r} must be in (0, {min(leg.reach for leg in legs)!r}): "
                         "the foot below the abduction joint while standing, at most the leg's reach (m)")
    return Robot(
        name=cfg.name,
        new_spec=new_spec,
        legs=legs,
        ctrl_min=tuple(float(v) for v in ctrl_min),
        ctrl_max=tuple(float(v) for v in ctrl_max),
        kp=kp,
        kv=kv,
        stand_height=float(cfg.stand_height),
        start_keyframe=cfg.start_keyframe,
        initial_nominal=_per_joint(legs, cfg.initial_nominal, "initial_nominal"),
        gaits=_gaits(cfg, legs),
        noise_sigma=_noise_sigma(cfg),
        keyframes=keyframes,
        joint_names=tuple(model.joint(i).name for i in range(1, model.njnt)),
    )
