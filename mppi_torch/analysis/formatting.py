"""Statistics -> Markdown and CSV tables (an undefined value is '-' in Markdown, an empty CSV cell)."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .loading import TASK_ORDER, TASK_TITLES
from .statistics import ordered, sweep_settings

if TYPE_CHECKING:  # pandas is imported lazily so importing the package stays cheap
    import pandas as pd

MISSING = "-"


def _fmt(value: Any, digits: int) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return MISSING
    return f"{float(value):.{digits}f}"


def _fmt_pct(value: float) -> str:
    if math.isnan(value):
        return MISSING
    return f"{value:.0f}" if abs(value - round(value)) < 1e-9 else f"{value:.1f}"


def _pm(mean: float, std: float, digits: int) -> str:
    if math.isnan(mean):
        return MISSING
    return _fmt(mean, digits) if math.isnan(std) else f"{_fmt(mean, digits)} ± {_fmt(std, digits)}"


def _ci(low: float, high: float, fmt) -> str:
    return "" if math.isnan(low) or math.isnan(high) else f" [{fmt(low)}, {fmt(high)}]"


def format_table(summary: "pd.DataFrame", task: str, *, ci: bool = False, steps: str = "capped") -> str:
    """Markdown table for one task, laid out like the paper's Tables I-III.

    ``ci=True`` appends 95 % intervals in brackets, e.g. ``100 [57, 100]``. ``steps`` picks the
    steps statistic: ``"capped"`` (paper), ``"success"`` or ``"recorded"``. Undefined cells are ``-``.
    """
    if steps not in ("capped", "success", "recorded"):
        raise ValueError(f"steps must be 'capped', 'success' or 'recorded', got {steps!r}")
    rows = summary[summary["task"] == task]
    if rows.empty:
        raise ValueError(f"task {task!r} not in summary (tasks: {sorted(summary['task'].unique())})")
    lines = [
        "| Method | Success (%) | Steps to Goal | Time (ms) |",
        "| --- | ---: | ---: | ---: |",
    ]
    for r in rows.itertuples(index=False):
        success = _fmt_pct(r.success_pct)
        step_cell = _pm(getattr(r, f"steps_{steps}_mean"), getattr(r, f"steps_{steps}_std"), 1)
        time_cell = _pm(r.ms_mean, r.ms_std, 2)
        if ci:
            success += _ci(r.success_ci_low, r.success_ci_high, lambda v: f"{v:.0f}")
            if steps == "capped":
                step_cell += _ci(r.steps_capped_ci_low, r.steps_capped_ci_high, lambda v: _fmt(v, 1))
            time_cell += _ci(r.ms_ci_low, r.ms_ci_high, lambda v: _fmt(v, 2))
        lines.append(f"| {r.method} | {success} | {step_cell} | {time_cell} |")
    return "\n".join(lines) + "\n"


def timing_notes(settings: dict[str, str]) -> list[str]:
    """What a table's Time means when it is not one controller alone (settings: :func:`sweep_settings`)."""
    notes = []
    if "," in settings.get("backend", ""):
        notes.append("Pooled backends: each cell's episodes come from all of them, and its Time mixes their costs; "
                     "read Time in each backend's own report.")
    batch_sizes = [int(v) for v in settings.get("batch_size", "").split(", ") if v.isdigit()]
    if any(b > 1 for b in batch_sizes):
        notes.append("Batched run: its Time is one lockstep MPPI iteration of all the episodes of a job together "
                     "(batch_size of them), with other jobs sharing the device; one controller's latency is "
                     "measured by `bench/bench_backends.py`.")
    return notes


def version_notes(settings: dict[str, str]) -> list[str]:
    """A warning for each package whose version differs between the rows (settings: :func:`sweep_settings`)."""
    from ..versions import VERSION_COLUMNS

    return [f"Mixed {dist} versions ({settings[dist]}): the cells pool episodes of different releases."
            for dist in VERSION_COLUMNS.values() if "," in settings.get(dist, "")]


def format_tables(
    summary: "pd.DataFrame", *, settings: dict[str, str] | None = None, source: str | None = None, ci: bool = True
) -> str:
    """All tasks' tables as one Markdown document, each under a heading, with the sweep's settings."""
    parts = ["# MPPI sampling-strategy results", ""]
    if source is not None:
        parts.append(f"Sweep: `{source}`  ")
    if settings:
        parts.append(", ".join(f"{k} = {v}" for k, v in settings.items()))
    parts += [
        "",
        "Steps to Goal: mean ± std over all episodes, failures counted at the step cap; "
        "Time: mean ± pooled per-iteration std (ms per MPPI iteration; runs whose trace records `timing_warmup` "
        "leave out each process's first, graph-capturing iteration); "
        f"brackets: 95 % CIs (Wilson for success, bootstrap of the mean otherwise); "
        f"std with ddof={summary.attrs.get('ddof', 1)}; "
        "`-`: undefined.",
        "",
    ]
    for note in timing_notes(settings or {}) + version_notes(settings or {}):
        parts += [note, ""]
    for task in ordered(summary["task"], TASK_ORDER):
        n = summary.loc[summary["task"] == task, "n"]
        lo, hi = int(n.min()), int(n.max())
        count = f"{lo}" if lo == hi else f"{lo}-{hi}"
        plural = "" if hi == 1 else "s"
        parts += [f"## {TASK_TITLES.get(task, task)} (`{task}`, {count} episode{plural} per method)", ""]
        parts += [format_table(summary, task, ci=ci), ""]
    return "\n".join(parts)


def to_csv_text(df: "pd.DataFrame") -> str:
    """CSV text with undefined values as empty cells (never 'NaN')."""
    return df.to_csv(index=False, na_rep="", float_format="%.10g")


def write_csv(df: "pd.DataFrame", path: str | os.PathLike) -> Path:
    """Write ``df`` as CSV atomically (temp file, then rename); undefined values become empty cells."""
    from ..io import write_text

    return write_text(path, to_csv_text(df))
