"""Typed configuration schemas (registered in Hydra's ConfigStore) and their value checks.

Hydra rejects unknown groups/keys and wrong types by itself (the schemas make that possible);
`check_overrides` names, before Hydra runs, the keys an unknown override key could have been, and
`validate_run_config` adds the value checks a schema cannot express (K > H, N < 1, sigma < 0, ...);
both raise `ConfigError` with a message naming the bad value and the valid choices.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence

from omegaconf import MISSING

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"  # the config groups mppi-run composes

CONES = ("pyramidal", "elliptic")
CONDIMS = (1, 3, 4, 6)  # MuJoCo's contact dimensionalities: frictionless, sliding, + torsional, + rolling
SOLVERS = ("newton", "cg")  # the two constraint solvers MuJoCo Warp implements
BACKENDS = ("cpu", "warp")
# Config keys that change nothing a run computes (progress, bookkeeping, thread counts): kept out of
# a job's checkpoint fingerprint and out of its run directory's name (mppi_torch.rows)
BOOKKEEPING_KEYS: tuple[str, ...] = (
    "progress", "save_trace", "output_dir", "resume", "checkpoint_every_s", "sweep_name", "backend.nthread",
    "backend.torch_threads",
)


class ConfigError(ValueError):
    """A configuration value is out of range; the message names it and the valid choices."""


def contact_solref_label(solref) -> str:
    """The plant's contact solref as a result-table value: "0.04/1" (timeconst/dampratio), or
    "model" when the plant keeps the model's own. No comma, so `mppi-report --pool` can name it."""
    return "/".join(f"{float(v):g}" for v in solref) if solref else "model"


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
    torque: float = 0.001  # on the PD torque kp (u - q) - kd qdot, squared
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
    (``TERRAIN_KINDS``: flat, stairs, box, ...) and that kind's parameters, e.g. in a task YAML::

        terrain:
          kind: stairs
          riser_height: 0.15
          tread_depth: 0.2
          num_risers: 10
          first_riser_x: 1.1
          landing_end_x: 3.5
          width: 1.5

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
class GaitConfig:
    """One gait's reference parameters (mppi_torch.gait.GaitParams), in a robot's YAML."""

    period_s: float = MISSING  # s, one cycle
    duty_factor: float = MISSING  # stance fraction of the cycle
    swing_height: float = MISSING  # m, foot apex above the stance height
    step_velocity: float = MISSING  # m/s the stance feet move back at
    pair_phase_offset: float = 0.5  # cycles between the FR+RL and FL+RR pairs
    stand_height: Optional[float] = None  # m; None: the robot's stand_height


@dataclass
class FootConfig:
    """Where an MJCF's foot is: one of a site, a geom (its centre), or a body plus an offset in its frame."""

    site: Optional[str] = None
    geom: Optional[str] = None
    body: Optional[str] = None
    offset: Optional[List[float]] = None  # m, with body


@dataclass
class LegConfig:
    """One leg of an MJCF: its joints (hip/abduction, thigh, calf), their actuators, its foot."""

    joints: List[str] = MISSING
    actuators: Optional[List[str]] = None  # None: the one actuator driving each joint
    foot: FootConfig = field(default_factory=FootConfig)


@dataclass
class RobotConfig:
    """The robot (conf/robot/NAME.yaml, mppi_torch.robots): a model and what a model cannot say.

    The control limits, servo gains and link lengths are read from the model; its YAML gives the
    standing height, the gaits, the knot noise, the start keyframe and the initial nominal. An
    MJCF robot (``model: mjcf``) reads ``path``; its ``legs`` (or those of the YAML ``map`` names,
    which fills the fields left unset here) map the file's joints and feet onto the legs.
    """

    name: str = MISSING  # the result rows' robot column
    model: str = MISSING  # "go1", "go2" (built in), "mjcf" (robot.path) or module.function (a builder)
    path: Optional[str] = None  # model mjcf: the MJCF file
    map: Optional[str] = None  # model mjcf: a YAML of these fields (legs, gaits, ...) for the file
    trunk: Optional[str] = None  # model mjcf: the floating base body (None: the free joint's)
    legs: Dict[str, LegConfig] = field(default_factory=dict)  # model mjcf: FL, FR, RL, RR (left out: FL_hip_joint, ...)
    servo_gains: Optional[List[float]] = None  # model mjcf: [kp, kv] of the servos (needed for torque motors)
    stand_height: Optional[float] = None  # m, foot below the abduction joints while standing
    start_keyframe: Optional[str] = None
    initial_nominal: Optional[List[float]] = None  # one leg's hip, thigh, calf (rad); the hip mirrored on the right
    gaits: Dict[str, GaitConfig] = field(default_factory=dict)
    noise_sigma: Dict[str, List[float]] = field(default_factory=dict)  # gait -> knot noise, hip, thigh, calf


