"""Run the jobs of several experiments at once, each job a thread on its own CUDA stream.

    python bench/run_experiments_together.py paper_batched sample_efficiency_batched robustness_batched \
        -- save_trace=false progress=false

One process for several sweeps is what the `streams` launcher does for one: latency-bound jobs
overlap on one GPU. Each job lands where `mppi-run -m experiment=NAME` puts it (runs/sweeps/NAME/
<overrides>), with its resume and failure rows, so the usual `mppi-run -m` and `mppi-report`
commands see the same directories. Prints the wall time of the whole set.
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import ThreadPoolExecutor

from mppi_torch.compose import compose_config
from mppi_torch.jobs import execute
from mppi_torch.rows import DIRNAME_EXCLUDED_KEYS, variant_label
from mppi_torch.config import ConfigError
from mppi_torch.experiments import experiment_jobs
from mppi_torch.sim.cuda_sections import own_stream


def main() -> None:
    args = sys.argv[1:]
    experiments, extra = (args[: args.index("--")], args[args.index("--") + 1 :]) if "--" in args else (args, [])
    if not experiments:
        raise SystemExit(__doc__)
    try:
        jobs = [job for name in experiments for job in experiment_jobs(name, extra)]
        excluded = DIRNAME_EXCLUDED_KEYS
        runs = [(compose_config(overrides), out, variant_label(overrides, excluded)) for overrides, out in jobs]  # all validated before any starts
    except ConfigError as error:
        raise SystemExit(f"run_experiments_together: {error}") from None
    print(f"{len(runs)} jobs on {len(runs)} streams", flush=True)

    def one(job) -> None:
        run, out, variant = job
        out.mkdir(parents=True, exist_ok=True)
        with own_stream(run.backend.device):
            execute(run, out, multirun=True, variant=variant)

    start = time.perf_counter()
    with ThreadPoolExecutor(max_workers=len(runs)) as pool:
        list(pool.map(one, runs))
    print(f"wall_s {time.perf_counter() - start:.1f} for {len(runs)} jobs of {experiments}", flush=True)


if __name__ == "__main__":
    main()
