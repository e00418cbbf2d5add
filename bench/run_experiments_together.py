"""Run the jobs of several experiments at once, each job a thread on its own CUDA stream.

    python bench/run_experiments_together.py paper_batched sample_efficiency_batched robustness_batched \
        -- save_trace=false progress=false

One process for several sweeps is what the `streams` launcher does for one: latency-bound jobs
overlap on one GPU. Each job lands where `mppi-run -m experiment=NAME` puts it (runs/sweeps/NAME/
<overrides>), with its resume and failure rows, so the usual `mppi-run -m` and `mppi-report`
commands see the same directories. Prints the wall time of the whole set.
"""

from __future__ import annotations

import itertools
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from omegaconf import OmegaConf

from mppi_torch.app import CONF_DIR, compose_config, execute
from mppi_torch.config import register_schemas
from mppi_torch.sim.cuda_sections import own_stream


def jobs_of(experiment: str, extra: list[str]) -> list[tuple[list[str], Path]]:
    """(overrides, output dir) of each job of the experiment's sweep, as Hydra would name them."""
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        cfg = compose("config", overrides=[f"experiment={experiment}", *extra], return_hydra_config=True)
    params = OmegaConf.to_container(cfg.hydra.sweeper.params)
    exclude = set(cfg.hydra.job.config.override_dirname.exclude_keys)
    sweep_dir = Path(str(cfg.hydra.sweep.dir))
    keys = list(params)
    jobs = []
    for values in itertools.product(*(str(params[k]).split(",") for k in keys)):
        overrides = [*extra, *(f"{k}={v}" for k, v in zip(keys, values))]
        name = ",".join(sorted(o for o in overrides if o.split("=")[0] not in exclude))
        jobs.append(([f"experiment={experiment}", *overrides], sweep_dir / name))
    return jobs


def main() -> None:
    args = sys.argv[1:]
    experiments, extra = (args[: args.index("--")], args[args.index("--") + 1 :]) if "--" in args else (args, [])
    if not experiments:
        raise SystemExit(__doc__)
    register_schemas()  # the composed config's defaults name the typed schema
    jobs = [job for name in experiments for job in jobs_of(name, extra)]
    runs = [(compose_config(overrides), out) for overrides, out in jobs]  # all validated before any starts
    print(f"{len(runs)} jobs on {len(runs)} streams", flush=True)

    def one(job) -> None:
        run, out = job
        out.mkdir(parents=True, exist_ok=True)
        with own_stream(run.backend.device):
            execute(run, out, multirun=True)

    start = time.perf_counter()
    with ThreadPoolExecutor(max_workers=len(runs)) as pool:
        list(pool.map(one, runs))
    print(f"wall_s {time.perf_counter() - start:.1f} for {len(runs)} jobs of {experiments}", flush=True)


if __name__ == "__main__":
    main()