DEFAULT_ROBOT = "go1"  # conf/robot/<name>.yaml of a run that names none (and of runs from before robots)


def robot_config(name: str = DEFAULT_ROBOT) -> RobotConfig:
    """The RobotConfig of conf/robot/NAME.yaml."""
    from omegaconf import OmegaConf

    path = CONF_DIR / "robot" / f"{name}.yaml"
    if not path.is_file():
        raise ConfigError(f"robot={name!r}; valid: {sorted(p.stem for p in path.parent.glob('*.yaml'))}")
    return OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(RobotConfig), OmegaConf.load(path)))


def with_robot_map(robot: RobotConfig) -> RobotConfig:
    """``robot`` with the fields it leaves unset filled from the YAML its ``map`` names (a relative
    ``path`` there is relative to that YAML); ``robot`` itself when it names none."""
    from omegaconf import OmegaConf

    if not robot.map:
        return robot
    path = Path(robot.map)
    if not path.is_file():
        raise ConfigError(f"robot.map={robot.map!r}: no such file")
    try:
        mapped = OmegaConf.merge(OmegaConf.structured(RobotConfig), OmegaConf.load(path))
    except Exception as err:  # omegaconf's validation errors: an unknown key, a wrong type
        raise ConfigError(f"robot.map={robot.map!r}: {str(err).splitlines()[0]}") from None
    if mapped.path and not Path(mapped.path).is_absolute():
        mapped.path = str(path.parent / mapped.path)
    given = OmegaConf.to_container(OmegaConf.structured(robot))
    given = {k: v for k, v in given.items() if v not in (None, {}, []) and k != "map"}
    merged = OmegaConf.to_object(OmegaConf.merge(mapped, given))
    merged.map = None
    return merged


def build_robot(robot: RobotConfig | None = None) -> Any:
    """The `mppi_torch.robots.Robot` of a robot config (default: conf/robot/go1.yaml's), made once;
    ConfigError naming the bad value (``robot.legs.FL.joints: ...``)."""
    from .robots import make_robot

    robot = with_robot_map(robot if robot is not None else robot_config())
    try:
        return make_robot(robot)
    except ValueError as err:
        raise ConfigError(f"robot.{err}") from None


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


@dataclass
class SamplerConfig:
    """A sampling strategy and its noise settings (conf/sampler/*.yaml: one file per strategy)."""

    # the strategy class, a mppi_torch.samplers.Sampler subclass, by module path (Hydra's _target_)
    _target_: str = "mppi_torch.samplers.CubicSplineSampler"
    # knots / control points / waypoints; ignored by a strategy with a knot per step (Normal, K = H),
    # so that one task x sampler x K sweep can hold it: the report counts its repeated episodes once
    num_knots: Optional[int] = 4
    # the strategy's own constructor arguments (CubicSpline: boundary, its end condition)
    params: Dict[str, Any] = field(default_factory=dict)
    # "paper": sigma as configured; "matched": knot sigma scaled so the horizon-averaged per-step
    # control variance equals the Normal sampler's (tells a structure effect from a noise-level one)
    noise_mode: str = "paper"
    # knot noise correlated along the horizon, exp(-(dt / ell)^2 / 2) for knots dt control steps
    # apart; 0 = independent knots (the paper). Each knot keeps its sigma; the shape changes.
    noise_correlation: float = 0.0
    # the knot sigma multiplied by this, on top of noise_mode's factor: sweeps the noise level in one
    # override (`sampler.sigma_scale=0.5,1,2`) instead of each gait's task.noise_sigma list
    sigma_scale: float = 1.0


