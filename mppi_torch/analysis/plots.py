"""Per-task figures of a summary (from :func:`mppi_torch.analysis.tables.summarize`), as PNG and SVG.

Every function takes the summary DataFrame and an output directory, draws one figure per task
(or only ``task``), and returns the paths it wrote. Figures are built on matplotlib's object API
with an Agg canvas, so no global backend is switched and nothing is imported until a plot is drawn;
files are written atomically. Undefined values (NaN) are drawn as nothing: no bar, no error bar.
"""

from __future__ import annotations

import functools
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Sequence

import numpy as np

from .tables import METHOD_ORDER, TASK_ORDER, ordered

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

FORMATS: tuple[str, ...] = ("png", "svg")


def _new_figure(width: float, height: float, **subplot_kw: Any) -> tuple["Figure", Any]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=150, layout="constrained")
    FigureCanvasAgg(fig)  # Agg rendering for this figure only; the user's pyplot backend is untouched
    ax = fig.add_subplot(1, 1, 1, **subplot_kw)
    return fig, ax


def _save(fig: "Figure", out_dir: Path, stem: str, formats: Sequence[str]) -> list[Path]:
    from ..io import atomic_write

    import matplotlib

    def save(tmp, fmt):
        # No date and a fixed id salt: the same results give byte-identical SVG and PDF files, so a
        # regenerated report only shows in a diff where a number changed.
        with matplotlib.rc_context({"svg.hashsalt": stem}):
            fig.savefig(tmp, format=fmt, metadata={"Date": None} if fmt in ("svg", "pdf") else None)

    return [atomic_write(out_dir / f"{stem}.{fmt}", lambda tmp, fmt=fmt: save(tmp, fmt)) for fmt in formats]


def _colours(summary: "pd.DataFrame") -> dict[str, Any]:
    """One colour per method, the same in every figure of a summary."""
    from matplotlib import colormaps

    cmap = colormaps["tab10"]
    return {m: cmap(i % 10) for i, m in enumerate(ordered(summary["method"], METHOD_ORDER))}


def shown_method(method: str) -> str:
    """A method name as a plot label: a variant's overrides (`Name [a=1,b=[2,3]]`) one per line.

    On one line such names grow wider than the axes they label, and constrained layout gives up.
    """
    name, bracket, variant = method.partition(" [")
    if not bracket:
        return method
    parts, depth, start = [], 0, 0
    for i, char in enumerate(variant[:-1]):  # the last char closes the variant
        depth += {"[": 1, "]": -1}.get(char, 0)
        if char == "," and depth == 0:  # a comma between overrides, not inside a list value
            parts.append(variant[start:i])
            start = i + 1
    parts.append(variant[start:-1])
    return name + "\n[" + ",\n".join(parts) + "]"


def _nan0(x: float) -> float:
    return 0.0 if x is None or math.isnan(x) else float(x)


