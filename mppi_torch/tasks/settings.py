"""A run's task schema (conf/task/*.yaml, typed `TaskConfig`): its waypoints, cost weights, terrain
(`TerrainConfig`, built by `mppi_torch.scenes`) and the physics options of its planning model and
plant (`ModelConfig`), with their value checks. A paper task's terrain is read back from its YAML
(`paper_terrain`), so the stairs' and the box's numbers stand in the task files alone.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

from omegaconf import MISSING

from ..errors import ConfigError, check as _check
from ..paths import CONF_DIR

CONES = ("pyramidal", "elliptic")
CONDIMS = (1, 3, 4, 6)  # MuJoCo's contact dimensionalities: frictionless, sliding, + torsional, + rolling
SOLVERS = ("newton", "cg")  # the two constraint solvers MuJoCo Warp implements


@dataclass
class WaypointConfig:
    position: List[float] = MISSING  # world (x, y, z) goal for the trunk
    cmd_vel: List[float] = field(default_factory=lambda: [0.0, 0.0])  # body-frame (vx, vy)
    gait: str = "in_place"
    wait_steps: int = 0  # control steps to stay within the threshold before moving on
    threshold: float = 0.2  # m, distance at which the waypoint counts as reached


@dataclass
class CostWeightsConfig:
    """Per-step cost weights, one named entry per term (reference study's per-task values)."""

    position_l1: List[float] = field(default_factory=lambda: [300.0, 300.0, 500.0])
    orientation: float = 400000.0  # on (1 - |<q, q_ref>|)^2
    joint_position: float = 800.0
    base_linear_velocity: List[float] = field(default_factory=lambda: [1.0, 1e-4, 1e-4])  # body frame
    base_angular_velocity: List[float] = field(default_factory=lambda: [1e-4, 1e-4, 1e-4])
    joint_velocity: float = 0.1
    torque: float = 0.001  # on the PD torque estimate kp (u - q) - kd qdot, squared
    # the torque estimate's gains are the cost's own, the reference code's kp 50, kd 3 for every
    # robot: they scale a penalty, they are not the servos' (the Go1's kp 55, the stairs task's 60),
    # and taking a robot's servo gains here would change every episode's cost
    torque_kp: float = 50.0
    torque_kd: float = 3.0


@dataclass
class ModelConfig:
    """Physics options of one model (planning model or plant)."""

    cone: str = "pyramidal"
    impratio: float = 100.0
    # position-servo gains (N m/rad, N m s/rad); None: the robot's (its model's servos)
    kp: Optional[float] = None
    kv: Optional[float] = None
    timestep: float = 0.01
    contact_override: bool = False  # MuJoCo's enableflags override: friction 1, margin 0
    override_solref: List[float] = field(default_factory=lambda: [0.02, 1.0])
    terrain_friction: float = 1.0
    robot_collision: str = "all"  # "feet": only the feet collide (a cheaper planning model)
    # solver iteration caps (None: MuJoCo's defaults, 100 / 50); fewer is a cheaper planner
    solver_iterations: Optional[int] = None
    ls_iterations: Optional[int] = None
    # None: MuJoCo's default (Newton). "cg" does no Cholesky factorisation per iteration, but on
    # the stairs it needs ~10x the iterations (docs/results/solver_iterations), so it is no cheaper
    solver: Optional[str] = None
    tolerance: Optional[float] = None  # solver tolerance (None: MuJoCo's default, 1e-8)
    # contact dimensionality of the feet (1, 3, 4, 6; None: 3, sliding friction). The feet have
    # priority over the terrain, so this is every foot contact's condim
    foot_condim: Optional[int] = None
    # condim of the terrain geoms (None: 3). The non-foot robot geoms have condim 1 and no priority,
    # so a contact of the body with the terrain takes the larger of the two: 1 here makes every
    # non-foot contact frictionless, as MJPC's quadruped plans
    terrain_condim: Optional[int] = None


@dataclass
class TerrainConfig:
    """The terrain beside the ground plane: a ``kind`` registered in :mod:`mppi_torch.scenes`
    (``TERRAIN_KINDS``: flat, stairs, box, ...) and that kind's parameters, as a task YAML gives them
    (conf/task/stairs.yaml's ``terrain`` is the paper's staircase, and its numbers stand there only).

    The built-in kinds' parameters are typed fields here, each one required by its kind and an
    error under another (validate_run_config names it); a kind registered by a user reads its own
    parameters from the open ``params`` mapping. ``name`` names the compiled MjModel
    ``<robot>_<name>`` (default: the kind).
    """

    kind: str = "flat"
    name: Optional[str] = None
    # kind "stairs": risers along +x centred on y = 0, the last step a landing (m)
    riser_height: Optional[float] = None
    tread_depth: Optional[float] = None
    num_risers: Optional[int] = None
    first_riser_x: Optional[float] = None
    landing_end_x: Optional[float] = None
    width: Optional[float] = None
    # kind "box": a static box resting on z = 0, centre (x, y), full extents (x, y, z) (m)
    center: Optional[List[float]] = None
    size: Optional[List[float]] = None
    # a user-registered kind's parameters (scenes.terrain_kind), passed to its builder as they are
    params: Dict[str, Any] = field(default_factory=dict)


# The paper tasks' terrains by the names their scenes had: the task YAML (conf/task/) holding each
PAPER_SCENES: dict[str, str] = {"flat": "walk_straight", "stairs": "stairs", "big_box": "big_box"}


def paper_terrain(scene: str) -> "TerrainConfig":
    """The TerrainConfig of a paper scene ("flat", "stairs", "big_box"), read from its task's YAML."""
    from omegaconf import OmegaConf

    if scene not in PAPER_SCENES:
        raise ValueError(f"unknown scene {scene!r}; choose one of {sorted(PAPER_SCENES)} (or give a TerrainConfig)")
    node = OmegaConf.load(CONF_DIR / "task" / f"{PAPER_SCENES[scene]}.yaml").terrain
    return OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(TerrainConfig), node))