@dataclass
class OptimizerConfig:
    """An optimizer, the update rule of the controller (conf/optimizer/*.yaml: one file per rule)."""

    # the optimizer class, a mppi_torch.optimizers.Optimizer subclass, by module path (Hydra's _target_)
    _target_: str = "mppi_torch.optimizers.MPPI"
    # its own constructor arguments (CEM: elite_fraction, ...); MPPI's temperature and weighting are
    # the run's mppi.temperature / mppi.weighting
    params: Dict[str, Any] = field(default_factory=dict)


@dataclass
class BackendConfig:
    name: str = "cpu"
    nthread: Optional[int] = None  # CPU rollout threads; None = one per core
    # torch's intra-op threads during episodes: None = the backend's policy (cpu: 1, beside the
    # rollout threads; warp: unchanged; mppi_torch.sim.threads), 0 = the process's setting, n >= 1
    torch_threads: Optional[int] = None
    device: str = "cpu"  # torch device for sampling, costs and the update
    dtype: str = "float64"
    # MuJoCo Warp rollouts: contacts and constraint rows per world the buffers hold (None: a margin
    # over the peaks a CPU probe of the planning model finds, mppi_torch.sim.mujoco_warp.default_capacity)
    nconmax: Optional[int] = None
    njmax: Optional[int] = None


NOMINAL_MODES = ("trajectory", "knots")
# where a delay-aware planner's knots lie: over the whole horizon, the steps already sent then
# overwritten; or over the steps from the last action sent on, that
# knot held, so every sample continues from what the plant will apply
DELAY_SAMPLINGS = ("horizon", "after_sent")
# what a trajectory-mode sample perturbs: the curve through the knots read off the nominal (the
# paper), or the nominal itself (Sampler.perturb); they differ where the basis does not reproduce
# the nominal from its knots -- Bezier always, the others once the warm start has shifted it
SAMPLE_AROUND = ("knots", "nominal")



@dataclass
class MPPIConfig:
    """The MPPI controller's settings (mppi_torch.mppi.MPPIController); the defaults are the paper's."""

    num_samples: int = 30
    temperature: float = 0.1
    weighting: str = "minmax"
    nominal_mode: str = "trajectory"
    # the plant's actuation delay in control steps as the planner knows it (0: the paper's planner,
    # which assumes none); see MPPIController
    assumed_delay_steps: int = 0
    delay_sampling: str = "horizon"  # one of DELAY_SAMPLINGS; read only when assumed_delay_steps > 0
    sample_around: str = "knots"  # one of SAMPLE_AROUND; 'nominal' needs nominal_mode 'trajectory'

    @classmethod
    def from_settings(cls, settings) -> "MPPIConfig":
        """The controller's part of a run's `mppi` settings (MPPISettings: the same fields, plus H)."""
        return cls(**{f.name: getattr(settings, f.name) for f in dataclasses.fields(cls)})

    def validate(self, prefix: str = "") -> None:
        """Raise ValueError naming the bad value and the valid choices; prefix names the settings
        in the message as the caller knows them (``mppi.`` for a run's config)."""
        from .optimizers.mppi import WEIGHTINGS, check_temperature
        from .samplers.bases import is_integer

        p = prefix
        if not is_integer(self.num_samples) or self.num_samples < 1:
            raise ValueError(f"{p}num_samples N={self.num_samples} must be an integer >= 1")
        check_temperature(self.temperature, p)
        for name, valid in (("weighting", WEIGHTINGS), ("nominal_mode", NOMINAL_MODES),
                            ("delay_sampling", DELAY_SAMPLINGS), ("sample_around", SAMPLE_AROUND)):
            if getattr(self, name) not in valid:
                raise ValueError(f"{p}{name}={getattr(self, name)!r}; valid: {list(valid)}")
        if not is_integer(self.assumed_delay_steps) or self.assumed_delay_steps < 0:
            raise ValueError(f"{p}assumed_delay_steps={self.assumed_delay_steps} must be an integer >= 0")
        # the committed actions are steps of the nominal trajectory, and in knot space the nominal is its knots
        for name, off in (("assumed_delay_steps", 0), ("sample_around", "knots")):
            value = getattr(self, name)
            if value != off and self.nominal_mode != "trajectory":
                raise ValueError(f"{p}{name}={value!r} needs {p}nominal_mode='trajectory', got {self.nominal_mode!r}")


