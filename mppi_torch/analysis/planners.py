"""Planning models compared: each planner preset against the faithful planner, per task and method.

A result row's ``planner`` column names its preset (``conf/planner/``); ``task`` is the task's own,
faithful planning model. :func:`compare_planners` puts every (task, method, preset) cell beside the
same method's faithful cell: success with its Wilson 95 % interval and the two-sided Fisher exact p
of the 2x2 table against the faithful cell, steps to goal, action rate and ms per iteration.

Episodes time their iterations on whatever machine ran them, often several episodes side by side;
a `bench/bench_backends.py --planners ...` JSON times each preset alone on one machine. Given one
(``timing``), the table's ``bench_ms`` column and the Pareto figure's x axis are that clean time of
the task's preset at the sweep's N; without one they are the episodes' own mean.
"""

from __future__ import annotations

import math
import os
from typing import TYPE_CHECKING

from ..labels import without_qualifier
from .axes import bench_points
from .compare import cells_against_baseline, format_p

if TYPE_CHECKING:
    import pandas as pd

FAITHFUL = "task"  # the preset that keeps the task's own planning model

PLANNER_COLUMNS: tuple[str, ...] = (
    "task", "method", "planner", "label", "successes", "n", "success_pct", "success_ci_low", "success_ci_high",
    "p_vs_faithful", "steps_success_mean", "steps_success_std", "steps_capped_mean", "action_rate_mean",
    "ms_mean", "bench_ms",
)


def base_method(label: str) -> str:
    """The method a row's label names, without what a planner preset adds to it.

    The preset is the ``planner=`` qualifier. A preset that changes the timestep also sets the
    horizon (0.4 s at 20 ms is H = 20), and a table whose rows differ in H shows it as an ``H=``
    qualifier on every row, so that one goes too; rows that differ in H for any other reason then
    fall into one cell, which `compare_planners` refuses.
    ``"CubicSpline-k4 (planner=dt20, H=20)"`` -> ``"CubicSpline-k4"``.
    """
    return without_qualifier(without_qualifier(label, "planner"), "H")


def planner_timing(path: str | os.PathLike, backend: str, n: int) -> dict[tuple[str, str], float]:
    """{(task, planner preset): iteration ms} of a bench_backends JSON's ``backend`` points at N = n
    (default variant). A point without a ``planner`` key timed the task's own planning model."""
    times = {
        (p["task"], p.get("planner", FAITHFUL)): float(p["iteration_ms"])
        for p in bench_points(path)
        if p.get("backend") == backend and p.get("variant") == "default" and int(p.get("N", -1)) == n
    }
    if not times:
        raise ValueError(f"{str(path)!r} has no {backend} points at N={n}; run bench/bench_backends.py "
                         f"--backends {backend} --samples {n} --planners ...")
    return times


def compare_planners(df: "pd.DataFrame", summary: "pd.DataFrame",
                     timing: dict[tuple[str, str], float] | None = None) -> "pd.DataFrame":
    """One row per (task, method, planner preset) with PLANNER_COLUMNS (percentages in 0-100).

    df: the episodes (`load_runs`); summary: `summarize(df)` (its rows give steps, action rate and
    ms per label). ``p_vs_faithful`` is NaN on the faithful rows and where the method has no
    faithful episodes in df. timing: see `planner_timing`; ``bench_ms`` is NaN without it.
    """
    import pandas as pd

    if "planner" not in df.columns:
        raise ValueError("the results have no 'planner' column: they compare no planning models")
    rows = cells_against_baseline(df, summary, "planner", FAITHFUL, base_method)
    for row in rows:
        row["p_vs_faithful"] = row.pop("p_vs_baseline")
        row["bench_ms"] = (timing or {}).get((row["task"], row["planner"]), math.nan)
    return pd.DataFrame(rows, columns=list(PLANNER_COLUMNS))


def format_planner_table(table: "pd.DataFrame", task: str) -> str:
    """Markdown table of `compare_planners` for one task: a method's presets under its faithful row."""
    rows = table[table["task"] == task]
    timed = rows["bench_ms"].notna().any()
    ms_head = "ms / iteration (bench)" if timed else "ms / iteration (episodes)"
    lines = [f"| Method | Planner | successes | success [95% Wilson CI] | p vs faithful | steps to goal (successes) "
             f"| action rate | {ms_head} |", "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in rows.itertuples():
        steps = "-" if math.isnan(r.steps_success_mean) else (
            f"{r.steps_success_mean:.0f}" + ("" if math.isnan(r.steps_success_std) else f" ± {r.steps_success_std:.0f}"))
        ms = r.bench_ms if timed else r.ms_mean
        lines.append(f"| {r.method} | {r.planner} | {r.successes}/{r.n} | {r.success_pct:.0f}% "
                     f"[{r.success_ci_low:.0f}, {r.success_ci_high:.0f}] | {format_p(r.p_vs_faithful)} | {steps} | "
                     f"{r.action_rate_mean:.4f} | {'-' if math.isnan(ms) else f'{ms:.2f}'} |")
    return "\n".join(lines)


def pareto_summary(summary: "pd.DataFrame", table: "pd.DataFrame") -> "pd.DataFrame":
    """The rows of ``summary`` whose label the table has a bench time for, with ``ms_mean`` replaced
    by that time, so the Pareto figure places every preset at its clean cost. A label the bench did
    not time is left out: its episodes' own ms would sit on the bench's axis at another scale."""
    bench = {(r.task, r.label): r.bench_ms for r in table.itertuples() if not math.isnan(r.bench_ms)}
    out = summary[[key in bench for key in zip(summary["task"], summary["method"])]].copy()
    out["ms_mean"] = [bench[key] for key in zip(out["task"], out["method"])]
    return out
