"""`mppi-run`: the Hydra entry point (conf groups task/, sampler/, backend/).

With no arguments: walk_straight with CubicSpline-k4 on the CPU backend, one episode, a progress
bar, metrics printed and written (with the resolved config) into the run directory under runs/.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Sequence

import hydra
from omegaconf import DictConfig, OmegaConf

from .config import (ConfigError, RunConfig, SamplerConfig, check_device_present, check_overrides, contact_solref_label,
                     register_schemas, validate_run_config)
from .labels import method_label, qualifier
from .versions import installed_versions

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"


def to_run_config(cfg: DictConfig) -> RunConfig:
    """Typed, validated RunConfig from a composed Hydra config (raises ConfigError)."""
    run: RunConfig = OmegaConf.to_object(cfg)
    validate_run_config(run)
    return run


def compose_config(overrides: Sequence[str] = ()) -> RunConfig:
    """Compose conf/ with overrides outside a Hydra app (notebooks, tests) -> validated RunConfig."""
    from hydra import compose, initialize_config_dir

    register_schemas()
    check_overrides(overrides, config_groups())
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        return to_run_config(compose(config_name="config", overrides=list(overrides)))


def config_groups() -> list[str]:
    """The config groups under conf/ (task, sampler, method, experiment, ...)."""
    return sorted(p.name for p in CONF_DIR.iterdir() if p.is_dir())


def sampler_label(sampler: SamplerConfig) -> str:
    """The paper's name of a method, e.g. 'CubicSpline-k4'."""
    k = sampler.num_knots
    name = {"normal": "Normal", "cubic": f"CubicSpline-k{k}", "bezier": f"Bezier-cp{k}", "linear": f"LinearInterp-w{k}"}[
        sampler.name
    ]
    qualifiers = [] if sampler.noise_mode == "paper" else [sampler.noise_mode]
    if sampler.noise_correlation > 0:
        qualifiers.append(qualifier("noise_correlation", sampler.noise_correlation))
    if sampler.sigma_scale != 1:
        qualifiers.append(qualifier("sigma_scale", sampler.sigma_scale))
    return method_label(name, qualifiers)


# Override keys that another result column records (task, method, seed, N, the disturbance's
# magnitudes, ...); the keys that change nothing a run computes are conf/config.yaml's
# override_dirname.exclude_keys (dirname_excluded_keys).
RECORDED_ELSEWHERE = frozenset({
    "task", "method", "sampler", "sampler.name", "sampler.num_knots", "sampler.noise_mode", "sampler.noise_correlation", "sampler.sigma_scale", "seed", "num_episodes",
    "batch_samplers", "backend", "backend.name", "backend.device", "mppi.num_samples", "mppi.horizon",
    "mppi.temperature", "mppi.weighting", "mppi.nominal_mode", "mppi.assumed_delay_steps", "mppi.delay_sampling",
    "mppi.sample_around", "max_steps", "task.plant_model.cone",
    "task.plant_model.timestep", "disturbance.push_impulse", "disturbance.push_interval_steps",
    "disturbance.push_duration_steps", "disturbance.friction_scale", "disturbance.payload_mass",
    "disturbance.action_delay_steps", "disturbance.contact_solref", "output_dir",
})


def dirname_excluded_keys() -> list[str]:
    """The override keys kept out of a sweep's run directory names: they change nothing a run computes."""
    return list(OmegaConf.load(CONF_DIR / "config.yaml").hydra.job.config.override_dirname.exclude_keys)


def variant_label(overrides: Sequence[str], ignore: Sequence[str] = ()) -> str:
    """The overrides of a job that no result column records, sorted and comma-joined ('' if none).

    They are a setting of their own (a sigma, a cost weight, a solver option), so a row's method
    carries them, e.g. 'LinearInterp-w10 [task.noise_sigma.walk=[0.1,0.1,0.1]]': runs that differ
    only there are then never taken for repeats of one episode. ignore: the keys that change
    nothing a run computes (dirname_excluded_keys).
    """
    kept = []
    for override in overrides:
        key = override.split("=", 1)[0].lstrip("+~")
        if key in RECORDED_ELSEWHERE or key in ignore or key.startswith(("hydra.", "hydra/")):
            continue
        kept.append(override.lstrip("+"))
    return ",".join(sorted(kept))


def episode_specs(cfg: RunConfig) -> list:
    """The episodes one job runs: num_episodes seeds, for each of batch_samplers (or the sampler)."""
    from .episode import EpisodeSpec

    samplers = list(cfg.batch_samplers) or [cfg.sampler]
    return [EpisodeSpec(cfg.seed + i, sampler) for sampler in samplers for i in range(cfg.num_episodes)]


