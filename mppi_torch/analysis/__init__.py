"""Analysis of mppi-run sweeps: tidy episode tables, paper-style summaries, plots and a report.

Importing this package has no side effects: matplotlib is imported only when a plot is drawn, and
pandas only when a table is built.
"""

from .compare import compare_success, fisher_exact_p, format_comparison
from .plots import radar_plot, steps_bar, success_bar, tradeoff_plot, write_plots
from .report import write_report
from .tables import (
    METHOD_ORDER,
    TASK_ORDER,
    bootstrap_mean_ci,
    format_table,
    format_tables,
    label_setting_variants,
    load_runs,
    pooled_iteration_std,
    summarize,
    sweep_settings,
    wilson_interval,
    write_csv,
)

__all__ = [
    "METHOD_ORDER",
    "TASK_ORDER",
    "bootstrap_mean_ci",
    "compare_success",
    "fisher_exact_p",
    "format_comparison",
    "format_table",
    "format_tables",
    "label_setting_variants",
    "load_runs",
    "pooled_iteration_std",
    "radar_plot",
    "steps_bar",
    "success_bar",
    "summarize",
    "sweep_settings",
    "tradeoff_plot",
    "wilson_interval",
    "write_csv",
    "write_plots",
    "write_report",
]
