"""The result row: one table of its columns, and the rows a job writes.

`COLUMNS` is the one list of what a row of ``results.json`` holds, in the order `mppi-run` writes
it: each column's name, type, the value rows written before it existed stand for (their runs ran
at that setting), the config keys whose setting it records, and whether it is part of an
episode's identity (two rows that agree on every identity column are the same episode). The
analysis (`mppi_torch.analysis.tables`), the job runner and the sweep's directory names read it.
`DIRNAME_EXCLUDED_KEYS` are the keys kept out of a run directory's name: the config's
`BOOKKEEPING_KEYS`, which change nothing a run computes, and the experiment's name.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, Sequence

from .config import (
    BOOKKEEPING_KEYS,
    DEFAULT_ROBOT,
    DisturbanceSettings,
    ModelConfig,
    MPPISettings,
    SamplerConfig,
    contact_solref_label,
)
from .labels import method_of, qualifier, with_qualifiers
from .machine import machine_label
from .optimizers import DEFAULT_TEMPERATURE, DEFAULT_WEIGHTING, MPPI
from .optimizers.settings import params_json
from .samplers import sampler_class
from .versions import VERSION_COLUMNS, installed_versions

if TYPE_CHECKING:
    from .config import OptimizerConfig, RunConfig
    from .realtime import Latency


@dataclass(frozen=True)
class RowInputs:
    """What one episode's identifying columns are read from (`result_row`)."""

    cfg: "RunConfig"
    sampler: "SamplerConfig"
    optimizer: "OptimizerConfig"
    update_rule: Any  # the built Optimizer
    latency: "Latency"
    seed: int
    batch_size: int
    variant: str
    method: str
    per_step: bool  # the sampler has a knot per step (Normal)
    versions: dict


@dataclass(frozen=True)
class Column:
    """One column of a result row.

    kind: 'int', 'float', 'str' or 'bool' (how `load_runs` types it).
    default: what a row without it means (its run predates the setting); None: no default.
    config_keys: the override keys whose value the column records (a job's other overrides go
        into its ``variant``).
    identity: part of what makes two rows the same episode.
    always: present in `load_runs`' frame even when no row has it.
    read: the column's value for one episode from its `RowInputs` (`result_row`); None for the
        columns the episode's outcome fills in (`mppi_torch.metrics`) or a crash's error.
    """

    name: str
    kind: str
    default: Any = None
    config_keys: tuple[str, ...] = ()
    identity: bool = False
    always: bool = False
    read: Callable[[RowInputs], Any] | None = None


def _setting(name: str, kind: str, key: str, default: Any = None, always: bool = False,
             read: Callable[[RowInputs], Any] | None = None) -> Column:
    """A column recording the config value at the dotted ``key`` (read from the run config unless
    ``read`` says otherwise), part of an episode's identity."""
    if read is None:
        path = key.split(".")

        def read(r: RowInputs) -> Any:
            value: Any = r.cfg
            for part in path:
                value = getattr(value, part)
            return value
    return Column(name, kind, default, (key,), identity=True, always=always, read=read)


def _mppi_param(name: str, default: Any) -> Callable[[RowInputs], Any]:
    """An MPPI parameter's column value: the MPPI optimizer's, or for another update rule MPPI's
    default, the value its rows recorded when the setting sat under ``mppi.*`` (so they still pool)."""
    return lambda r: getattr(r.update_rule, name) if isinstance(r.update_rule, MPPI) else default