@dataclass
class MPPISettings(MPPIConfig):
    """A run's `mppi` settings: the controller's, and the horizon H its sampler is built over."""

    horizon: int = 40


@dataclass
class DisturbanceSettings:
    """Disturbances on the plant only (see mppi_torch.sim.disturbances)."""

    push_impulse: float = 0.0  # N s per push
    push_interval_steps: int = 200
    push_duration_steps: int = 10
    friction_scale: float = 1.0
    payload_mass: float = 0.0  # kg on the trunk
    action_delay_steps: int = 0
    contact_solref: Optional[List[float]] = None


@dataclass
class RealtimeSettings:
    """Whether the closed loop pays for planning time (mppi_torch.realtime): off, the world waits for
    the planner; else the plant keeps executing the last plan while the next is computed."""

    latency: str = "off"  # off | fixed | bench | measured
    steps: int = 0  # fixed: the latency in control steps
    bench: Optional[str] = None  # bench: a bench/bench_backends.py JSON timing this run's task, planner and N
    bench_backend: Optional[str] = None  # bench: whose points to read (None: the run's backend)
    machine: Optional[str] = None  # bench: the name rows and labels give the latency (None: the bench's machine)
    plan_from: str = "predicted"  # predicted: the actions executed meanwhile are pinned; start: they are not


@dataclass
class RunConfig:
    task: TaskConfig = MISSING
    robot: RobotConfig = MISSING
    sampler: SamplerConfig = field(default_factory=SamplerConfig)
    optimizer: OptimizerConfig = field(default_factory=OptimizerConfig)
    backend: BackendConfig = field(default_factory=BackendConfig)
    mppi: MPPISettings = field(default_factory=MPPISettings)
    disturbance: DisturbanceSettings = field(default_factory=DisturbanceSettings)
    realtime: RealtimeSettings = field(default_factory=RealtimeSettings)
    # the planning-model preset (conf/planner/NAME.yaml) the run's planner_model comes from;
    # "task": the task's own, the reference's physics
    planner_preset: str = "task"
    seed: int = 0
    max_steps: int = 4000
    num_episodes: int = 1
    progress: bool = True
    save_trace: bool = True
    output_dir: Optional[str] = None  # None: Hydra's run directory
    sweep_name: str = "default"  # multirun output goes to runs/sweeps/<sweep_name>/<overrides>
    resume: bool = True  # skip a run whose results.json exists (a rerun of a killed sweep)
    # save the episodes in flight to <run dir>/checkpoint.pt at most this often (0: never); a
    # rerun of a killed job continues from there instead of from step 0
    checkpoint_every_s: float = 120.0
    # pack several methods into one process: each optimizer x sampler x num_episodes seeds, in lockstep
    batch_samplers: List[SamplerConfig] = field(default_factory=list)
    batch_optimizers: List[OptimizerConfig] = field(default_factory=list)


# settings users look for under another key: where they live
_KEYS_ELSEWHERE = {"sigma": "task.noise_sigma.<gait> (per gait: in_place, walk, walk_fast, trot; hip, thigh, calf), "
                              "or scaled for every gait by sampler.sigma_scale"}


