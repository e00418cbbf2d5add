"""``mppi-report SWEEP_DIR [SWEEP_DIR ...] [--out DIR]``: tables, CSVs and figures of a sweep, in one folder.

Several sweep dirs are pooled into one report (``--out`` is then required), e.g. the paper grid run
on the CPU and on the Warp backend: 10 episodes per cell instead of 5.

Writes into ``out_dir`` (default ``<sweep_dir>/report``):

* ``episodes.csv`` — the tidy per-episode table of :func:`load_runs`;
* ``summary.csv`` — :func:`summarize` (undefined values as empty cells);
* ``tables.md`` — one paper-style Markdown table per task, with the sweep's settings;
* ``paper_comparison.md`` — the paper's Tables I-III beside ours (population std, as the paper),
  when the sweep has any of the paper's task/method cells and sweeps no axis (N, a disturbance);
* ``<task>_{radar,tradeoff,steps,success}.{png,svg}`` — the figures;
* ``pooled.md`` / ``pooled.csv`` — with ``--pool COLUMN=V1,V2`` (repeatable): success pooled over
  those cells, each method against the best with Fisher's exact test (:mod:`.compare`).

Each file is written to a temp file and renamed, so a reader never sees a partial report file.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Mapping, Sequence

from .compare import compare_success, format_comparison, parse_pool, pooled_cells_label
from .paper_reference import format_paper_comparison
from .plots import pareto_plot, write_plots
from .tables import (format_tables, label_setting_variants, load_runs, summarize, sweep_settings, timing_notes,
                     write_csv)


def describe_sources(dirs: Sequence[str | os.PathLike]) -> str:
    """The report's sources in a line: three or more run dirs (each with its results.json) of one
    folder, a shell glob's expansion, become ``folder/ (n run dirs)``; the rest are named as given."""
    paths = [Path(d) for d in dirs]
    is_run = {path: (path / "results.json").is_file() for path in paths}
    siblings: dict[Path, int] = {}
    for path in paths:
        if is_run[path]:
            siblings[path.parent] = siblings.get(path.parent, 0) + 1
    parts, named = [], set()
    for path in paths:
        if not is_run[path] or siblings[path.parent] < 3:
            parts.append(str(path))
        elif path.parent not in named:
            named.add(path.parent)
            parts.append(f"{path.parent}/ ({siblings[path.parent]} run dirs)")
    return ", ".join(parts)


def write_report(
    sweep_dir: str | os.PathLike | Sequence[str | os.PathLike], out_dir: str | os.PathLike | None = None, *,
    cap: int | None = None, n_boot: int = 2000, seed: int = 0, timing: str | os.PathLike | None = None,
    pools: Sequence[Mapping[str, Sequence]] = (),
) -> dict[str, Path | list[Path]]:
    """Build the report of ``sweep_dir``; returns the paths written, keyed by kind.

    Keys: ``episodes``, ``summary``, ``tables`` (single paths) and ``radar``, ``tradeoff``,
    ``steps``, ``success`` (lists of figure paths). Raises FileNotFoundError / ValueError like
    :func:`load_runs`. timing: a bench_backends JSON whose clean one-controller times the
    sample-efficiency figure shows next to the runs' own; in a sweep over planner presets they
    give ``planners.md`` and the Pareto figures each preset's cost. Several sweep dirs pool their
    episodes (see :func:`load_runs`); out_dir is then required. pools: {column: values} selections, each
    written to ``pooled.md``/``pooled.csv`` as a method comparison (key ``pooled``).
    """
    from ..io import write_text

    sweeps = [Path(sweep_dir)] if isinstance(sweep_dir, (str, os.PathLike)) else [Path(d) for d in sweep_dir]
    if out_dir is None and len(sweeps) != 1:
        raise ValueError(f"{len(sweeps)} sweep dirs pooled: name the report's folder with out_dir (--out)")
    out = Path(out_dir) if out_dir is not None else sweeps[0] / "report"
    df = label_setting_variants(load_runs(sweeps))  # figures and axis tables keep such variants apart too
    pooled = [(where, compare_success(df, where)) for where in pools]  # a bad selection fails before any file
    summary = summarize(df, cap=cap, n_boot=n_boot, seed=seed)
    settings = sweep_settings(df)
    out.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path | list[Path]] = {
        "episodes": write_csv(df, out / "episodes.csv"),
        "summary": write_csv(summary, out / "summary.csv"),
        "tables": write_text(out / "tables.md", format_tables(summary, settings=settings, source=describe_sources(sweeps))),
    }
    from .axes import swept_axes

    # A sweep over N or a disturbance pools unlike episodes in each cell: beside the paper's single
    # setting that reads as a reproduction, which it is not.
    if not swept_axes(df):
        paper_summary = summarize(df, cap=cap, n_boot=n_boot, seed=seed, ddof=0)
        try:
            comparison = format_paper_comparison(paper_summary, notes=timing_notes(settings))
            paths["paper_comparison"] = write_text(out / "paper_comparison.md", comparison)
        except ValueError:  # none of the paper's cells in this sweep
            pass
    paths.update(write_plots(summary, out))
    if "planner" in df.columns and df["planner"].nunique() > 1:  # planning models compared
        paths.update(_write_planners(df, summary, out, timing=timing))
    if "optimizer" in df.columns and df["optimizer"].nunique() > 1:  # update rules compared
        paths.update(_write_optimizers(df, summary, out))
    from .realtime import latency_charged

    if not latency_charged(df).empty:  # closed loops that paid for planning time
        paths.update(_write_realtime(df, out))
    paths.update(_write_axes(df, out, n_boot=n_boot, seed=seed, timing=timing))
    if pooled:
        paths.update(_write_pooled(pooled, out))
    return paths