_D = DisturbanceSettings
COLUMNS: tuple[Column, ...] = (
    Column("task", "str", config_keys=("task",), identity=True, always=True, read=lambda r: r.cfg.task.name),
    Column("method", "str", config_keys=("method", "sampler", "batch", "batch_samplers"), identity=True, always=True,
           read=lambda r: f"{r.method} [{r.variant}]" if r.variant else r.method),
    Column("variant", "str", always=True, read=lambda r: r.variant or None),  # no column when empty
    Column("sampler", "str", config_keys=("sampler._target_",), always=True,
           read=lambda r: sampler_class(r.sampler._target_).name),
    # the update rule (conf/optimizer/); rows before it existed ran MPPI
    Column("optimizer", "str", "mppi", config_keys=("optimizer", "optimizer._target_", "optimizers", "batch_optimizers"),
           identity=True, always=True, read=lambda r: r.update_rule.name),
    # sample-and-update rounds per control step, and the samples of each: N = iterations x samples
    Column("iterations", "int", 1, config_keys=("optimizer.params.iterations",),
           read=lambda r: r.update_rule.iterations(first=False)),
    # the optimizer's parameters as read (compact JSON, keys sorted); its label names those off the defaults
    Column("optimizer_params", "str", read=lambda r: params_json(r.optimizer.params)),
    Column("num_knots", "int", config_keys=("sampler.num_knots",), always=True,
           read=lambda r: r.cfg.mppi.horizon if r.per_step else r.sampler.num_knots),
    _setting("seed", "int", "seed", always=True, read=lambda r: r.seed),
    Column("backend", "str", config_keys=("backend", "backend.name", "backend.device"), identity=True, always=True,
           read=lambda r: r.cfg.backend.name),
    # the robot (conf/robot/); rows from before robots were the Go1's. A user's MJCF robot is named by
    # its map's name, else its file's stem (compose.resolve_robot), so its file and map are no variant
    Column("robot", "str", DEFAULT_ROBOT, config_keys=("robot", "robot.name", "robot.path", "robot.map"), identity=True,
           read=lambda r: r.cfg.robot.name),
    _setting("N", "int", "mppi.num_samples", always=True),
    _setting("H", "int", "mppi.horizon", always=True),
    # MPPI's temperature and weighting (optimizer.params; mppi.* is their deprecated place)
    Column("lambda", "float", config_keys=("optimizer.params.temperature", "mppi.temperature"), identity=True, always=True,
           read=_mppi_param("temperature", DEFAULT_TEMPERATURE)),
    Column("weighting", "str", config_keys=("optimizer.params.weighting", "mppi.weighting"), identity=True, always=True,
           read=_mppi_param("weighting", DEFAULT_WEIGHTING)),
    _setting("nominal_mode", "str", "mppi.nominal_mode", always=True),
    _setting("assumed_delay_steps", "int", "mppi.assumed_delay_steps", MPPISettings.assumed_delay_steps),
    # what a delay-aware planner did before the setting existed, whatever today's default; without a
    # delay it changes nothing, and the knots lie over the horizon either way
    _setting("delay_sampling", "str", "mppi.delay_sampling", "horizon",
             read=lambda r: r.cfg.mppi.delay_sampling if r.cfg.mppi.assumed_delay_steps else "horizon"),
    # a knot per step: the knots are the nominal, so the samples are the same either way
    _setting("sample_around", "str", "mppi.sample_around", MPPISettings.sample_around,
             read=lambda r: "knots" if r.per_step else r.cfg.mppi.sample_around),
    _setting("noise_mode", "str", "sampler.noise_mode", read=lambda r: r.sampler.noise_mode),
    _setting("noise_correlation", "float", "sampler.noise_correlation", SamplerConfig.noise_correlation,
             read=lambda r: r.sampler.noise_correlation),
    _setting("sigma_scale", "float", "sampler.sigma_scale", SamplerConfig.sigma_scale, read=lambda r: r.sampler.sigma_scale),
    _setting("max_steps", "int", "max_steps", always=True),
    _setting("plant_cone", "str", "task.plant_model.cone"),
    _setting("plant_timestep", "float", "task.plant_model.timestep"),
    # the planner's timestep, which no run before the column changed; a planner timestep set on the
    # command line is still named in the variant, as a planning model's other options are
    Column("control_period", "float", ModelConfig.timestep, identity=True, read=lambda r: r.cfg.task.control_period),
    _setting("push_impulse", "float", "disturbance.push_impulse", _D.push_impulse),
    _setting("push_interval_steps", "int", "disturbance.push_interval_steps"),
    _setting("push_duration_steps", "int", "disturbance.push_duration_steps"),
    _setting("friction_scale", "float", "disturbance.friction_scale", _D.friction_scale),
    _setting("payload_mass", "float", "disturbance.payload_mass", _D.payload_mass),
    _setting("action_delay_steps", "int", "disturbance.action_delay_steps", _D.action_delay_steps),
    _setting("contact_solref", "str", "disturbance.contact_solref",
             read=lambda r: contact_solref_label(r.cfg.disturbance.contact_solref)),
    # the planning-model preset (conf/planner/); its options are the preset's, not the variant's
    Column("planner", "str", "task", config_keys=("planner", "planner_preset"), identity=True,
           read=lambda r: r.cfg.planner_preset),
    # the closed loop's latency (mppi_torch.realtime): its model ('off': the world waits for the planner),
    # where it comes from (a machine's bench, 'N steps', 'measured'), in control steps and in ms
    Column("realtime", "str", "off", config_keys=("realtime.latency",), identity=True, read=lambda r: r.latency.model),
    Column("latency_source", "str", "none", config_keys=("latency", "realtime.steps", "realtime.bench", "realtime.bench_backend",
                                                     "realtime.machine"), identity=True, read=lambda r: r.latency.source),
    _setting("latency_plan_from", "str", "realtime.plan_from", "predicted"),
    Column("latency_steps", "int", 0, read=lambda r: r.latency.steps),
    Column("latency_ms", "float", 0.0, read=lambda r: r.latency.ms),
    Column("batch_size", "int", config_keys=("num_episodes",), always=True, read=lambda r: r.batch_size),
    *(Column(name, "str", read=lambda r, name=name: r.versions[name]) for name in VERSION_COLUMNS),
    # where the row's timings (and a measured latency) were taken: CPU model and cores, a Warp run's GPU
    Column("machine", "str", read=lambda r: machine_label(r.cfg.backend.name, r.cfg.backend.device)),
    # the episode's outcome (mppi_torch.metrics.EpisodeMetrics), and a crashed run's error
    Column("success", "bool", always=True),
    Column("failure_reason", "str", always=True),
    Column("steps_to_goal", "int", always=True),
    Column("steps_run", "int", always=True),
    *(Column(name, "float", always=True) for name in ("ms_per_iter_mean", "ms_per_iter_std", "action_rate", "torque_rms",
                                                      "final_x", "final_z")),
    *(Column(name, "float") for name in ("jerk_rms", "torque_peak", "foot_slip")),
    Column("error", "str", always=True),
    Column("warning", "str"),  # what of a finished episode was not written (its trace on a full disk), the episode kept
)