def result_row(cfg: RunConfig, sampler: SamplerConfig, seed: int, batch_size: int, variant: str = "") -> dict:
    """The identifying columns of one episode's row (variant: see variant_label; no column when empty)."""
    return {
        "task": cfg.task.name,
        "method": f"{sampler_label(sampler)} [{variant}]" if variant else sampler_label(sampler),
        **({"variant": variant} if variant else {}),
        "sampler": sampler.name,
        "num_knots": sampler.num_knots if sampler.name != "normal" else cfg.mppi.horizon,
        "seed": seed,
        "backend": cfg.backend.name,
        "N": cfg.mppi.num_samples,
        "H": cfg.mppi.horizon,
        "lambda": cfg.mppi.temperature,
        "weighting": cfg.mppi.weighting,
        "nominal_mode": cfg.mppi.nominal_mode,
        "assumed_delay_steps": cfg.mppi.assumed_delay_steps,
        # without a delay it changes nothing, and the knots lie over the horizon either way
        "delay_sampling": cfg.mppi.delay_sampling if cfg.mppi.assumed_delay_steps else "horizon",
        # Normal's basis is the identity, so its samples are the same either way
        "sample_around": cfg.mppi.sample_around if sampler.name != "normal" else "knots",
        "noise_mode": sampler.noise_mode,
        "noise_correlation": sampler.noise_correlation,
        "sigma_scale": sampler.sigma_scale,
        "max_steps": cfg.max_steps,
        "plant_cone": cfg.task.plant_model.cone,
        "plant_timestep": cfg.task.plant_model.timestep,
        "control_period": cfg.task.control_period,
        "push_impulse": cfg.disturbance.push_impulse,
        "push_interval_steps": cfg.disturbance.push_interval_steps,
        "push_duration_steps": cfg.disturbance.push_duration_steps,
        "friction_scale": cfg.disturbance.friction_scale,
        "payload_mass": cfg.disturbance.payload_mass,
        "action_delay_steps": cfg.disturbance.action_delay_steps,
        "contact_solref": contact_solref_label(cfg.disturbance.contact_solref),
        "batch_size": batch_size,
        **installed_versions(),
    }


def run_job(cfg: RunConfig, output_dir: Path, variant: str = "") -> list[dict]:
    """Run the configured episodes and write results.json, results.csv, traces and config.

    results.json is written last and atomically: its presence marks the run as finished. Until
    then the episodes in flight are checkpointed every cfg.checkpoint_every_s, and a rerun
    continues from the checkpoint.
    """
    import pandas as pd
    from tqdm import tqdm

    from .checkpoint import CHECKPOINT_NAME
    from .episode import run_episodes
    from .io import write_json, write_npz, write_text

    specs = episode_specs(cfg)
    write_text(output_dir / "config.yaml", OmegaConf.to_yaml(OmegaConf.structured(cfg)))
    label = sampler_label(cfg.sampler) if len(specs) == 1 else f"{len(specs)} episodes"
    bar = tqdm(total=cfg.max_steps, desc=f"{cfg.task.name} {label}", unit="step", disable=not cfg.progress)

    first_call = True

    def progress(step: int, active) -> None:
        nonlocal first_call
        if first_call and step > 0:
            print(f"mppi-run: {output_dir} continues from its checkpoint at control step {step}")
        first_call = False
        bar.update(step + 1 - bar.n)
        if step % 25 == 0:
            bar.set_postfix(active=int(active.sum()))

    checkpoint = output_dir / CHECKPOINT_NAME
    try:
        results = run_episodes(cfg, specs, progress=progress, checkpoint=checkpoint, checkpoint_every_s=cfg.checkpoint_every_s)
    finally:
        bar.close()
    rows = []
    for result in results:
        rows.append({**result_row(cfg, result.sampler, result.seed, len(results), variant), **result.metrics.as_dict()})
        if cfg.save_trace:
            name = f"trace_{sampler_label(result.sampler)}_seed{result.seed}.npz" if len(specs) > 1 else f"trace_seed{result.seed}.npz"
            write_npz(output_dir / name, result.trace)
    write_text(output_dir / "results.csv", pd.DataFrame(rows).to_csv(index=False))
    write_json(output_dir / "results.json", rows)
    checkpoint.unlink(missing_ok=True)  # only now: the results are safe
    return rows


def failure_rows(cfg: RunConfig, error: BaseException, variant: str = "") -> list[dict]:
    """Rows recording a crashed run: success false, failure_reason 'error', the message."""
    message = f"{type(error).__name__}: {error}"
    return [
        {**result_row(cfg, spec.sampler, spec.seed, 0, variant), "success": False, "failure_reason": "error",
         "steps_to_goal": cfg.max_steps, "steps_run": 0, "error": message}
        for spec in episode_specs(cfg)
    ]


