"""One job of a run or sweep: its episodes, run and written as result rows, or a recorded crash.

A job's ``results.json`` is written last and atomically, so its presence marks the job finished
and a rerun of a killed sweep skips it (`execute`); until then the episodes in flight are
checkpointed, and a rerun continues from the checkpoint.
"""

from __future__ import annotations

import json
import signal
import sys
import time
from pathlib import Path

from omegaconf import OmegaConf

from .config import RunConfig
from .episode import EpisodeSpec
from .interrupts import Interrupted, StopSignals
from .pool import WallBudgetSpent
from .labels import method_of
from .rows import result_row


def episode_specs(cfg: RunConfig) -> list[EpisodeSpec]:
    """The episodes one job runs: num_episodes seeds for each of batch_optimizers (or the optimizer)
    x batch_samplers (or the sampler)."""
    samplers = list(cfg.batch_samplers) or [cfg.sampler]
    optimizers = list(cfg.batch_optimizers) or [cfg.optimizer]
    return [EpisodeSpec(cfg.seed + i, sampler, optimizer) for optimizer in optimizers for sampler in samplers
            for i in range(cfg.num_episodes)]


def failure_rows(cfg: RunConfig, error: BaseException, variant: str = "") -> list[dict]:
    """Rows recording a crashed run: success false, failure_reason 'error', the message."""
    message = f"{type(error).__name__}: {error}"
    return [
        {**result_row(cfg, spec.sampler, spec.seed, 0, variant, spec.optimizer), "success": False, "failure_reason": "error",
         "steps_to_goal": cfg.max_steps, "steps_run": 0, "error": message}
        for spec in episode_specs(cfg)
    ]


# without a terminal (a log file, a scheduler's output) progress is a line this often, not a bar
PROGRESS_LINE_EVERY_S = 60.0


def run_job(cfg: RunConfig, output_dir: Path, variant: str = "", stop: StopSignals | None = None) -> list[dict]:
    """Run the configured episodes and write results.json, results.csv, traces and config.

    results.json is written last and atomically: its presence marks the run as finished. Until
    then the episodes in flight are checkpointed every cfg.checkpoint_every_s, and a rerun
    continues from the checkpoint. stop: see `run_episodes` (raises `Interrupted`).
    Progress (cfg.progress) is a bar on a terminal, and a line every PROGRESS_LINE_EVERY_S
    elsewhere, so that a log holds no carriage-return redraws.
    """
    import pandas as pd
    from tqdm import tqdm

    from .checkpoint import CHECKPOINT_NAME
    from .episode import run_episodes
    from .io import write_json, write_npz, write_text

    specs = episode_specs(cfg)
    write_text(output_dir / "config.yaml", OmegaConf.to_yaml(OmegaConf.structured(cfg)))
    label = method_of(cfg.sampler, cfg.optimizer) if len(specs) == 1 else f"{len(specs)} episodes"
    description = f"{cfg.task.name} {label}"
    on_terminal = cfg.progress and sys.stderr.isatty()
    bar = tqdm(total=cfg.max_steps, desc=description, unit="step", disable=not on_terminal)

    first_call = True
    last_line = time.monotonic()

    def progress(step: int, active) -> None:
        nonlocal first_call, last_line
        if first_call and step > 0:
            print(f"mppi-run: {output_dir} continues from its checkpoint at control step {step}")
        first_call = False
        bar.update(step + 1 - bar.n)
        if step % 25 == 0:
            bar.set_postfix(active=int(active.sum()))
        if cfg.progress and not on_terminal and time.monotonic() - last_line >= PROGRESS_LINE_EVERY_S:
            last_line = time.monotonic()
            print(f"mppi-run: {description}: control step {step + 1} of at most {cfg.max_steps}, "
                  f"{int(active.sum())} of {len(specs)} episodes running", file=sys.stderr, flush=True)

    checkpoint = output_dir / CHECKPOINT_NAME

    def row_of(result) -> dict:
        return {**result_row(cfg, result.sampler, result.seed, len(specs), variant, result.optimizer, result.latency),
                **result.metrics.as_dict()}

    def write_trace(result) -> None:
        if cfg.save_trace:
            method = method_of(result.sampler, result.optimizer).replace(" / ", "_")
            name = f"trace_{method}_seed{result.seed}.npz" if len(specs) > 1 else f"trace_seed{result.seed}.npz"
            write_npz(output_dir / name, result.trace)

    try:
        if cfg.pool.slots > 0:
            from .pool import EpisodeRows, run_pool

            sink = EpisodeRows(output_dir)

            def on_episode(index: int, result) -> None:
                sink.write(index, row_of(result))  # the row first: a trace that cannot be written loses no episode
                write_trace(result)

            finished = run_pool(cfg, specs, output_dir, on_episode, checkpoint=checkpoint,
                                checkpoint_every_s=cfg.checkpoint_every_s, stop=stop, progress=progress)
            rows = [finished[i] for i in range(len(specs))]
        else:
            results = run_episodes(cfg, specs, progress=progress, checkpoint=checkpoint,
                                   checkpoint_every_s=cfg.checkpoint_every_s, stop=stop)
            rows = [row_of(result) for result in results]
            for result in results:
                write_trace(result)
    finally:
        bar.close()
    write_text(output_dir / "results.csv", pd.DataFrame(rows).to_csv(index=False))
    write_json(output_dir / "results.json", rows)
    checkpoint.unlink(missing_ok=True)  # only now: the results are safe
    if cfg.pool.slots > 0:
        import shutil

        shutil.rmtree(output_dir / "episodes", ignore_errors=True)  # results.json holds them all now
    return rows