def check_overrides(overrides: Sequence[str], groups: Sequence[str] = ()) -> None:
    """Raise ConfigError for a `key=value` override whose dotted key the RunConfig schema does not
    have, naming the keys that level has and the closest one. Hydra rejects such a key too, but
    without the valid ones; `+key` / `~key` / `hydra.*` / `group@package` overrides are left to it,
    as are keys below a field that is not itself a schema (dicts, lists). Also refuses `method=`
    beside `sampler=`: the named method sets the sampler and would override the other in silence."""
    chosen = {o.partition("=")[0]: o.partition("=")[2] for o in overrides if "=" in o}
    if "method" in chosen and "sampler" in chosen:
        raise ConfigError(f"method={chosen['method']} sets the sampler and would override sampler={chosen['sampler']}; "
                          "give one: method=NAME (a named method) or sampler=NAME with sampler.num_knots=K")
    for override in overrides:
        key, eq, _ = override.partition("=")
        if not eq or key.startswith(("+", "~", "-", "hydra")) or "@" in key or "/" in key:
            continue
        node: Any = RunConfig
        path: list[str] = []
        for part in key.split("."):
            if not dataclasses.is_dataclass(node):
                break  # a dict, list or plain value: not ours to check
            fields = {f.name for f in dataclasses.fields(node)}
            if not path and part in groups and part not in fields:
                break  # a group that is not a field (method=..., experiment=...): Hydra checks its option
            if part not in fields:
                where = ".".join(path) or "the run config"
                valid = sorted(fields | (set(groups) if not path else set()))
                close = difflib.get_close_matches(part, valid, n=1)
                hint = f"; did you mean {'.'.join([*path, close[0]])!r}?" if close else ""
                if part in _KEYS_ELSEWHERE:
                    hint = f"; {part} is set by {_KEYS_ELSEWHERE[part]}"
                raise ConfigError(f"unknown key {key!r}: {where} has no {part!r}; its keys are {valid}{hint}")
            path.append(part)
            hint_type = typing.get_type_hints(node)[part]
            optional = [a for a in typing.get_args(hint_type) if a is not type(None)]
            node = optional[0] if typing.get_origin(hint_type) is typing.Union and len(optional) == 1 else hint_type


def _check_sampler(key: str, s: Any, horizon: int) -> None:
    """The checks of one sampler config, `key` naming it in the messages ('sampler', 'batch_samplers[0]'):
    its class is built once over H steps, so a plug-in's own checks of its params apply too."""
    from .samplers import NOISE_SCALE_MODES, make_sampler, sampler_class

    try:
        cls = sampler_class(s._target_)
    except ValueError as err:
        raise ConfigError(f"{key}.{err}" if str(err).startswith("_target_") else f"{key}: {err}") from None
    if not cls.one_knot_per_step:
        _check(s.num_knots is not None, f"{key} {cls.name!r} needs {key}.num_knots (2 <= K <= H={horizon})")
        _check(2 <= s.num_knots <= horizon, f"{key}.num_knots K={s.num_knots} must satisfy 2 <= K <= H={horizon}")
    _check(s.noise_mode in NOISE_SCALE_MODES, f"{key}.noise_mode={s.noise_mode!r}; valid: {list(NOISE_SCALE_MODES)}")
    _check(
        math.isfinite(s.noise_correlation) and s.noise_correlation >= 0,
        f"{key}.noise_correlation={s.noise_correlation} must be a finite length >= 0 in control steps (0: independent knots)",
    )
    _check(
        math.isfinite(s.sigma_scale) and s.sigma_scale > 0,
        f"{key}.sigma_scale={s.sigma_scale} must be a finite factor > 0 on the knot sigma (1: the task's sigma)",
    )
    try:
        make_sampler(s._target_, horizon, [0.0], [-1.0], [1.0], num_knots=s.num_knots,
                     noise_correlation=s.noise_correlation, **dict(s.params or {}))
    except TypeError as err:  # a parameter the class does not take
        raise ConfigError(f"{key}.params={dict(s.params or {})} do not fit {cls.__name__}: {err}") from None
    except ValueError as err:
        raise ConfigError(f"{key} ({cls.__name__}): {err}") from None


def _check_optimizer(key: str, o: Any, mppi: Any) -> None:
    """The checks of one optimizer config, `key` naming it ('optimizer', 'batch_optimizers[0]'): its
    class is built once for the run's budget, so its own checks of its params apply, and an
    ``mppi.*`` setting it does not read may not be moved off its default (it would change nothing)."""
    from .optimizers import optimizer_class

    try:
        cls = optimizer_class(o._target_)
    except ValueError as err:
        raise ConfigError(f"{key}.{err}" if str(err).startswith("_target_") else f"{key}: {err}") from None
    for name in ("temperature", "weighting"):
        default = getattr(MPPIConfig, name)
        if name not in cls.reads_settings and getattr(mppi, name) != default:
            raise ConfigError(f"mppi.{name}={getattr(mppi, name)!r} does not apply to {key} {cls.name!r} "
                              f"(it is MPPI's); leave it at {default!r} or set the optimizer's own {key}.params")
    try:
        cls.from_settings(mppi, dict(o.params or {}))
    except TypeError as err:  # a parameter the class does not take
        raise ConfigError(f"{key}.params={dict(o.params or {})} do not fit {cls.__name__}: {err}") from None
    except ValueError as err:
        raise ConfigError(f"{key} ({cls.__name__}): {err}") from None