def _write_pooled(pooled, out: Path) -> dict[str, Path]:
    """pooled.md (a section per selection and task) and pooled.csv (a ``cells`` column names the selection)."""
    import pandas as pd

    from ..io import write_text
    from .tables import TASK_ORDER, ordered

    sections, frames = [], []
    for where, comparison in pooled:
        cells = pooled_cells_label(where)
        for task in ordered(comparison["task"], TASK_ORDER):
            heading = f"{task}, {cells}" if cells else task
            sections.append(f"## {heading}\n\n{format_comparison(comparison, task, where)}")
        frames.append(comparison.assign(cells=cells or "all"))
    return {
        "pooled": write_text(out / "pooled.md", "# Methods compared over pooled cells\n\n" + "\n\n".join(sections) + "\n"),
        "pooled_csv": write_csv(pd.concat(frames, ignore_index=True), out / "pooled.csv"),
    }


def _write_planners(df, summary, out: Path, *, timing=None) -> dict[str, Path | list[Path]]:
    """planners.md / planners.csv (each preset against the faithful planner) and the Pareto figures;
    with a bench timing of the presets at the sweep's backend and N, both use its clean times."""
    from ..io import write_text
    from .planners import compare_planners, format_planner_table, pareto_summary, planner_timing

    backends, sizes = sorted(set(df["backend"].dropna())), sorted(set(df["N"].dropna().astype(int)))
    times, source = None, "the episodes' own mean (on the machines and under the load they ran with)"
    if timing is not None and len(backends) == 1 and len(sizes) == 1:
        try:
            times = planner_timing(timing, backends[0], sizes[0])
            source = f"{backends[0]} bench at N = {sizes[0]}"
        except ValueError:  # a bench of other backends or sizes (for the N figure): the episodes' times
            pass
    table = compare_planners(df, summary, times)
    cited = f"{source}, `{Path(timing).name}`" if times else source
    head = ("# Planning models against the faithful planner\n\np: two-sided Fisher exact test of a preset's "
            "successes against the same method's with `planner=task`; steps: mean ± std over successes; "
            f"ms per iteration: {cited}.\n\n")
    label = f"Time per MPPI iteration (ms), {source}" if times else None
    return {
        "planners": write_text(out / "planners.md", _per_task_markdown(head, table, format_planner_table)),
        "planners_csv": write_csv(table, out / "planners.csv"),
        "pareto": pareto_plot(pareto_summary(summary, table) if times else summary, out, x_label=label),
    }


def _per_task_markdown(head: str, table, format_table) -> str:
    """``head``, then a "## <task>" section holding ``format_table(table, task)`` per task (paper order)."""
    from .tables import TASK_ORDER, ordered

    return head + "\n\n".join(f"## {task}\n\n{format_table(table, task)}"
                               for task in ordered(table["task"], TASK_ORDER)) + "\n"


def _write_realtime(df, out: Path) -> dict[str, Path | list[Path]]:
    """realtime.md / realtime.csv (every method x machine x N cell, each machine's best N and the
    machines against one another) and a success-against-N figure per task."""
    from ..io import write_text
    from .plots import realtime_plot
    from .realtime import best_cells, compare_realtime, format_best_cells, format_realtime_table

    table = compare_realtime(df)
    head = ("# The closed loop pays for planning time\n\nmachine: whose latency the loop paid (its bench, or a fixed "
            "number of control steps); latency: control steps from a plan's start to its landing; p: two-sided Fisher "
            "exact test against the same method's best N on that machine (best: most successes, then fewest steps "
            "with failures at the cap).\n\n## Each machine's best N\n\np: against the best machine's best cell.\n\n"
            f"{format_best_cells(best_cells(table))}\n\n")
    return {
        "realtime": write_text(out / "realtime.md", _per_task_markdown(head, table, format_realtime_table)),
        "realtime_csv": write_csv(table, out / "realtime.csv"),
        "realtime_figure": realtime_plot(table, out),
    }