def crash_error(results: Path) -> str | None:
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


def _exit_stopped(signum: int, kept: str, again: str) -> None:
    """Print what a stopped job keeps and how to continue, in one line; exit 128 + signum (130, 143)."""
    print(f"mppi-run: stopped by {signal.Signals(signum).name}; {kept}; {again}", file=sys.stderr, flush=True)
    sys.exit(128 + signum)


def _continue_hint(output_dir: Path, multirun: bool) -> str:
    """How to continue a stopped job: a sweep's run directories are named by its overrides, a single
    run's by the time it started, so a rerun of one names its directory."""
    if multirun:
        return "run the same command again to continue (finished runs are skipped)"
    return f"to continue, run the same command with hydra.run.dir={output_dir}"


def execute(run: RunConfig, output_dir: Path, multirun: bool, variant: str = "",
            stop: StopSignals | None = None) -> list[dict] | None:
    """One job of `mppi-run`: skip it if finished (resume), else run it and print its rows.

    A job whose results.json holds only crash rows is not finished: a resume runs it again.
    A crash becomes a recorded failure row; in a multirun the sweep goes on, a single run exits 1.
    variant: the job's overrides that no result column records (rows.variant_label).
    stop: a signal it has received stops the job at the end of a control step, saving the
    episodes in flight where checkpoints are on; one line says what is kept and how to continue,
    and the process exits 130 (SIGINT) or 143 (SIGTERM). A sweep stops there too.
    Returns the rows written, or None when the job was skipped or failed.
    """
    from .io import write_json

    if stop is not None and stop.requested:  # between two jobs of a sweep
        _exit_stopped(stop.signum, "the finished runs are kept" if multirun else "nothing was run",
                      _continue_hint(output_dir, multirun) if multirun else "run the same command again")
    results = output_dir / "results.json"
    if run.resume and results.exists():
        error = crash_error(results)
        if error is None:
            print(f"mppi-run: {output_dir} is finished (results.json exists); skipping it (resume=false reruns it)")
            return None
        # a crash row records no episode, only an error (a missing driver, a lost GPU): retry it
        print(f"mppi-run: {output_dir} crashed last time ({error}); running it again")
    try:
        rows = run_job(run, output_dir, variant, stop)
    except WallBudgetSpent as spent:
        print(f"mppi-run: {output_dir}: {spent}; the episodes in flight are saved in {spent.checkpoint}; "
              f"{_continue_hint(output_dir, multirun)}", file=sys.stderr, flush=True)
        return None
    except Interrupted as stopped:
        kept = (f"the episodes in flight are saved in {stopped.checkpoint} (before control step {stopped.step})"
                if stopped.checkpoint is not None else
                f"this run's {stopped.step} control steps are not kept (checkpoint_every_s=0)")
        if multirun:
            kept += ", the finished runs are kept"
        _exit_stopped(stopped.signum, kept, _continue_hint(output_dir, multirun))
    except Exception as err:  # a crashed run is a recorded failure; a sweep goes on
        write_json(output_dir / "results.json", failure_rows(run, err, variant))
        print(f"mppi-run: run failed: {type(err).__name__}: {err} (recorded in {output_dir / 'results.json'})", file=sys.stderr)
        if multirun:
            return None
        sys.exit(1)
    _print_rows(rows, output_dir)
    if stop is not None and stop.requested:  # the signal came after the last control step
        kept = f"this run had finished, its results are in {output_dir}"
        _exit_stopped(stop.signum, kept, _continue_hint(output_dir, True) if multirun else "nothing is left to run")
    return rows