def _label_points(ax: Any, points: Sequence[tuple[float, float]], texts: Sequence[str], colours: Sequence[Any],
                  fontsize: float) -> None:
    """Label each (x, y) data point beside it, the labels apart from each other and inside the axes.

    Each label tries the point's right, then its left, at the point's height, then one label height
    up or down, two, ... and takes the first place that overlaps no marker and no label placed before
    it and stays in the axes (else its first place); a label moved off its point gets a thin leader
    line. The
    labels are placed after the constrained layout and take no part in it, so long ones cannot
    squeeze the axes.
    """
    fig = ax.figure
    fig.draw_without_rendering()  # fixes the axes' place: the labels are measured where they will be drawn
    renderer = fig.canvas.get_renderer()
    frame = ax.get_window_extent(renderer)
    px_per_pt = fig.dpi / 72.0
    gap = 5.0  # points between a point and its label
    from matplotlib.transforms import Bbox

    marker = 4.0 * px_per_pt  # half a marker's width
    placed: list[Any] = [Bbox.from_extents(x - marker, y - marker, x + marker, y + marker)
                         for x, y in ax.transData.transform(np.asarray(points, dtype=float).reshape(-1, 2))]
    for i in sorted(range(len(points)), key=lambda i: (points[i][1], points[i][0])):  # bottom-up
        probe = ax.annotate(texts[i], points[i], textcoords="offset points", xytext=(gap, gap), fontsize=fontsize)
        box = probe.get_window_extent(renderer)
        probe.remove()
        step = box.height / px_per_pt + 1.0
        sides = ((gap, "left"), (-gap, "right"))
        places = [(dx, gap + k * step, ha) for k in _outwards(4 * len(points) + 2) for dx, ha in sides]

        def box_at(dx: float, dy: float, ha: str):
            shift_x = (dx - gap) * px_per_pt - (box.width + 2 * gap * px_per_pt if ha == "right" else 0.0)
            return box.translated(shift_x, (dy - gap) * px_per_pt)

        def free(place) -> bool:
            b = box_at(*place)
            inside = frame.x0 <= b.x0 and b.x1 <= frame.x1 and frame.y0 <= b.y0 and b.y1 <= frame.y1
            return inside and not any(b.overlaps(other) for other in placed)

        dx, dy, ha = next((place for place in places if free(place)), places[0])
        placed.append(box_at(dx, dy, ha))
        moved = abs(dy - gap) > 1e-9
        label = ax.annotate(texts[i], points[i], textcoords="offset points", xytext=(dx, dy), ha=ha, fontsize=fontsize,
                            color=colours[i], annotation_clip=False,
                            arrowprops=dict(arrowstyle="-", color=colours[i], lw=0.5, alpha=0.6, shrinkA=0, shrinkB=3)
                            if moved else None)
        label.set_in_layout(False)


def _outwards(count: int) -> list[int]:
    """0, 1, -1, 2, -2, ...: label heights away from a point, nearest first (count of them)."""
    return [0] + [k * sign for k in range(1, count) for sign in (1, -1)]