def _write_optimizers(df, summary, out: Path) -> dict[str, Path | list[Path]]:
    """optimizers.md / optimizers.csv (each optimizer against MPPI with the same sampler, the samplers'
    ranks, each task's best pair) and a sampler-ranking figure per task."""
    from ..io import write_text
    from .optimizers import best_pairs, compare_optimizers, format_best_pairs, format_optimizer_table
    from .plots import optimizer_ranking_plot

    table = compare_optimizers(df, summary)
    best = best_pairs(table)
    head = ("# Optimizers against MPPI with the same sampler\n\np: two-sided Fisher exact test of a cell's "
            "successes against the same sampler's under `optimizer=mppi`; rank: the sampler's place among the "
            "samplers under that optimizer (success, then steps to goal with failures at the cap); steps: mean ± std "
            "over successes; ms per iteration: the episodes' own mean (their machines and load).\n\n"
            f"## Best pair per task\n\n{format_best_pairs(best)}\n\n")
    return {
        "optimizers": write_text(out / "optimizers.md", _per_task_markdown(head, table, format_optimizer_table)),
        "optimizers_csv": write_csv(table, out / "optimizers.csv"),
        "best_pairs_csv": write_csv(best, out / "best_pairs.csv"),
        "optimizer_ranking": optimizer_ranking_plot(table, out),
    }


def _write_axes(df, out: Path, *, n_boot: int, seed: int, timing=None) -> dict[str, Path | list[Path]]:
    """Tables and plots of every swept axis found in the results, and of smoothness."""
    from ..io import write_text
    from .axes import (LABELLED_AXES, axis_plot, format_axis_table, format_smoothness_table, load_bench_timing, real_time_budget_ms,
                       smoothness_plot, smoothness_summary, summarize_axis, swept_axes)

    paths: dict[str, Path | list[Path]] = {}
    smooth = smoothness_summary(df, n_boot=n_boot, seed=seed)
    if len(smooth.columns) > 3:
        paths["smoothness_table"] = write_text(out / "smoothness.md", _per_task_markdown(
            "# Control smoothness (mean [95% bootstrap CI])\n\n", smooth, format_smoothness_table))
        paths["smoothness"] = smoothness_plot(smooth, out)
    axes = swept_axes(df)
    unlabelled = [a for a in axes if a not in LABELLED_AXES]
    for axis in axes:
        if axis in LABELLED_AXES and unlabelled:
            # against it each point would pool every value of the other axis; its values are
            # already separate methods (by their labels) in that axis's table and figure
            continue
        others = [a for a in unlabelled if a != axis]
        note = f"Each cell pools the episodes at every value of {', '.join(others)}, also swept here.\n\n" if others else ""
        summary = summarize_axis(df, axis, n_boot=n_boot, seed=seed)
        paths[f"{axis}_summary"] = write_csv(summary, out / f"summary_{axis}.csv")
        paths[f"{axis}_table"] = write_text(out / f"tables_{axis}.md", _per_task_markdown(
            f"# Against {axis}\n\n" + note, summary, lambda table, task: format_axis_table(table, axis, task)))
        bench = load_bench_timing(timing) if (timing is not None and axis == "N") else None
        paths[axis] = axis_plot(summary, axis, out, timing=bench, budget_ms=real_time_budget_ms(df))
    return paths


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mppi-report", description=__doc__.splitlines()[0])
    p.add_argument("sweep_dir", nargs="+",
                   help="directory holding run directories with results.json (any depth); several are pooled")
    p.add_argument("--out", default=None, help="output directory (default: SWEEP_DIR/report)")
    p.add_argument("--cap", type=int, default=None, help="step cap for failures (default: each row's max_steps)")
    p.add_argument("--n-boot", type=int, default=2000, help="bootstrap resamples for the CIs (default 2000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the bootstrap (default 0)")
    p.add_argument("--pool", action="append", default=[], metavar="COLUMN=V1,V2",
                   help="compare the methods' success pooled over these cells (repeatable), e.g. push_impulse=16,24,32")
    p.add_argument("--timing", default=None,
                   help="bench/bench_backends.py JSON: its one-controller times go on the N figure, and its "
                        "planner presets' times into planners.md and the Pareto figure")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point; returns (and exits with) 0, or 2 on a missing or empty sweep dir."""
    args = _parser().parse_args(argv)
    try:
        pools = [parse_pool(spec) for spec in args.pool]
        paths = write_report(args.sweep_dir, args.out, cap=args.cap, n_boot=args.n_boot, seed=args.seed, timing=args.timing,
                             pools=pools)
    except (FileNotFoundError, ValueError) as err:
        # A user error, not a bug: one line, no traceback.
        print(f"mppi-report: error: {err}", file=sys.stderr)
        sys.exit(2)
    print(Path(paths["tables"]).read_text())
    if "pooled" in paths:
        print(Path(paths["pooled"]).read_text())
    print(f"report written to {Path(paths['tables']).parent}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