def validate_run_config(cfg: Any) -> None:
    """Value checks beyond types. Raises ConfigError naming the bad value and valid choices."""
    from .checks import check_values

    try:  # first: no check below computes with a NaN or an inf
        check_values(cfg, with_robot_map(cfg.robot))
    except ValueError as err:
        raise ConfigError(str(err)) from None
    _check(cfg.checkpoint_every_s >= 0, f"checkpoint_every_s={cfg.checkpoint_every_s} must be >= 0 (0: no checkpoints)")
    m = cfg.mppi
    try:
        MPPIConfig.from_settings(m).validate(prefix="mppi.")
    except ValueError as err:
        raise ConfigError(str(err)) from None
    _check(m.horizon >= 2, f"mppi.horizon H={m.horizon} must be >= 2")
    _check(m.assumed_delay_steps < m.horizon,
           f"mppi.assumed_delay_steps={m.assumed_delay_steps} must be >= 0 and below mppi.horizon H={m.horizon}")

    s = cfg.sampler
    _check_sampler("sampler", s, m.horizon)
    _check_optimizer("optimizer", cfg.optimizer, m)
    for i, oc in enumerate(cfg.batch_optimizers):
        _check_optimizer(f"batch_optimizers[{i}]", oc, m)

    b = cfg.backend
    _check(b.name in BACKENDS, f"backend.name={b.name!r}; valid: {list(BACKENDS)}")
    _check(b.nthread is None or b.nthread >= 1, f"backend.nthread={b.nthread} must be >= 1")
    _check(b.torch_threads is None or b.torch_threads >= 0,
           f"backend.torch_threads={b.torch_threads} must be >= 0 (0: the process's setting; null: the backend's policy)")
    for key in ("nconmax", "njmax"):
        value = getattr(b, key)
        _check(value is None or value >= 1, f"backend.{key}={value} must be >= 1 (or null: sized from the planning model)")
    _check(b.dtype in ("float32", "float64"), f"backend.dtype={b.dtype!r}; valid: ['float32', 'float64']")
    _check_device(b.device)

    t = cfg.task
    robot = build_robot(cfg.robot)
    if t.start_keyframe is not None and t.start_keyframe != robot.start_keyframe:  # one of the robot model's
        try:
            build_robot(dataclasses.replace(with_robot_map(cfg.robot), start_keyframe=t.start_keyframe))
        except ConfigError as err:
            raise ConfigError(f"task.{str(err).removeprefix('robot.')}") from None
    _check_terrain(t.terrain)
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
    for i, sc in enumerate(cfg.batch_samplers):
        _check_sampler(f"batch_samplers[{i}]", sc, m.horizon)
    d = cfg.disturbance
    _check(d.push_impulse >= 0, f"disturbance.push_impulse={d.push_impulse} must be >= 0 (N s)")
    _check(d.push_interval_steps >= 1, f"disturbance.push_interval_steps={d.push_interval_steps} must be >= 1")
    _check(
        1 <= d.push_duration_steps <= d.push_interval_steps,
        f"disturbance.push_duration_steps={d.push_duration_steps} must be in [1, push_interval_steps={d.push_interval_steps}]",
    )
    _check(d.friction_scale > 0, f"disturbance.friction_scale={d.friction_scale} must be > 0")
    _check(d.payload_mass >= 0, f"disturbance.payload_mass={d.payload_mass} must be >= 0 (kg)")
    _check(d.action_delay_steps >= 0, f"disturbance.action_delay_steps={d.action_delay_steps} must be >= 0")
    _check(d.contact_solref is None or len(d.contact_solref) == 2, "disturbance.contact_solref must be [timeconst, dampratio]")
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
    _check(t.plan_steps_per_control == 1 or m.assumed_delay_steps == 0,
           f"mppi.assumed_delay_steps={m.assumed_delay_steps} needs the planner to step at the control period "
           f"(task.planner_model.timestep={t.planner_model.timestep}, task.control_period={t.control_period})")
    _check_realtime(cfg)
    _check(cfg.max_steps >= 1, f"max_steps={cfg.max_steps} must be >= 1")
    _check(cfg.num_episodes >= 1, f"num_episodes={cfg.num_episodes} must be >= 1")