def column_names(kind: str | None = None, *, identity: bool | None = None, always: bool | None = None) -> tuple[str, ...]:
    """The names of the columns of a kind / with an identity or always flag, in row order."""
    return tuple(c.name for c in COLUMNS if (kind is None or c.kind == kind)
                 and (identity is None or c.identity == identity) and (always is None or c.always == always))


def column_defaults() -> dict[str, Any]:
    """{column: the value a row without it stands for} for the columns that have one."""
    return {c.name: c.default for c in COLUMNS if c.default is not None}


# Hydra's keys kept out of a run directory's name besides those: the experiment names a sweep, not a run
DIRNAME_EXCLUDED_KEYS: tuple[str, ...] = (*BOOKKEEPING_KEYS, "experiment", "hydra.sweep.dir")


def recorded_keys() -> frozenset[str]:
    """The override keys a result column records (`variant_label` leaves them out)."""
    return frozenset(key for c in COLUMNS for key in c.config_keys)


def variant_label(overrides: Sequence[str], ignore: Sequence[str] = DIRNAME_EXCLUDED_KEYS) -> str:
    """The overrides of a job that no result column records, sorted and comma-joined ('' if none).

    They are a setting of their own (a sigma, a cost weight, a solver option), so a row's method
    carries them, e.g. 'LinearInterp-w10 [task.noise_sigma.walk=[0.1,0.1,0.1]]': runs that differ
    only there are then never taken for repeats of one episode. ignore: the keys that change
    nothing a run computes.
    """
    recorded = recorded_keys()
    kept = []
    for override in overrides:
        key = override.split("=", 1)[0].lstrip("+~")
        # an optimizer's own params are qualifiers of its method label (labels.optimizer_qualifiers)
        if key in recorded or key in ignore or key.startswith(("hydra.", "hydra/", "optimizer.params.")):
            continue
        kept.append(override.lstrip("+"))
    return ",".join(sorted(kept))


def result_row(cfg: "RunConfig", sampler: "SamplerConfig", seed: int, batch_size: int, variant: str = "",
               optimizer: "OptimizerConfig | None" = None, latency: "Latency | None" = None) -> dict:
    """The identifying columns of one episode's row, each `COLUMNS` entry's ``read`` in row order
    (variant: see variant_label; no column when empty). optimizer: the episode's (default: the run
    config's); latency: the job's (`EpisodeResult.latency`; default: the run config's model, unmeasured)."""
    from .optimizers import build_optimizer

    optimizer = optimizer or cfg.optimizer
    method = method_of(sampler, optimizer)
    if cfg.planner_preset != "task":  # a cheaper planning model is part of the method
        method = with_qualifiers(method, [qualifier("planner", cfg.planner_preset)])
    if latency is None:
        from .episode import run_latency

        latency = run_latency(cfg)
    if not latency.off:  # a latency-charged closed loop: whose latency (its steps vary with N: a column)
        # planning from the start state is another planner than the default, which pins the actions executed meanwhile
        pinned = [] if cfg.realtime.plan_from == "predicted" else [qualifier("plan_from", cfg.realtime.plan_from)]
        method = with_qualifiers(method, [qualifier("realtime", latency.source)] + pinned)
    if cfg.robot.name != DEFAULT_ROBOT:  # so is another robot: its episodes never pool with the Go1's
        method = with_qualifiers(method, [qualifier("robot", cfg.robot.name)])
    inputs = RowInputs(cfg, sampler, optimizer, build_optimizer(optimizer, cfg.mppi), latency, seed, batch_size, variant,
                       method, sampler_class(sampler._target_).one_knot_per_step, installed_versions())
    row = {c.name: c.read(inputs) for c in COLUMNS if c.read is not None}
    return {name: value for name, value in row.items() if not (name == "variant" and value is None)}