@dataclass
class TaskConfig:
    name: str = MISSING
    terrain: TerrainConfig = field(default_factory=TerrainConfig)
    waypoints: List[WaypointConfig] = MISSING
    # the standing height (m, robot.stand_height) the waypoints' heights are written for: a robot
    # standing taller moves every waypoint up by the difference. None: the heights hold for any robot
    waypoint_stand_height: Optional[float] = None
    cost: CostWeightsConfig = field(default_factory=CostWeightsConfig)
    # per-gait joint noise (hip, thigh, calf, repeated for the four legs; or 12 values); None: the robot's
    noise_sigma: Dict[str, Optional[List[float]]] = field(
        default_factory=lambda: {"in_place": None, "walk": None, "walk_fast": None, "trot": None}
    )
    initial_nominal: Optional[List[float]] = None  # 3 (every leg) or 12 values, joint order; None: the robot's
    start_keyframe: Optional[str] = None  # None: the robot's
    orientation_pitch: bool = True  # the reference points the trunk at the goal in yaw and pitch
    orientation_min_distance: float = 0.1  # closer than this the reference orientation is upright
    fall_tilt_deg: float = 60.0
    planner_model: ModelConfig = field(default_factory=lambda: ModelConfig(contact_override=True))
    plant_model: ModelConfig = field(default_factory=lambda: ModelConfig(cone="elliptic"))
    # seconds per control step: one MPPI iteration, one action sent, one row of a trace. The
    # planning model's timestep is a whole multiple of it (a coarser planner plans over fewer,
    # longer steps), the plant's a whole fraction (a finer plant steps several times per action)
    control_period: float = 0.01

    @property
    def plan_steps_per_control(self) -> int:
        """How many control periods one planning step spans (planner timestep / control period)."""
        return round(self.planner_model.timestep / self.control_period)