def _check_realtime(cfg: Any) -> None:
    """realtime.*: a latency model and its source, and a planner the latency can act on."""
    from .realtime import LATENCY_MODELS, PLAN_FROM, resolve_latency

    r, m = cfg.realtime, cfg.mppi
    _check(r.latency in LATENCY_MODELS, f"realtime.latency={r.latency!r}; valid: {list(LATENCY_MODELS)}")
    _check(r.plan_from in PLAN_FROM, f"realtime.plan_from={r.plan_from!r}; valid: {list(PLAN_FROM)}")
    _check(r.steps >= 0, f"realtime.steps={r.steps} must be >= 0 (control steps a plan takes)")
    if r.latency == "off":
        return
    _check(r.latency != "bench" or r.bench is not None,
           "realtime.latency=bench needs realtime.bench=PATH, a bench/bench_backends.py JSON")
    _check(r.bench_backend is None or r.bench_backend in BACKENDS,
           f"realtime.bench_backend={r.bench_backend!r}; valid: {list(BACKENDS)} (or null: the run's backend)")
    _check(m.assumed_delay_steps == 0, f"realtime.latency={r.latency} pins the actions sent while a plan is computed "
                                       f"itself; mppi.assumed_delay_steps={m.assumed_delay_steps} must be 0")
    _check(cfg.task.plan_steps_per_control == 1,
           f"realtime.latency={r.latency} needs the planner to step at the control period "
           f"(task.planner_model.timestep={cfg.task.planner_model.timestep}, task.control_period={cfg.task.control_period})")
    _check(r.plan_from == "start" or m.nominal_mode == "trajectory",
           f"realtime.plan_from=predicted keeps the actions executed meanwhile, which needs mppi.nominal_mode='trajectory' "
           f"(got {m.nominal_mode!r}); or realtime.plan_from=start")
    _check(not cfg.batch_optimizers, "realtime.latency={} charges one latency per job; batch_optimizers "
                                     "would share it across update rules of different cost: run each optimizer "
                                     "as its own job".format(r.latency))
    if r.latency == "bench":
        from .optimizers import build_optimizer

        try:
            rounds = build_optimizer(cfg.optimizer, m).iterations(first=False)
            resolve_latency(r, cfg.backend.name, cfg.task.name, cfg.planner_preset, m.num_samples, cfg.task.control_period,
                            rounds)
        except (OSError, ValueError) as err:
            raise ConfigError(f"realtime.bench: {err}") from None


def _check_terrain(terrain: Any) -> None:
    """task.terrain: a registered kind, with that kind's parameters only, each in range."""
    from .scenes import check_terrain

    try:
        check_terrain(terrain)
    except ValueError as err:
        raise ConfigError(f"task.terrain.{err}") from None


def _check_device(device: str) -> None:
    """backend.device is a torch device name of a kind the backends run on (whether it is here: check_device_present)."""
    import torch

    try:
        parsed = torch.device(device)
    except (RuntimeError, TypeError):
        raise ConfigError(f"backend.device={device!r} is not a device; valid: 'cpu', 'cuda', 'cuda:<index>'") from None
    _check(parsed.type in ("cpu", "cuda"), f"backend.device={device!r}; valid: 'cpu', 'cuda', 'cuda:<index>'")


def check_device_present(device: str) -> None:
    """Raise ConfigError unless this machine has backend.device (else a run dies in its first CUDA call).

    Apart from validate_run_config, so that a GPU experiment's configs still compose and validate
    on a machine without one (planning a sweep, tests); runs call it before they start.
    """
    import torch

    if torch.device(device).type != "cuda":
        return
    _check(
        torch.cuda.is_available(),
        f"backend.device={device!r} but this machine has no CUDA device; use backend=cpu (MuJoCo on the CPU), "
        "or backend.device=cpu for MuJoCo Warp on Warp's CPU device (slow)",
    )
    count, index = torch.cuda.device_count(), torch.device(device).index
    _check(index is None or index < count, f"backend.device={device!r}: this machine has {count} CUDA device(s)")


def _check(ok: bool, message: str) -> None:
    if not ok:
        raise ConfigError(message)