def _ci_err(mean: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Asymmetric error-bar lengths from CI bounds; undefined bounds give zero-length bars."""
    lower = np.nan_to_num(mean - low, nan=0.0).clip(min=0.0)
    upper = np.nan_to_num(high - mean, nan=0.0).clip(min=0.0)
    return np.vstack([lower, upper])


def _per_task(
    draw: Callable[["pd.DataFrame", str, dict[str, Any]], "Figure"], name: str,
    summary: "pd.DataFrame", out_dir: str | os.PathLike, task: str | None, formats: Sequence[str],
) -> list[Path]:
    out = Path(out_dir)
    colours = _colours(summary)
    tasks = [task] if task is not None else ordered(summary["task"], TASK_ORDER)
    paths: list[Path] = []
    for t in tasks:
        rows = summary[summary["task"] == t]
        if rows.empty:
            raise ValueError(f"task {t!r} not in summary")
        paths += _save(draw(rows, t, colours), out, f"{t}_{name}", formats)
    return paths


def _draw_radar(rows: "pd.DataFrame", task: str, colours: dict[str, Any]) -> "Figure":
    # Normalise so the best method scores 1 on each axis (the paper's radar convention).
    steps = rows["steps_capped_mean"].to_numpy(dtype=float)
    ms = rows["ms_mean"].to_numpy(dtype=float)
    speed = np.nan_to_num(np.nanmin(steps) / steps if np.isfinite(steps).any() else steps * np.nan, nan=0.0)
    efficiency = np.nan_to_num(np.nanmin(ms) / ms if np.isfinite(ms).any() else ms * np.nan, nan=0.0)
    success = np.nan_to_num(rows["success_pct"].to_numpy(dtype=float) / 100.0, nan=0.0)
    labels = ["Speed\n(min steps / steps)", "Efficiency\n(min ms / ms)", "Success rate"]
    angles = np.linspace(0.0, 2.0 * np.pi, len(labels), endpoint=False)
    closed = np.append(angles, angles[0])

    names = [shown_method(m) for m in rows["method"]]
    widest = max((len(line) for name in names for line in name.splitlines()), default=0)
    ncol = 3 if widest <= 24 else 2 if widest <= 36 else 1  # long method names in fewer legend columns
    legend_lines = sum(max(len(name.splitlines()) for name in names[i:i + ncol]) for i in range(0, len(names), ncol))
    # the legend sits below the radar: the figure grows with it, so the radar keeps its size
    fig, ax = _new_figure(6.0, 6.0 + 0.2 * legend_lines, projection="polar")
    for i, method in enumerate(rows["method"]):
        values = np.array([speed[i], efficiency[i], success[i]])
        ax.plot(closed, np.append(values, values[0]), color=colours[method], linewidth=2, label=names[i])
        ax.fill(closed, np.append(values, values[0]), color=colours[method], alpha=0.12)
    ax.set_xticks(angles, labels, fontsize=10)
    ax.tick_params(axis="x", pad=14)  # keep axis names clear of the outer ring
    ax.get_xticklabels()[0].set_horizontalalignment("left")  # the 0° label grows outwards, not over the ring
    ax.set_rlabel_position(60)  # radial ticks between two axes, not on one
    ax.set_ylim(0.0, 1.05)
    ax.set_yticks([0.25, 0.5, 0.75, 1.0], ["0.25", "0.5", "0.75", "1"], fontsize=8)
    ax.set_title(f"{task}: normalised performance", fontsize=12, pad=18)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=ncol, fontsize=9, frameon=False)
    return fig


def _draw_tradeoff(rows: "pd.DataFrame", task: str, colours: dict[str, Any]) -> "Figure":
    fig, ax = _new_figure(7.0, 5.0)
    shown = [r for r in rows.itertuples(index=False) if not (math.isnan(r.ms_mean) or math.isnan(r.steps_capped_mean))]
    for r in shown:
        ax.errorbar(
            r.ms_mean, r.steps_capped_mean, xerr=_nan0(r.ms_std), yerr=_nan0(r.steps_capped_std),
            fmt="o", color=colours[r.method], capsize=4, markersize=8,
        )
    ax.set_xlabel("Time per MPPI iteration (ms), mean ± per-iteration std")
    ax.set_ylabel("Steps to goal (failures at cap), mean ± std")
    ax.set_title(f"{task}: computation vs convergence", fontsize=12)
    ax.grid(True, alpha=0.3)
    # each point is labelled in its colour (no legend: it would repeat the labels over the points)
    _label_points(ax, [(r.ms_mean, r.steps_capped_mean) for r in shown],
                  [f"{shown_method(r.method)} ({r.success_pct:.0f}%)" for r in shown], [colours[r.method] for r in shown], 8)
    return fig


def _draw_pareto(rows: "pd.DataFrame", task: str, colours: dict[str, Any], *, x_label: str) -> "Figure":
    fig, ax = _new_figure(7.0, 5.0)
    shown = [r for r in rows.itertuples(index=False) if not (math.isnan(r.ms_mean) or math.isnan(r.success_pct))]
    for r in shown:
        yerr = _ci_err(np.array([r.success_pct]), np.array([r.success_ci_low]), np.array([r.success_ci_high]))
        ax.errorbar(r.ms_mean, r.success_pct, yerr=yerr, fmt="o", color=colours[r.method], capsize=4, markersize=7)
    ax.set_xlabel(x_label)
    ax.set_ylabel("Success rate (%), 95% Wilson CI")
    ax.set_ylim(-5.0, 105.0)
    ax.set_title(f"{task}: success against computation", fontsize=12)
    ax.grid(True, alpha=0.3)
    _label_points(ax, [(r.ms_mean, r.success_pct) for r in shown], [shown_method(r.method) for r in shown],
                  [colours[r.method] for r in shown], 7)
    return fig


def _bar(rows: "pd.DataFrame", colours: dict[str, Any], mean_col: str, low_col: str, high_col: str,
         ylabel: str, title: str) -> "Figure":
    methods = list(rows["method"])
    mean = rows[mean_col].to_numpy(dtype=float)
    err = _ci_err(mean, rows[low_col].to_numpy(dtype=float), rows[high_col].to_numpy(dtype=float))
    fig, ax = _new_figure(max(5.0, 1.3 * len(methods) + 2.0), 4.5)
    x = np.arange(len(methods))
    ax.bar(x, np.nan_to_num(mean, nan=0.0), yerr=err, capsize=5, color=[colours[m] for m in methods])
    ax.set_xticks(x, [shown_method(m) for m in methods], rotation=20, ha="right", fontsize=9)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=12)
    ax.grid(True, axis="y", alpha=0.3)
    return fig


def _draw_steps_bar(rows: "pd.DataFrame", task: str, colours: dict[str, Any]) -> "Figure":
    return _bar(rows, colours, "steps_capped_mean", "steps_capped_ci_low", "steps_capped_ci_high",
                "Steps to goal (failures at cap)", f"{task}: steps to goal, 95% bootstrap CI")


def _draw_success_bar(rows: "pd.DataFrame", task: str, colours: dict[str, Any]) -> "Figure":
    fig = _bar(rows, colours, "success_pct", "success_ci_low", "success_ci_high",
               "Success rate (%)", f"{task}: success rate, 95% Wilson CI")
    fig.axes[0].set_ylim(0.0, 105.0)
    return fig


def radar_plot(summary: "pd.DataFrame", out_dir: str | os.PathLike, *, task: str | None = None,
               formats: Sequence[str] = FORMATS) -> list[Path]:
    """Radar of speed (min steps / steps), efficiency (min ms / ms) and success rate; one polygon per method."""
    return _per_task(_draw_radar, "radar", summary, out_dir, task, formats)


def tradeoff_plot(summary: "pd.DataFrame", out_dir: str | os.PathLike, *, task: str | None = None,
                  formats: Sequence[str] = FORMATS) -> list[Path]:
    """ms per iteration vs steps to goal, with std error bars and a labelled point per method."""
    return _per_task(_draw_tradeoff, "tradeoff", summary, out_dir, task, formats)


def pareto_plot(summary: "pd.DataFrame", out_dir: str | os.PathLike, *, task: str | None = None,
                formats: Sequence[str] = FORMATS, x_label: str | None = None) -> list[Path]:
    """Success rate (Wilson CI) against ms per iteration (``ms_mean``), a labelled point per method:
    the cost-quality front of methods and planning models. x_label: where ``ms_mean`` comes from,
    if not the episodes' own mean (see `analysis.planners.pareto_summary`)."""
    draw = functools.partial(_draw_pareto, x_label=x_label or "Time per MPPI iteration (ms), mean over episodes")
    return _per_task(draw, "pareto", summary, out_dir, task, formats)


def steps_bar(summary: "pd.DataFrame", out_dir: str | os.PathLike, *, task: str | None = None,
              formats: Sequence[str] = FORMATS) -> list[Path]:
    """Bars of capped steps to goal per method with bootstrap 95% CI error bars."""
    return _per_task(_draw_steps_bar, "steps", summary, out_dir, task, formats)


def success_bar(summary: "pd.DataFrame", out_dir: str | os.PathLike, *, task: str | None = None,
                formats: Sequence[str] = FORMATS) -> list[Path]:
    """Bars of success rate per method with Wilson 95% CI error bars."""
    return _per_task(_draw_success_bar, "success", summary, out_dir, task, formats)


def write_plots(summary: "pd.DataFrame", out_dir: str | os.PathLike,
                formats: Sequence[str] = FORMATS) -> dict[str, list[Path]]:
    """All four figure kinds for every task; keys: 'radar', 'tradeoff', 'steps', 'success'."""
    return {
        "radar": radar_plot(summary, out_dir, formats=formats),
        "tradeoff": tradeoff_plot(summary, out_dir, formats=formats),
        "steps": steps_bar(summary, out_dir, formats=formats),
        "success": success_bar(summary, out_dir, formats=formats),
    }


def _draw_optimizer_ranking(rows: "pd.DataFrame", task: str, colours: dict[str, Any]) -> "Figure":
    """Success (Wilson CI) of each sampler, one marker series per optimizer, samplers in the paper's order."""
    from matplotlib import colormaps

    samplers = ordered(rows["method"], METHOD_ORDER)
    optimizers = list(dict.fromkeys(rows["optimizer"]))
    cmap = colormaps["tab10"]
    fig, ax = _new_figure(max(6.0, 1.1 * len(samplers) + 2.0), 3.8)
    width = 0.8 / max(1, len(optimizers))
    for i, optimizer in enumerate(optimizers):
        cells = rows[rows["optimizer"] == optimizer].set_index("method").reindex(samplers)
        x = np.arange(len(samplers)) - 0.4 + width * (i + 0.5)
        mean = cells["success_pct"].to_numpy(dtype=float)
        err = _ci_err(mean, cells["success_ci_low"].to_numpy(dtype=float), cells["success_ci_high"].to_numpy(dtype=float))
        ax.errorbar(x, mean, yerr=err, fmt="o", ms=5, capsize=2, color=cmap(i % 10), label=optimizer)
    ax.set_xticks(np.arange(len(samplers)), [shown_method(s) for s in samplers], rotation=20, ha="right")
    ax.set_ylim(-5.0, 105.0)
    ax.set_ylabel("Success rate (%)")
    ax.set_title(f"{task}: sampler ranking per optimizer, 95% Wilson CI")
    ax.legend(title="optimizer", fontsize=7, title_fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def optimizer_ranking_plot(table: "pd.DataFrame", out_dir: str | os.PathLike, *, task: str | None = None,
                           formats: Sequence[str] = FORMATS) -> list[Path]:
    """Per task, every sampler's success under every optimizer (`analysis.optimizers.compare_optimizers`'s
    table): whether the samplers keep their order from one update rule to the next."""
    return _per_task(_draw_optimizer_ranking, "optimizers", table, out_dir, task, formats)


def _draw_realtime(rows: "pd.DataFrame", task: str, colours: dict[str, Any]) -> "Figure":
    """Success (Wilson CI) against N, one panel per method and one line per machine, each point
    marked with its latency in control steps."""
    from matplotlib import colormaps

    methods = ordered(rows["method"], METHOD_ORDER)
    machines = sorted(set(rows["machine"]))
    cmap = colormaps["tab10"]
    ncols = min(2, len(methods))
    nrows = math.ceil(len(methods) / ncols)
    fig, ax = _new_figure(5.0 * ncols + 1.4, 3.0 * nrows + 0.6)
    fig.delaxes(ax)
    axes = fig.subplots(nrows, ncols, sharex=True, sharey=True, squeeze=False).ravel()
    for ax in axes[len(methods):]:
        ax.set_visible(False)
    for ax, method in zip(axes, methods):
        for i, machine in enumerate(machines):
            cells = rows[(rows["method"] == method) & (rows["machine"] == machine)].sort_values("N")
            if cells.empty:
                continue
            mean = cells["success_pct"].to_numpy(dtype=float)
            err = _ci_err(mean, cells["success_ci_low"].to_numpy(dtype=float), cells["success_ci_high"].to_numpy(dtype=float))
            # machines a little apart in x, so their intervals do not hide one another
            x = cells["N"].to_numpy(dtype=float) * 2.0 ** (0.08 * (i - (len(machines) - 1) / 2))
            ax.errorbar(x, mean, yerr=err, fmt="o-", ms=4, capsize=2, color=cmap(i % 10), label=machine)
            for xi, yi, steps in zip(x, mean, cells["latency_steps"]):
                ax.annotate(f"L{steps:g}", (xi, yi), textcoords="offset points", xytext=(4, 3 + 7 * i), fontsize=6,
                            color=cmap(i % 10))
        ax.set_xscale("log", base=2)
        ax.set_ylim(-5.0, 110.0)
        ax.set_title(shown_method(method), fontsize=8)
    for ax in axes[:len(methods)]:
        ax.set_xlabel("samples N")
        ax.set_ylabel("Success rate (%)")
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=cmap(i % 10), marker="o", ms=4, label=machine) for i, machine in enumerate(machines)]
    axes[ncols - 1].legend(handles=handles, title="latency of", fontsize=7, title_fontsize=7, loc="upper left",
                           bbox_to_anchor=(1.01, 1.0))
    fig.suptitle(f"{task}: success against N once the loop pays for planning (95% Wilson CI; L: latency in steps)",
                 fontsize=9)
    return fig


def realtime_plot(table: "pd.DataFrame", out_dir: str | os.PathLike, *, task: str | None = None,
                  formats: Sequence[str] = FORMATS) -> list[Path]:
    """Per task, each method's success against N under each machine's latency
    (`analysis.realtime.compare_realtime`'s table)."""
    return _per_task(_draw_realtime, "realtime", table, out_dir, task, formats)