def _crash_error(results: Path) -> str | None:
    """The error of a results.json that holds only crash rows (failure_reason 'error'), else None."""
    try:
        rows = json.loads(results.read_text())
    except (OSError, ValueError) as err:  # atomic writes make this unlikely; a rerun is the safe answer
        return f"unreadable results.json: {err}"
    if isinstance(rows, list) and rows and all(isinstance(r, dict) and r.get("failure_reason") == "error" for r in rows):
        return str(rows[0].get("error", "error"))
    return None


def _print_rows(rows: list[dict], output_dir: Path) -> None:
    for row in rows:
        status = "success" if row["success"] else f"failed ({row['failure_reason']})"
        print(
            f"{row['task']} {row['method']} seed={row['seed']}: {status}, steps_to_goal={row['steps_to_goal']}, "
            f"ms/iter={row['ms_per_iter_mean']:.2f}±{row['ms_per_iter_std']:.2f}, "
            f"action_rate={row['action_rate']:.4f}, torque_rms={row['torque_rms']:.2f}"
        )
    print(f"results written to {output_dir}")


def execute(run: RunConfig, output_dir: Path, multirun: bool, variant: str = "") -> list[dict] | None:
    """One job of `mppi-run`: skip it if finished (resume), else run it and print its rows.

    A job whose results.json holds only crash rows is not finished: a resume runs it again.
    A crash becomes a recorded failure row; in a multirun the sweep goes on, a single run exits 1.
    variant: the job's overrides that no result column records (variant_label).
    Returns the rows written, or None when the job was skipped or failed.
    """
    from .io import write_json

    results = output_dir / "results.json"
    if run.resume and results.exists():
        error = _crash_error(results)
        if error is None:
            print(f"mppi-run: {output_dir} is finished (results.json exists); skipping it (resume=false reruns it)")
            return None
        # a crash row records no episode, only an error (a missing driver, a lost GPU): retry it
        print(f"mppi-run: {output_dir} crashed last time ({error}); running it again")
    try:
        rows = run_job(run, output_dir, variant)
    except Exception as err:  # a crashed run is a recorded failure; a sweep goes on
        write_json(output_dir / "results.json", failure_rows(run, err, variant))
        print(f"mppi-run: run failed: {type(err).__name__}: {err} (recorded in {output_dir / 'results.json'})", file=sys.stderr)
        if multirun:
            return None
        sys.exit(1)
    _print_rows(rows, output_dir)
    return rows


def run_config_or_exit(cfg: DictConfig) -> RunConfig:
    """The validated RunConfig for a run on this machine, or exit 2 with the error (no traceback)."""
    try:
        run = to_run_config(cfg)
        check_device_present(run.backend.device)
        return run
    except ConfigError as err:
        print(f"mppi-run: invalid configuration: {err}", file=sys.stderr)
        sys.exit(2)


@hydra.main(version_base=None, config_path=str(CONF_DIR), config_name="config")
def _hydra_main(cfg: DictConfig) -> None:
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    run = run_config_or_exit(cfg)
    hydra_cfg = HydraConfig.get()
    variant = variant_label(hydra_cfg.overrides.task, hydra_cfg.job.config.override_dirname.exclude_keys)
    execute(run, Path(run.output_dir or hydra_cfg.runtime.output_dir), hydra_cfg.mode == RunMode.MULTIRUN, variant)


def main() -> None:
    """`mppi-run [-m] KEY=VALUE...`; `mppi-run -m ... --plan` lists a sweep's jobs and what a run of it
    would do with each (finished, crashed, in flight, to run) without running any."""
    register_schemas()
    args = sys.argv[1:]
    multirun = bool({"-m", "--multirun"} & set(args))
    plan = "--plan" in args
    try:  # before Hydra, whose message for an unknown key does not list the known ones
        if plan and not multirun:
            raise ConfigError("--plan lists the jobs of a sweep: give it with -m (mppi-run -m KEY=V1,V2 ... --plan)")
        args = [a for a in args if a != "--plan"]
        check_overrides(args, config_groups())
        if multirun:
            from .experiments import check_job_dirnames, check_sweep_configs, sweep_plan

            check_job_dirnames(args)
            if plan:
                print(sweep_plan(args))
                return
            check_sweep_configs(args, devices_present=True)
    except ConfigError as err:
        print(f"mppi-run: invalid configuration: {err}", file=sys.stderr)
        sys.exit(2)
    _hydra_main()


if __name__ == "__main__":
    main()
