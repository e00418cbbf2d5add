"""The study's other axes: a swept value (N, push impulse, friction, ...) and smoothness.

`summarize_axis` repeats the paper-style summary for each value of a swept column;
`smoothness_summary` aggregates the per-episode smoothness metrics with bootstrap CIs.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np

from ..bench_json import bench_points  # noqa: F401  (the reports' reader of bench JSON, re-exported)
from ..config import ModelConfig
from ..labels import without_qualifier
from .plots import _colours, _new_figure, _save, shown_method
from .tables import METHOD_ORDER, _group_rng, bootstrap_mean_ci, ordered, summarize

if TYPE_CHECKING:
    import pandas as pd

# swept columns a report looks for, with their axis labels
AXES = {
    "N": "samples N",
    "push_impulse": "push impulse (N s)",
    "friction_scale": "plant friction scale",
    "payload_mass": "payload (kg)",
    "action_delay_steps": "action delay (control steps)",
    "plant_cone": "plant friction cone",
    "plant_timestep": "plant timestep (s)",
    "contact_solref": "plant contact solref (timeconst/dampratio)",
    "noise_correlation": "noise correlation length (control steps)",
    "sigma_scale": "knot sigma scale",
}
# axes whose value the method's label also carries ("Normal (noise_correlation=13)", see
# mppi_torch.labels): against the axis, the points of one method are those of its label without it
LABELLED_AXES = ("noise_correlation", "sigma_scale")
SMOOTHNESS = {
    "action_rate": "action rate (rad/step)",
    "jerk_rms": "jerk RMS (rad/s^3)",
    "torque_rms": "torque RMS (N m)",
    "torque_peak": "torque peak (N m)",
    "foot_slip": "foot slip (m)",
}
def real_time_budget_ms(episodes: "pd.DataFrame") -> float | None:
    """One MPPI iteration per control step: the episodes' control period in ms, or None when they
    mix periods (no one budget line fits them). Rows without the column ran at 10 ms."""
    periods = episodes["control_period"].unique() if "control_period" in episodes.columns else [ModelConfig.timestep]
    return 1000.0 * float(periods[0]) if len(periods) == 1 else None


def without_axis_label(df: "pd.DataFrame", axis: str) -> "pd.DataFrame":
    """A copy whose method labels drop the axis's qualifier ("Normal (noise_correlation=13)" ->
    "Normal", "Normal (matched, noise_correlation=13)" -> "Normal (matched)"); other axes: df itself."""
    if axis not in LABELLED_AXES or "method" not in df.columns:
        return df
    out = df.copy()
    out["method"] = out["method"].astype(str).map(lambda label: without_qualifier(label, axis))
    return out


def swept_axes(df: "pd.DataFrame") -> list[str]:
    """The AXES columns that take more than one value within some (task, method).

    A value that differs only between tasks (each task's plant cone, say) is a setting, not a sweep.
    For LABELLED_AXES the method is its label without the axis's qualifier.
    """
    keys = [k for k in ("task", "method") if k in df.columns]
    return [a for a in AXES if a in df.columns
            and (without_axis_label(df, a).groupby(keys)[a].nunique(dropna=True) > 1).any()]


def summarize_axis(df: "pd.DataFrame", axis: str, **summary_kwargs) -> "pd.DataFrame":
    """`summarize` per value of `axis`; one row per (axis value, task, method), sorted by value."""
    import pandas as pd

    if axis not in df.columns:
        raise ValueError(f"column {axis!r} is not in the results; swept columns found: {swept_axes(df)}")
    df = without_axis_label(df, axis)
    parts = []
    for value in sorted(df[axis].dropna().unique()):
        part = summarize(df[df[axis] == value], **summary_kwargs)
        part.insert(0, axis, value)
        parts.append(part)
    return pd.concat(parts, ignore_index=True)


def smoothness_summary(df: "pd.DataFrame", *, n_boot: int = 2000, seed: int = 0) -> "pd.DataFrame":
    """Per (task, method): mean and 95 % bootstrap CI of each smoothness metric present."""
    import pandas as pd

    metrics = [m for m in SMOOTHNESS if m in df.columns]
    rows = []
    for task in ordered(df["task"], ()):
        dt = df[df["task"] == task]
        for method in ordered(dt["method"], METHOD_ORDER):
            g = dt[dt["method"] == method]
            rng = _group_rng(seed, task, method)
            row = {"task": task, "method": method, "n": len(g)}
            for m in metrics:
                values = pd.to_numeric(g[m], errors="coerce").to_numpy(dtype=float)
                values = values[np.isfinite(values)]
                row[f"{m}_mean"] = float(values.mean()) if values.size else math.nan
                row[f"{m}_ci_low"], row[f"{m}_ci_high"] = bootstrap_mean_ci(values, rng, n_boot)
            rows.append(row)
    return pd.DataFrame(rows)


def format_axis_table(axis_summary: "pd.DataFrame", axis: str, task: str) -> str:
    """Markdown: success % [CI], steps (capped) and ms per iteration per method and axis value."""
    rows = axis_summary[axis_summary["task"] == task]
    methods = ordered(rows["method"], METHOD_ORDER)
    lines = [f"| {AXES.get(axis, axis)} | " + " | ".join(methods) + " |", "| --- |" + " ---: |" * len(methods)]
    for value in sorted(rows[axis].unique()):
        cells = []
        for method in methods:
            r = rows[(rows[axis] == value) & (rows["method"] == method)]
            if r.empty:
                cells.append("-")
                continue
            r = r.iloc[0]
            cells.append(
                f"{r.success_pct:.0f}% [{r.success_ci_low:.0f}, {r.success_ci_high:.0f}]; "
                f"{r.steps_capped_mean:.0f} steps; {r.ms_mean:.1f} ms"
            )
        lines.append(f"| {value} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def format_smoothness_table(smooth: "pd.DataFrame", task: str) -> str:
    rows = smooth[smooth["task"] == task]
    metrics = [m for m in SMOOTHNESS if f"{m}_mean" in rows.columns]
    lines = ["| Method | n | " + " | ".join(SMOOTHNESS[m] for m in metrics) + " |", "| --- | ---: |" + " ---: |" * len(metrics)]
    for _, r in rows.iterrows():
        cells = [
            "-" if math.isnan(r[f"{m}_mean"]) else
            f"{r[f'{m}_mean']:.4g}" + ("" if math.isnan(r[f"{m}_ci_low"]) else f" [{r[f'{m}_ci_low']:.4g}, {r[f'{m}_ci_high']:.4g}]")
            for m in metrics
        ]
        lines.append(f"| {r.method} | {r.n} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def load_bench_timing(path: str | os.PathLike, backend: str = "warp", variant: str = "default") -> "pd.DataFrame":
    """Clean timings from a `bench/bench_backends.py` JSON: columns N, iteration_ms (one controller).

    Runs sharing a GPU (batched, or side by side on streams) time their iterations under
    contention; the bench times one controller alone, which is what a real-time budget is about.
    """
    import pandas as pd

    every = bench_points(path)
    points = [p for p in every if p.get("backend") == backend and p.get("variant") == variant]
    if not points:
        raise ValueError(f"{str(path)!r} has no {backend}/{variant} points; it has "
                         f"{sorted({(p.get('backend'), p.get('variant')) for p in every})}")
    return pd.DataFrame({"N": [p["N"] for p in points], "iteration_ms": [p["iteration_ms"] for p in points]}).sort_values("N")


def dodged(x: np.ndarray, values: np.ndarray, index: int, count: int, *, log: bool = False) -> np.ndarray:
    """x moved sideways for method number index of count, so equal success rates stay visible.

    On a linear axis all methods stay within a fifth of the gap between the two nearest of the
    task's values, so no point sits nearer another value than its own; on a log axis (N) each
    method is a fixed factor away.
    """
    dodge = index - (count - 1) / 2
    if log:
        return x * 2 ** (0.03 * dodge)
    distinct = np.unique(values)
    gap = np.diff(distinct).min() if len(distinct) > 1 else 1.0
    return x + 0.4 * gap / max(count - 1, 1) * dodge


def reference_methods(rows: "pd.DataFrame", axis: str) -> list[str]:
    """Methods of one task's rows that are also drawn as dashed levels across the figure.

    On a labelled axis (the noise correlation) a method measured at one value only, while the
    figure spans several, was not swept along it: CubicSpline-k4 beside Normal's correlation
    lengths is a level to compare against, which a lone point at 0 hides in the corner.
    """
    if axis not in LABELLED_AXES or rows[axis].nunique() < 2:
        return []
    counts = rows.groupby("method")[axis].nunique()
    return [m for m in ordered(rows["method"], METHOD_ORDER) if counts[m] == 1]


def axis_plot(axis_summary: "pd.DataFrame", axis: str, out_dir: str | os.PathLike, *,
              formats: Sequence[str] = ("png", "svg"), timing: "pd.DataFrame | None" = None,
              budget_ms: float | None = 1000.0 * ModelConfig.timestep) -> list[Path]:
    """Per task: success rate (with Wilson CIs) and steps to goal against the swept value.

    For axis N the second panel also carries ms per iteration (right axis, dashed: as the runs
    measured it) and the real-time budget (budget_ms, one iteration per control step; None: no
    line), so one figure shows the cheapest method that succeeds in real time. timing (N,
    iteration_ms; see load_bench_timing) adds the bench's clean one-controller time as a black
    line, over the sweep's range of N. On the noise correlation,
    methods run at one value only are also drawn as dashed levels (`reference_methods`).
    """
    out, paths = Path(out_dir), []
    colours = _colours(axis_summary)
    from pandas.api.types import is_numeric_dtype

    numeric = is_numeric_dtype(axis_summary[axis])
    for task in ordered(axis_summary["task"], ()):
        rows = axis_summary[axis_summary["task"] == task]
        fig, ax = _new_figure(7.0, 6.0)
        ax.remove()
        top, bottom = fig.subplots(2, 1, sharex=True)
        methods = ordered(rows["method"], METHOD_ORDER)
        levels = reference_methods(rows, axis)
        # a non-numeric axis is drawn at its categories' positions 0, 1, ...
        categories = sorted(rows[axis].unique())
        values = np.asarray(categories, dtype=float) if numeric else np.arange(len(categories), dtype=float)
        for i, method in enumerate(methods):
            r = rows[rows["method"] == method].sort_values(axis)
            x = r[axis].to_numpy(dtype=float) if numeric else np.searchsorted(categories, r[axis]).astype(float)
            x_top = dodged(x, values, i, len(methods), log=axis == "N")
            err = np.vstack([(r.success_pct - r.success_ci_low).clip(lower=0), (r.success_ci_high - r.success_pct).clip(lower=0)])
            top.errorbar(x_top, r.success_pct, yerr=err, marker="o", capsize=3, color=colours[method], label=shown_method(method))
            bottom.plot(x, r.steps_capped_mean, marker="o", color=colours[method], label=shown_method(method))
            if method in levels:
                top.axhline(r.success_pct.iloc[0], color=colours[method], linestyle="--", alpha=0.5)
                bottom.axhline(r.steps_capped_mean.iloc[0], color=colours[method], linestyle="--", alpha=0.5)
        if axis == "N":
            right = bottom.twinx()
            for method in ordered(rows["method"], METHOD_ORDER):
                r = rows[rows["method"] == method].sort_values(axis)
                right.plot(r[axis], r.ms_mean, linestyle="--", marker="x", color=colours[method], alpha=0.7)
            if timing is not None:
                # the bench often reaches N far beyond the sweep; past it the line only squeezes the sweep's points
                shown = timing[timing["N"].between(rows[axis].min(), rows[axis].max())]
                if len(shown):
                    right.plot(shown["N"], shown["iteration_ms"], color="black", marker="s", label="bench: one controller alone")
            if budget_ms is not None:
                right.axhline(budget_ms, color="red", linestyle=":",
                              label=f"{1000.0 / budget_ms:g} Hz budget ({budget_ms:g} ms)")
            right.set_ylabel("ms per MPPI iteration (dashed)")
            if right.get_legend_handles_labels()[0]:  # the budget or the bench line: neither may be drawn
                right.legend(loc="upper right", fontsize=7)
            for a in (top, bottom, right):
                a.set_xscale("log", base=2)
        if not numeric:
            bottom.set_xticks(values, categories)
        top.set_ylabel("success (%)")
        top.set_ylim(-5, 105)
        bottom.set_ylabel("steps to goal (failures at cap)")
        bottom.set_xlabel(AXES.get(axis, axis) + ("\n(dashed: the level of a method run at one value only)" if levels else ""))
        top.legend(fontsize=7, loc="lower right")
        top.set_title(f"{task}: success and steps against {AXES.get(axis, axis)}", wrap=True)
        paths += _save(fig, out, f"{task}_{axis}", formats)
    return paths


def smoothness_plot(smooth: "pd.DataFrame", out_dir: str | os.PathLike, *,
                    formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Per task: one bar panel per smoothness metric, methods side by side, 95 % CIs."""
    out, paths = Path(out_dir), []
    colours = _colours(smooth)
    metrics = [m for m in SMOOTHNESS if f"{m}_mean" in smooth.columns]
    for task in ordered(smooth["task"], ()):
        rows = smooth[smooth["task"] == task]
        fig, ax = _new_figure(3.0 * len(metrics), 3.5)
        ax.remove()
        axes = np.atleast_1d(fig.subplots(1, len(metrics)))
        methods = ordered(rows["method"], METHOD_ORDER)
        for a, m in zip(axes, metrics):
            r = rows.set_index("method").loc[methods]
            mean = r[f"{m}_mean"].to_numpy(dtype=float)
            err = np.vstack([np.nan_to_num(mean - r[f"{m}_ci_low"].to_numpy(dtype=float)).clip(0),
                             np.nan_to_num(r[f"{m}_ci_high"].to_numpy(dtype=float) - mean).clip(0)])
            a.bar(np.arange(len(methods)), np.nan_to_num(mean), yerr=err, capsize=3, color=[colours[x] for x in methods])
            a.set_xticks(np.arange(len(methods)), [shown_method(x) for x in methods], rotation=45, ha="right", fontsize=7)
            a.set_title(SMOOTHNESS[m], fontsize=9)
        fig.suptitle(f"{task}: control smoothness")
        paths += _save(fig, out, f"{task}_smoothness", formats)
    return paths