def check_task(t: TaskConfig, robot: Any) -> None:
    """task.*: its terrain, waypoints (each gait one of ``robot``'s, a `Robot`), noise, models and periods."""
    check_terrain(t.terrain)
    _check(len(t.waypoints) >= 1, "task.waypoints must hold at least one waypoint")
    sigmas = {**robot.noise_sigma, **{g: v for g, v in t.noise_sigma.items() if v is not None}}
    for i, wp in enumerate(t.waypoints):
        _check(len(wp.position) == 3, f"task.waypoints[{i}].position={list(wp.position)} must have 3 values")
        _check(len(wp.cmd_vel) == 2, f"task.waypoints[{i}].cmd_vel={list(wp.cmd_vel)} must have 2 values (vx, vy)")
        _check(wp.gait in robot.gaits,
               f"task.waypoints[{i}].gait={wp.gait!r}; valid: {sorted(robot.gaits)} (robot {robot.name}'s gaits)")
        _check(wp.gait in sigmas, f"task.noise_sigma has no entry for gait {wp.gait!r} (has {sorted(sigmas)})")
        _check(wp.wait_steps >= 0, f"task.waypoints[{i}].wait_steps={wp.wait_steps} must be >= 0")
        _check(wp.threshold > 0, f"task.waypoints[{i}].threshold={wp.threshold} must be > 0")
    for gait, sigma in t.noise_sigma.items():
        if sigma is None:
            continue
        _check(len(sigma) in (3, 12), f"task.noise_sigma.{gait} must have 3 (hip, thigh, calf) or 12 values, got {len(sigma)}")
        _check(all(v >= 0 for v in sigma), f"task.noise_sigma.{gait}={list(sigma)}: sigma must be >= 0")
    _check(t.initial_nominal is None or len(t.initial_nominal) in (3, 12),
           f"task.initial_nominal must have 3 or 12 values (or null: the robot's), got {t.initial_nominal}")
    _check(t.waypoint_stand_height is None or t.waypoint_stand_height > 0,
           f"task.waypoint_stand_height={t.waypoint_stand_height} must be > 0 (m), or null")
    for which in ("planner_model", "plant_model"):
        model = getattr(t, which)
        _check(model.cone in CONES, f"task.{which}.cone={model.cone!r}; valid: {list(CONES)}")
        _check(
            model.robot_collision in ("all", "feet"),
            f"task.{which}.robot_collision={model.robot_collision!r}; valid: ['all', 'feet']",
        )
        _check(
            model.solver is None or model.solver in SOLVERS,
            f"task.{which}.solver={model.solver!r}; valid: {list(SOLVERS)} (or null for MuJoCo's default)",
        )
        for key in ("solver_iterations", "ls_iterations"):
            value = getattr(model, key)
            _check(value is None or value >= 1, f"task.{which}.{key}={value} must be >= 1 (or null for MuJoCo's default)")
        _check(model.timestep > 0, f"task.{which}.timestep={model.timestep} must be > 0")
        _check(model.tolerance is None or model.tolerance >= 0,
               f"task.{which}.tolerance={model.tolerance} must be >= 0 (or null for MuJoCo's default)")
        for key in ("foot_condim", "terrain_condim"):
            value = getattr(model, key)
            _check(value is None or value in CONDIMS, f"task.{which}.{key}={value}; valid: {list(CONDIMS)} (or null: 3)")
        _check((model.kp is None or model.kp > 0) and (model.kv is None or model.kv >= 0),
               f"task.{which}: kp={model.kp} must be > 0 and kv={model.kv} >= 0 (or null: the robot's)")
    _check(t.control_period > 0, f"task.control_period={t.control_period} must be > 0 (seconds)")
    ratio = t.control_period / t.plant_model.timestep
    _check(
        abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1,
        f"task.plant_model.timestep={t.plant_model.timestep} must divide the control period "
        f"(task.control_period={t.control_period}) a whole number of times",
    )
    ratio = t.planner_model.timestep / t.control_period
    _check(
        abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1,
        f"task.planner_model.timestep={t.planner_model.timestep} must be a whole multiple of the control period "
        f"(task.control_period={t.control_period}): the planner's steps are read at the control steps",
    )


def check_terrain(terrain: Any) -> None:
    """task.terrain: a registered kind, with that kind's parameters only, each in range."""
    from ..scenes import check_terrain as check_kind

    try:
        check_kind(terrain)
    except ValueError as err:
        raise ConfigError(f"task.terrain.{err}") from None
