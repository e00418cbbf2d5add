"""The paper's Tables I-III, and our summary put beside them.

The reference rows are copied from ``sampling-strategy-mppi-legged.tex`` (Tables I-III: 5 trials
per method, N = 30, H = 40, a cap of 4000 steps). The paper's steps are compared with our
``steps_capped_*`` (failures at the cap) on stairs and big box, and with ``steps_recorded_*`` on
walking, where the paper's numbers only fit failures counted at the step they ended (see the
conventions in :mod:`mppi_torch.analysis.tables`). Its "Time (ms)" is the controller's time per
step on the authors' machine, so only the ordering of methods is comparable with ours.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

from .tables import METHOD_ORDER, TASK_ORDER, TASK_TITLES, _ci, _fmt, _fmt_pct, _pm, ordered

if TYPE_CHECKING:
    import pandas as pd

# (task, method, success %, steps mean, steps std, ms mean, ms std)
PAPER_TABLES: tuple[tuple[str, str, float, float, float, float, float], ...] = (
    ("walk_straight", "Normal", 60, 1358.0, 571.8, 40.05, 13.23),
    ("walk_straight", "CubicSpline-k4", 100, 444.0, 30.2, 40.07, 8.70),
    ("walk_straight", "CubicSpline-k8", 80, 687.0, 661.0, 40.52, 11.21),
    ("walk_straight", "Bezier-cp4", 100, 1264.0, 163.8, 46.19, 13.54),
    ("walk_straight", "LinearInterp-w10", 100, 1125.4, 174.7, 21.14, 4.17),
    ("stairs", "Normal", 0, 4000.0, 0.0, 25.08, 5.79),
    ("stairs", "CubicSpline-k4", 100, 1010.6, 232.8, 29.34, 6.89),
    ("stairs", "CubicSpline-k8", 100, 1031.6, 332.4, 30.87, 11.61),
    ("stairs", "Bezier-cp4", 0, 4000.0, 0.0, 42.11, 11.94),
    ("stairs", "LinearInterp-w10", 60, 2817.2, 1032.3, 27.04, 8.52),
    ("big_box", "Normal", 0, 4000.0, 0.0, 33.36, 8.79),
    ("big_box", "CubicSpline-k4", 100, 955.4, 739.8, 23.25, 5.01),
    ("big_box", "CubicSpline-k8", 80, 1332.4, 1379.3, 21.43, 3.89),
    ("big_box", "Bezier-cp4", 40, 2932.8, 1323.5, 24.40, 4.39),
    ("big_box", "LinearInterp-w10", 60, 2239.4, 1461.0, 22.47, 4.58),
)
PAPER_TABLE_NUMBER = {"walk_straight": "I", "stairs": "II", "big_box": "III"}
# Which of our step conventions the paper's column matches, per task (module docstring).
PAPER_STEPS_CONVENTION = {"walk_straight": "recorded", "stairs": "capped", "big_box": "capped"}


def paper_tables() -> "pd.DataFrame":
    """The paper's rows: task, method, success_pct, steps_mean, steps_std, ms_mean, ms_std."""
    import pandas as pd

    return pd.DataFrame(PAPER_TABLES, columns=["task", "method", "success_pct", "steps_mean", "steps_std", "ms_mean", "ms_std"])


def format_paper_comparison(summary: "pd.DataFrame", notes: Sequence[str] = ()) -> str:
    """Markdown: per task of ``summary`` that the paper has, the paper's row beside ours.

    summary: the output of :func:`~mppi_torch.analysis.summarize` (computed with ddof=0 matches
    the paper's std; ddof=1 is the library default). notes: paragraphs printed under the title
    (e.g. :func:`~mppi_torch.analysis.tables.timing_notes`). Raises ValueError when the summary
    shares no (task, method) with the paper.
    """
    paper = paper_tables()
    shared = summary.merge(paper[["task", "method"]], on=["task", "method"])
    if shared.empty:
        raise ValueError(
            f"the summary has no task/method of the paper's tables; tasks {sorted(set(summary['task']))}, "
            f"methods {sorted(set(summary['method']))}; the paper's: tasks {list(TASK_ORDER)}, methods {list(METHOD_ORDER)}"
        )
    sections = []
    for task in ordered(shared["task"], TASK_ORDER):
        conv = PAPER_STEPS_CONVENTION[task]
        lines = [
            f"## Table {PAPER_TABLE_NUMBER[task]}: {TASK_TITLES[task]} (`{task}`)",
            "",
            f"Steps: ours with failures counted {'at the step they ended' if conv == 'recorded' else 'at the cap'}, as the paper's column fits.",
            "",
            "| Method | Success % paper | Success % ours [95% CI] | Steps paper | Steps ours [95% CI] | ms paper | ms ours |",
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
        ]
        ours = summary[summary["task"] == task].set_index("method")
        theirs = paper[paper["task"] == task].set_index("method")
        for method in ordered(set(ours.index) & set(theirs.index), METHOD_ORDER):
            o, p = ours.loc[method], theirs.loc[method]
            success = f"{_fmt_pct(o['success_pct'])}{_ci(o['success_ci_low'], o['success_ci_high'], lambda v: f'{v:.0f}')} (n={int(o['n'])})"
            steps = _pm(o[f"steps_{conv}_mean"], o[f"steps_{conv}_std"], 1)
            if conv == "capped":
                steps += _ci(o["steps_capped_ci_low"], o["steps_capped_ci_high"], lambda v: _fmt(v, 1))
            lines.append(
                f"| {method} | {_fmt_pct(p['success_pct'])} | {success} | {_pm(p['steps_mean'], p['steps_std'], 1)} | {steps} "
                f"| {_pm(p['ms_mean'], p['ms_std'], 2)} | {_pm(o['ms_mean'], o['ms_std'], 2)} |"
            )
        sections.append("\n".join(lines))
    head = "# Our results beside the paper's Tables I-III\n\n" + "".join(f"{note}\n\n" for note in notes)
    return head + "\n\n".join(sections) + "\n"
