"""One job of a run or sweep: its episodes, run and written as result rows, or a recorded crash.

A job's ``results.json`` is written atomically once its episodes end, so its presence marks the job
finished and a rerun of a killed sweep skips it (`execute`); until then the episodes in flight are
checkpointed, and a rerun continues from the checkpoint. Its traces follow the rows, so a trace a
full disk refuses is a warning in its row, not a lost episode (`write_results`). A worker claims a
job before running it (`CLAIM_NAME`), so that several workers of one sweep split it.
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
from .labels import method_of
from .pool import WallBudgetSpent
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


# the lock file in a job's folder that its worker holds while it runs the job (`execute`, `mppi_torch.claims`)
CLAIM_NAME = "claim.lock"

# without a terminal (a log file, a scheduler's output) progress is a line this often, not a bar
PROGRESS_LINE_EVERY_S = 60.0


def run_job(cfg: RunConfig, output_dir: Path, variant: str = "", stop: StopSignals | None = None) -> list[dict]:
    """Run the configured episodes and write results.json, results.csv, traces and config.

    results.json is written atomically when the episodes end, before the traces (`write_results`):
    its presence marks the run as finished. Until then the episodes in flight are checkpointed
    every cfg.checkpoint_every_s, and a rerun continues from the checkpoint.
    stop: see `run_episodes` (raises `Interrupted`).
    Progress (cfg.progress) is a bar on a terminal, and a line every PROGRESS_LINE_EVERY_S
    elsewhere, so that a log holds no carriage-return redraws.
    """
    from tqdm import tqdm

    from .checkpoint import CHECKPOINT_NAME
    from .episode import run_episodes
    from .io import write_text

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

    def trace_name(result) -> str:
        method = method_of(result.sampler, result.optimizer).replace(" / ", "_")
        return f"trace_{method}_seed{result.seed}.npz" if len(specs) > 1 else f"trace_seed{result.seed}.npz"

    try:
        if cfg.pool.slots > 0:
            from .io import is_disk_full, write_npz
            from .pool import EpisodeRows, run_pool

            sink = EpisodeRows(output_dir)

            def on_episode(index: int, result) -> None:
                row = row_of(result)
                sink.write(index, row)  # the row first: a trace that cannot be written loses no episode
                if cfg.save_trace:
                    try:
                        write_npz(output_dir / trace_name(result), result.trace)
                    except OSError as err:
                        row["warning"] = f"{trace_name(result)} not written: {err.strerror or err}"
                        sink.write(index, row)
                        if is_disk_full(err):
                            raise

            finished = run_pool(cfg, specs, output_dir, on_episode, checkpoint=checkpoint,
                                checkpoint_every_s=cfg.checkpoint_every_s, stop=stop, progress=progress)
            rows, traces = [finished[i] for i in range(len(specs))], []
        else:
            results = run_episodes(cfg, specs, progress=progress, checkpoint=checkpoint,
                                   checkpoint_every_s=cfg.checkpoint_every_s, stop=stop)
            rows = [row_of(result) for result in results]
            traces = [(row, trace_name(result), result.trace) for row, result in zip(rows, results) if cfg.save_trace]
    finally:
        bar.close()
    write_results(output_dir, rows, traces, checkpoint)
    if cfg.pool.slots > 0:
        import shutil

        shutil.rmtree(output_dir / "episodes", ignore_errors=True)  # results.json holds them all now
    return rows


def write_results(output_dir: Path, rows: list[dict], traces: list[tuple[dict, str, dict]], checkpoint: Path) -> None:
    """Write a job's rows, then what goes with them: the rows come first, so no finished episode is lost.

    results.json first (from then on the job is finished and its checkpoint goes), then each trace
    (row, file name, arrays) and results.csv. One that cannot be written is a warning in the rows it
    belongs to (the row's ``warning`` column; results.csv's in every row), and results.json is
    written again with it. Raises the OSError of a full disk (`io.is_disk_full`) once the rest is
    written, so that a sweep stops there (`execute`) instead of running jobs it cannot keep.
    """
    import pandas as pd

    from .io import is_disk_full, write_json, write_npz, write_text

    results = output_dir / "results.json"
    write_json(results, rows)
    checkpoint.unlink(missing_ok=True)  # only now: the results are safe
    failed: list[OSError] = []

    def attempt(write, what: str, owners: list[dict]) -> None:
        try:
            write()
        except OSError as err:
            if err.filename is None:  # a write to an open file names none
                err.filename = str(output_dir / what)
            failed.append(err)
            for row in owners:
                row["warning"] = "; ".join(filter(None, [row.get("warning"), f"{what} not written: {err.strerror or err}"]))
            if not is_disk_full(err):  # a full disk is the one line `execute` prints
                print(f"mppi-run: warning: {output_dir / what} not written: {err}", file=sys.stderr, flush=True)

    for row, name, arrays in traces:
        attempt(lambda: write_npz(output_dir / name, arrays), name, [row])
    attempt(lambda: write_text(output_dir / "results.csv", pd.DataFrame(rows).to_csv(index=False)), "results.csv", rows)
    if failed:
        try:
            write_json(results, rows)
        except OSError as err:  # the rows stay as first written, without the warning
            failed.append(err)
    full = [err for err in failed if is_disk_full(err)]
    if full:
        raise full[0]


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


def _exit_stopped(signum: int, kept: str, again: str, stop: StopSignals | None = None) -> None:
    """Print what a stopped job keeps and how to continue, in one line; hand the signal on to the
    handler it had before (`StopSignals.pass_on`: submitit's requeue of a warned job), then exit
    128 + signum (130, 143, 140)."""
    print(f"mppi-run: stopped by {signal.Signals(signum).name}; {kept}; {again}", file=sys.stderr, flush=True)
    if stop is not None:
        stop.pass_on()
    sys.exit(128 + signum)


def _continue_hint(output_dir: Path, multirun: bool) -> str:
    """How to continue a stopped job: a sweep's run directories are named by its overrides, a single
    run's by the time it started, so a rerun of one names its directory."""
    if multirun:
        return "run the same command again to continue (finished runs are skipped)"
    return f"to continue, run the same command with hydra.run.dir={output_dir}"


def _exit_disk_full(output_dir: Path, err: BaseException, multirun: bool) -> None:
    """One line for a job that met a full disk: the folder, its free space, what is kept; exit 1."""
    from .checkpoint import CHECKPOINT_NAME
    from .io import disk_full_line

    results = output_dir / "results.json"
    if _finished(results):
        kept = f"this run's episodes are kept in {results}"
    elif (output_dir / CHECKPOINT_NAME).exists():
        kept = f"this run continues from its last checkpoint, {output_dir / CHECKPOINT_NAME}"
    else:
        kept = "this run starts again"
    if multirun:
        kept += ", the finished runs are kept"
    again = "run the same command again" + (" to continue (finished runs are skipped)" if multirun else "")
    print(f"mppi-run: {disk_full_line(output_dir, err)}; {kept}; free some space, then {again}", file=sys.stderr, flush=True)
    sys.exit(1)


def _finished(results: Path) -> bool:
    return results.exists() and crash_error(results) is None


def execute(run: RunConfig, output_dir: Path, multirun: bool, variant: str = "",
            stop: StopSignals | None = None) -> list[dict] | None:
    """One job of `mppi-run`: skip it if finished (resume) or claimed, else claim it, run it and print its rows.

    A job whose results.json holds only crash rows is not finished: a resume runs it again.
    The claim (`mppi_torch.claims`, the lock file CLAIM_NAME in the job's folder) keeps several
    workers of one sweep off each other's jobs: a job another live worker holds is skipped, one
    whose worker is gone is taken over; it is released when the job ends.
    A crash becomes a recorded failure row; in a multirun the sweep goes on, a single run exits 1.
    A full disk stops the job and the sweep in one line naming the folder and its free space, exit 1,
    keeping what was finished (`write_results`) so that the same command continues.
    variant: the job's overrides that no result column records (rows.variant_label).
    stop: a signal it has received stops the job at the end of a control step, saving the
    episodes in flight where checkpoints are on; one line says what is kept and how to continue,
    and the process exits 130 (SIGINT), 143 (SIGTERM) or 140 (SIGUSR2). A sweep stops there too.
    Returns the rows written, or None when the job was skipped or failed.
    """
    from .claims import claim, holder
    from .io import is_disk_full

    if stop is not None and stop.requested:  # between two jobs of a sweep
        _exit_stopped(stop.signum, "the finished runs are kept" if multirun else "nothing was run",
                      _continue_hint(output_dir, multirun) if multirun else "run the same command again", stop)
    results = output_dir / "results.json"
    if run.resume and _finished(results):
        print(f"mppi-run: {output_dir} is finished (results.json exists); skipping it (resume=false reruns it)")
        return None
    try:
        held = claim(output_dir / CLAIM_NAME)
    except OSError as err:
        if is_disk_full(err):
            _exit_disk_full(output_dir, err, multirun)
        raise
    if held is None:
        found = holder(output_dir / CLAIM_NAME)
        print(f"mppi-run: {output_dir} is being run by {found.describe() if found else 'another worker'}; skipping it")
        return None
    try:
        if run.resume and _finished(results):  # finished by another worker since the look above
            print(f"mppi-run: {output_dir} is finished (results.json exists); skipping it (resume=false reruns it)")
            return None
        if run.resume and results.exists():
            # a crash row records no episode, only an error (a missing driver, a lost GPU): retry it
            print(f"mppi-run: {output_dir} crashed last time ({crash_error(results)}); running it again")
        return _run_and_report(run, output_dir, multirun, variant, stop)
    finally:
        held.release()


def _run_and_report(run: RunConfig, output_dir: Path, multirun: bool, variant: str, stop: StopSignals | None) -> list[dict] | None:
    """`execute`'s run of a claimed job: its rows printed, or its stop, full disk or crash reported."""
    from .io import is_disk_full, write_json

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
        _exit_stopped(stopped.signum, kept, _continue_hint(output_dir, multirun), stop)
    except Exception as err:  # a crashed run is a recorded failure; a sweep goes on
        if is_disk_full(err):
            _exit_disk_full(output_dir, err, multirun)
        try:
            write_json(output_dir / "results.json", failure_rows(run, err, variant))
        except OSError as written:
            if is_disk_full(written):
                _exit_disk_full(output_dir, written, multirun)
            raise
        print(f"mppi-run: run failed: {type(err).__name__}: {err} (recorded in {output_dir / 'results.json'})", file=sys.stderr)
        if multirun:
            return None
        sys.exit(1)
    _print_rows(rows, output_dir)
    if stop is not None and stop.requested:  # the signal came after the last control step
        kept = f"this run had finished, its results are in {output_dir}"
        _exit_stopped(stop.signum, kept, _continue_hint(output_dir, True) if multirun else "nothing is left to run", stop)
    return rows
