"""`mppi-run`: the Hydra entry point (conf groups task/, sampler/, backend/).

With no arguments: walk_straight with CubicSpline-k4 on the CPU backend, one episode, a progress
bar, metrics printed and written (with the resolved config) into the run directory under runs/.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Sequence

import hydra
from omegaconf import DictConfig, OmegaConf

from .config import ConfigError, RunConfig, SamplerConfig, register_schemas, validate_run_config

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
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        return to_run_config(compose(config_name="config", overrides=list(overrides)))


def sampler_label(sampler: SamplerConfig) -> str:
    """The paper's name of a method, e.g. 'CubicSpline-k4'."""
    k = sampler.num_knots
    return {"normal": "Normal", "cubic": f"CubicSpline-k{k}", "bezier": f"Bezier-cp{k}", "linear": f"LinearInterp-w{k}"}[
        sampler.name
    ]


def run_job(cfg: RunConfig, output_dir: Path) -> list[dict]:
    """Run the configured episodes and write results.json, results.csv, traces and config."""
    import pandas as pd
    from tqdm import tqdm

    from .episode import run_episodes
    from .io import write_json, write_npz, write_text

    seeds = [cfg.seed + i for i in range(cfg.num_episodes)]
    bar = tqdm(total=cfg.max_steps, desc=f"{cfg.task.name} {sampler_label(cfg.sampler)}", unit="step", disable=not cfg.progress)

    def progress(step: int, active) -> None:
        bar.update(1)
        if step % 25 == 0:
            bar.set_postfix(active=int(active.sum()))

    try:
        results = run_episodes(cfg, seeds, progress=progress)
    finally:
        bar.close()
    rows = []
    for result in results:
        row = {
            "task": cfg.task.name,
            "method": sampler_label(result.sampler),
            "sampler": result.sampler.name,
            "num_knots": result.sampler.num_knots if result.sampler.name != "normal" else cfg.mppi.horizon,
            "seed": result.seed,
            "backend": cfg.backend.name,
            "N": cfg.mppi.num_samples,
            "H": cfg.mppi.horizon,
            "lambda": cfg.mppi.temperature,
            "weighting": cfg.mppi.weighting,
            "nominal_mode": cfg.mppi.nominal_mode,
            "max_steps": cfg.max_steps,
            "batch_size": len(results),
            **result.metrics.as_dict(),
        }
        rows.append(row)
        if cfg.save_trace:
            write_npz(output_dir / f"trace_seed{result.seed}.npz", result.trace)
    write_text(output_dir / "config.yaml", OmegaConf.to_yaml(OmegaConf.structured(cfg)))
    write_text(output_dir / "results.csv", pd.DataFrame(rows).to_csv(index=False))
    write_json(output_dir / "results.json", rows)
    return rows


def _print_rows(rows: list[dict], output_dir: Path) -> None:
    for row in rows:
        status = "success" if row["success"] else f"failed ({row['failure_reason']})"
        print(
            f"{row['task']} {row['method']} seed={row['seed']}: {status}, steps_to_goal={row['steps_to_goal']}, "
            f"ms/iter={row['ms_per_iter_mean']:.2f}±{row['ms_per_iter_std']:.2f}, "
            f"action_rate={row['action_rate']:.4f}, torque_rms={row['torque_rms']:.2f}"
        )
    print(f"results written to {output_dir}")


@hydra.main(version_base=None, config_path=str(CONF_DIR), config_name="config")
def _hydra_main(cfg: DictConfig) -> None:
    from hydra.core.hydra_config import HydraConfig

    try:
        run = to_run_config(cfg)
    except ConfigError as err:
        print(f"mppi-run: invalid configuration: {err}", file=sys.stderr)
        sys.exit(2)
    output_dir = Path(run.output_dir or HydraConfig.get().runtime.output_dir)
    rows = run_job(run, output_dir)
    _print_rows(rows, output_dir)


def main() -> None:
    register_schemas()
    _hydra_main()


if __name__ == "__main__":
    main()
